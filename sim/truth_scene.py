"""Exact truth of the scene event types (loitering, theft, bag swap, meeting, group split).

The rules are :mod:`contracts.event_rules` (shared with the pipeline's decision layer);
this module builds their inputs from the simulator's state:

* **in the scene**: a person's root point (the floor point between the feet) projects
  inside the image of the scene's first camera (:func:`contracts.event_rules.in_view`)
  — the scene is what the camera films, as in PETS; occlusion by props is ignored;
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

__all__ = ["SceneSummary", "scene_events"]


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


def _xy(v: np.ndarray) -> list[float]:
    return [round(float(v[0]), 4), round(float(v[1]), 4)]


def scene_events(
    summary: SceneSummary, camera: Any, owners: dict[int, int]
) -> list[dict[str, Any]]:
    """The scene event records of a session (frames are camera frames).

    Args:
        summary: the session's :class:`SceneSummary`.
        camera: the ground camera (:class:`contracts.camera.PinholeCamera`).
        owners: bag id → owner (first carrier) id.
    """
    fps = summary.fps
    ids, xy = summary.positions()
    present = np.stack(
        [rules.in_view(camera, xy[k]) for k in range(len(ids))]
    ) if ids else np.zeros((0, summary.n_frames), dtype=bool)  # fmt: skip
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
