"""Exact truth of the scene event types (loitering, theft, bag swap, meeting, group split).

The rules are :mod:`contracts.event_rules` (shared with the pipeline's decision layer);
this module builds their inputs from the simulator's state:

* **in the scene**: the scene's first camera films the person
  (:func:`contracts.event_rules.filmed`): more than 20 % of 21 points on its body (7
  heights up to its posture's height, 3 across the line of sight) project inside the
  image and are not hidden from the camera by a static prop (an exact ray–box test
  against the opaque boxes of :func:`occluder_boxes`; glass hides nothing, other
  people hide nobody from the scene), for at least 0.5 s (shorter runs are glimpses:
  a few points at an image edge or past a pillar's edge) — the scene is what the
  camera films, as in PETS, and a person walking behind a pillar or a kiosk is not in
  it yet. The rule needs
  only simulator state (positions, postures, heights, the props), so truth-only
  generation has it;
* **pick-ups**: the ticks at which a bag that lay on the floor becomes carried
  (``LuggageState.carried_by`` turns from None to a person id: that person is the
  picker); the owner is the bag's first carrier;
* positions are sampled on camera frames (the last tick that falls on a frame).

Scenes without a camera get none of these types (their sessions last hours and have
their own interaction truth, ``truth/interactions.json``). Memory: one (x, y) per
person per frame of the session, the same order as the session's box truth.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np

from contracts import event_rules as rules

__all__ = ["SceneSummary", "occluder_boxes", "presence", "scene_events", "scene_inputs"]


def occluder_boxes(env: Any) -> np.ndarray:
    """(B, 7) the opaque static boxes of environment ``env`` (walls, props; not glass)
    as :func:`contracts.event_rules.filmed` takes them."""
    from sim.environment import static_boxes

    rows = [
        (*b.center, *b.size, b.yaw) for b in static_boxes(env) if b.material != "glass"
    ]
    return np.asarray(rows, dtype=float).reshape(-1, rules.N_BOX_FIELDS)


def scene_inputs(sim: Any) -> dict[str, Any]:
    """The keyword arguments of :func:`scene_events` that come from a
    :class:`~sim.simulate.Simulation`: standing heights (m, as ``truth/objects.json``
    records them) and the occluding props."""
    # the height as truth/objects.json records it (4 decimals), so that a reader of the
    # dataset (the oracle, bench.oracle_scene) decides presence on the same numbers
    heights = {int(k): float(a.to_dict()["height"]) for k, a in sim.appearance.items()}
    return {"heights": heights, "boxes": occluder_boxes(sim.spec.environment)}


#: standing height (m) of a person whose height the caller did not give
DEFAULT_HEIGHT_M = 1.75


class SceneSummary:
    """Per-frame person positions and the pick-ups of a session (see module doc).

    Feed every tick in order (:meth:`add`); then :func:`scene_events`.

    Args:
        n_frames: frames of the session; later frames are dropped.
        fps: camera frame rate, Hz.
    """

    def __init__(self, n_frames: int, fps: float) -> None:
        self.n_frames = int(n_frames)
        self.fps = float(fps)
        #: person id → frame → (x, y), m
        self.person_xy: dict[int, dict[int, tuple[float, float]]] = {}
        #: person id → frame → posture height factor (:data:`contracts.event_rules.POSTURE_HEIGHT`)
        self.person_scale: dict[int, dict[int, float]] = {}
        #: (luggage id, frame, picker id, (x, y) of the bag on the floor just before)
        self.pickups: list[tuple[int, int, int, tuple[float, float]]] = []
        self._carrier: dict[int, int | None] = {}
        self._floor_xy: dict[int, tuple[float, float]] = {}

    def add(self, state: Any, frame: int) -> None:
        """One tick's :class:`~sim.simulate.TickState` at camera frame ``frame``."""
        if frame >= self.n_frames:
            return
        for p in state.persons:
            if p.kind == "person":  # scene events are about people, not movers
                self.person_xy.setdefault(p.id, {})[frame] = (float(p.x), float(p.y))
                posture = getattr(p, "posture", "stand")
                self.person_scale.setdefault(p.id, {})[frame] = rules.posture_height(1.0, posture)
        for lg in state.luggage:
            before = self._carrier.get(lg.id, -1)
            now = lg.carried_by
            if now is None:
                self._floor_xy[lg.id] = (float(lg.pose[0, 3]), float(lg.pose[1, 3]))
            elif before is None:  # was on the floor at the previous tick
                self.pickups.append((int(lg.id), frame, int(now), self._floor_xy[lg.id]))
            self._carrier[lg.id] = now

    def positions(self) -> tuple[list[int], np.ndarray]:
        """(person ids, (P, F, 2) positions with NaN where absent)."""
        ids = sorted(self.person_xy)
        xy = np.full((len(ids), self.n_frames, 2), np.nan)
        for k, pid in enumerate(ids):
            fr = self.person_xy[pid]
            if fr:
                f = np.fromiter(fr, dtype=np.int64, count=len(fr))
                xy[k, f] = np.array(list(fr.values()), dtype=float)
        return ids, xy

    def scales(self, ids: list[int]) -> np.ndarray:
        """(P, F) posture height factors of ``ids`` (1 where absent)."""
        out = np.ones((len(ids), self.n_frames))
        for k, pid in enumerate(ids):
            fr = self.person_scale.get(pid) or {}
            if fr:
                f = np.fromiter(fr, dtype=np.int64, count=len(fr))
                out[k, f] = np.fromiter(fr.values(), dtype=float, count=len(fr))
        return out


def _xy(v: np.ndarray) -> list[float]:
    return [round(float(v[0]), 4), round(float(v[1]), 4)]


def presence(
    camera: Any,
    xy: np.ndarray,
    heights: np.ndarray,
    boxes: np.ndarray | None,
    fps: float,
) -> np.ndarray:
    """(P, F) bool: person k is in the scene on frame f — filmed by ``camera``
    (:func:`contracts.event_rules.filmed`), glimpses shorter than
    :data:`contracts.event_rules.GLIMPSE_S` dropped (:func:`~contracts.event_rules.drop_glimpses`);
    ``xy`` (P, F, 2) floor points (NaN absent), ``heights`` (P, F) posture heights, m."""
    if not xy.shape[0]:
        return np.zeros(xy.shape[:2], dtype=bool)
    return np.stack([
        rules.drop_glimpses(rules.filmed(camera, xy[k], heights[k], boxes), fps)
        for k in range(xy.shape[0])
    ])  # fmt: skip


def scene_events(
    summary: SceneSummary,
    camera: Any,
    owners: dict[int, int],
    heights: dict[int, float] | None = None,
    boxes: np.ndarray | None = None,
) -> list[dict[str, Any]]:
    """The scene event records of a session (frames are camera frames).

    Args:
        summary: the session's :class:`SceneSummary`.
        camera: the ground camera (:class:`contracts.camera.PinholeCamera`).
        owners: bag id → owner (first carrier) id.
        heights: person id → standing height, m (missing: :data:`DEFAULT_HEIGHT_M`).
        boxes: the occluding props (:func:`occluder_boxes`; None: nothing occludes).
    """
    fps = summary.fps
    ids, xy = summary.positions()
    h = np.array([(heights or {}).get(pid, DEFAULT_HEIGHT_M) for pid in ids], dtype=float)
    present = presence(camera, xy, h[:, None] * summary.scales(ids), boxes, fps)
    events: list[dict[str, Any]] = []
    d = rules.RULE_DEFAULTS
    loiter = d["loitering"]
    for k, pid in enumerate(ids):
        mask = rules.loitering_mask(present[k], fps, loiter["loiter_s"], loiter["gap_s"])
        for f, start in rules.loitering_frames(mask, present[k], fps, loiter["gap_s"]):
            events.append(
                {
                    "type": "loitering",
                    "frame": int(f),
                    "person_id": pid,
                    "start_frame": int(start),
                    "xy": _xy(xy[k, f]),
                }
            )
    pair = d["meeting"]
    for i, j in combinations(range(len(ids)), 2):
        both = present[i] & present[j]
        if not both.any():
            continue
        dist = np.hypot(*(xy[i] - xy[j]).T)
        with np.errstate(invalid="ignore"):
            together = both & (dist <= pair["together_m"])
        args = (pair["min_together_s"], pair["gap_s"], pair["apart_min_s"])
        for kind, frames in (
            ("meeting", rules.meeting_frames(together, both, fps, *args)),
            ("group_split", rules.split_frames(together, both, fps, *args)),
        ):
            for f in frames:
                events.append(
                    {
                        "type": kind,
                        "frame": int(f),
                        "person_ids": [ids[i], ids[j]],
                        "xy": _xy((xy[i, f] + xy[j, f]) / 2),
                    }
                )
    pickups = [
        rules.PickUp(lid, f, pid, owners.get(lid), bag_xy)
        for lid, f, pid, bag_xy in summary.pickups
    ]
    events += rules.removal_events(pickups, fps, **d["theft"])
    return rules.sort_events(events)
