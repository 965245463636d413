"""The rules of the PETS 2007-style event types, stated once.

This module generalises :mod:`contracts.pets_rules` (the left-luggage warning and alarm,
unchanged) to the other event types. The truth writer (:mod:`sim.truth_scene`, on the
simulator's true positions) and the pipeline's decision layer
(:mod:`pipeline.events.scene`, on tracked positions) both call these functions; the
truth feeds them exact per-frame masks, the pipeline the masks its Bayesian models
(``pipeline/events/models/<type>.yaml``) decide.

Frames are indices 0..F−1 sampled at ``fps``; positions are ground-plane metres (world
frame); a person is *present* on a frame when it is in the scene — in the truth: the scene's
first camera (the *ground camera*) films it (:func:`filmed`: more than
:data:`FILMED_MIN_FRACTION` (20 %) of its :func:`body_points` — 7 heights up to its
posture's height (:data:`POSTURE_HEIGHT`) × 3 points across the line of sight —
project inside the image and are not hidden from the camera centre by an opaque static
prop, :func:`hidden_by_boxes`; other people hide nobody from the scene), with runs
shorter than :data:`GLIMPSE_S` (0.5 s) dropped (:func:`drop_glimpses`); in the
pipeline: it has a track there. (Until session 8 the truth counted a person once its
root point projected into the image, props ignored: :func:`in_view`; a person entering
behind a pillar then "loitered" up to 3 s before the camera could see them.)
Definitions:

* **stay** (:func:`stays`): a maximal run of present frames, where absences of at most
  :data:`PRESENCE_GAP_S` (2 s: an occlusion, a step out of view) are bridged;
* **loitering** (:func:`loitering_mask`, :func:`loitering_frames`): fires at the first
  frame at which the person has been in the scene for more than :data:`LOITER_S` (60 s)
  within one stay (:func:`stay_seconds` counts (f − start + 1) / fps); once per person —
  at 25 fps, 60 s (1500 frames) after the stay's first frame;
* **together** (:func:`together_episodes`): two persons both present and at most
  :data:`TOGETHER_M` (1.5 m) apart; an *episode* is a run of together frames (breaks of
  at most :data:`TOGETHER_GAP_S` = 1 s bridged) lasting at least :data:`TOGETHER_MIN_S`
  (5 s) — people passing each other are never together that long;
* **meeting** (:func:`meeting_frames`): an episode whose :data:`APART_MIN_S` (1 s)
  preceding frames all have both persons present and farther than 1.5 m apart — two
  people who were seen apart come together; fires at the episode's first frame;
* **group split** (:func:`split_frames`): an episode whose 1 s of following frames all have
  both persons present and apart — two people who were together go separate ways while
  both stay in the scene (leaving the scene together is no split); fires at the first
  frame after the episode;
* **pick-up** (:class:`PickUp`): a bag lying on the floor becomes carried by a person
  (a hand-to-hand handover is not a pick-up: the bag never lies on the floor);
* **bag swap** (:func:`removal_events`): person P picks up Q's bag and Q picks up P's bag
  (P ≠ Q, ownership = first carrier), the two pick-ups at most :data:`SWAP_WINDOW_S`
  (30 s) apart; fires at the later pick-up; each pick-up joins at most one swap;
* **theft** (attended luggage removal, :func:`removal_events`): a pick-up by a person
  other than the bag's owner that is not part of a bag swap; fires at the pick-up frame.
  Where the owner is does not matter — away from the bag or beside it but distracted,
  the bag is taken by someone else. A bag taken before its 30 s unattended period ends
  raises no left-luggage alarm (:mod:`contracts.pets_rules`: the run is cut when the bag
  is no longer on the floor).

Every event record carries ``type``, ``frame`` (camera frame) and ``xy`` (where it
happened, world m: the person's position, the pair's midpoint, the bag's position),
plus the ids of its type (:data:`EVENT_FIELDS`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from contracts.pets_rules import bool_runs, frames_for

__all__ = [
    "APART_MIN_S",
    "EVENT_FIELDS",
    "FILMED_MIN_FRACTION",
    "GLIMPSE_S",
    "LEFT_LUGGAGE_TYPES",
    "LOITER_S",
    "PRESENCE_DEFINITION",
    "PRESENCE_GAP_S",
    "RULE_DEFAULTS",
    "SCENE_TYPES",
    "SWAP_WINDOW_S",
    "TOGETHER_GAP_S",
    "TOGETHER_M",
    "TOGETHER_MIN_S",
    "PickUp",
    "body_points",
    "describe",
    "drop_glimpses",
    "fill_gaps",
    "filmed",
    "first_onsets",
    "hidden_by_boxes",
    "in_view",
    "loitering_frames",
    "loitering_mask",
    "meeting_frames",
    "posture_height",
    "removal_events",
    "split_frames",
    "stay_seconds",
    "stays",
    "together_episodes",
]

#: a person in the scene for more than this long (s) loiters
LOITER_S = 60.0
#: absences from the scene of at most this long (s) do not end a stay
PRESENCE_GAP_S = 2.0
#: two persons at most this far apart (m) are together
TOGETHER_M = 1.5
#: … for at least this long (s) to form an episode
TOGETHER_MIN_S = 5.0
#: breaks of at most this long (s) inside an episode are bridged
TOGETHER_GAP_S = 1.0
#: a meeting (split) needs both persons present and apart this long (s) before (after)
APART_MIN_S = 1.0
#: the two pick-ups of a bag swap lie at most this far apart (s)
SWAP_WINDOW_S = 30.0

#: the left-luggage event types of :mod:`contracts.pets_rules`
LEFT_LUGGAGE_TYPES = ("warning", "alarm")
#: the event types of this module
SCENE_TYPES = ("loitering", "theft", "bag_swap", "meeting", "group_split")
#: the id fields of each event type's records (besides ``type``, ``frame``, ``xy``)
EVENT_FIELDS: dict[str, tuple[str, ...]] = {
    "warning": ("luggage_id", "owner_id"),
    "alarm": ("luggage_id", "owner_id"),
    "loitering": ("person_id", "start_frame"),
    "theft": ("luggage_id", "owner_id", "person_id"),
    "bag_swap": ("luggage_ids", "person_ids"),
    "meeting": ("person_ids",),
    "group_split": ("person_ids",),
}
#: each rule's parameters with their defaults (the event-type files must agree)
RULE_DEFAULTS: dict[str, dict[str, float]] = {
    "loitering": {"loiter_s": LOITER_S, "gap_s": PRESENCE_GAP_S},
    "meeting": {
        "together_m": TOGETHER_M,
        "min_together_s": TOGETHER_MIN_S,
        "gap_s": TOGETHER_GAP_S,
        "apart_min_s": APART_MIN_S,
    },
    "group_split": {
        "together_m": TOGETHER_M,
        "min_together_s": TOGETHER_MIN_S,
        "gap_s": TOGETHER_GAP_S,
        "apart_min_s": APART_MIN_S,
    },
    "theft": {"swap_window_s": SWAP_WINDOW_S},
    "bag_swap": {"swap_window_s": SWAP_WINDOW_S},
}


def in_view(camera: Any, xy: ArrayLike) -> NDArray[np.bool_]:
    """(N,) bool: the floor points ``xy`` (N, 2) (m, NaN = absent) project inside the
    image of ``camera`` (a :class:`contracts.camera.PinholeCamera`) in front of it."""
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    out = np.zeros(p.shape[0], dtype=bool)
    ok = np.isfinite(p).all(axis=1)
    if not ok.any():
        return out
    pts = np.concatenate([p[ok], np.zeros((int(ok.sum()), 1))], axis=1)
    uv, front = camera.project(pts)
    u, v = uv[:, 0], uv[:, 1]
    out[ok] = front & (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)
    return out


#: a person is filmed when more than this fraction of its body points are seen (the
#: tracking truth's visibility threshold: an object counts when more than 20 % visible)
FILMED_MIN_FRACTION = 0.2
#: runs of filmed frames shorter than this (s) are glimpses, not presence
GLIMPSE_S = 0.5
#: heights of the body points, as fractions of the person's (posture-scaled) height
BODY_HEIGHT_FRACTIONS = (0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95)
#: sideways offsets of the body points (m), across the camera's line of sight
BODY_SIDE_OFFSETS_M = (-0.15, 0.0, 0.15)
#: height of a posture as a fraction of the standing height (others: 1)
POSTURE_HEIGHT = {"sit": 0.7, "fall": 0.6, "get_up": 0.6, "lie": 0.25}
#: the "in the scene" rule's constants, as ``truth/events.json`` states them
#: (``definitions.scene_presence``)
PRESENCE_DEFINITION: dict[str, object] = {
    "rule": "filmed by the ground camera: more than filmed_min_fraction of the body points "
    "inside the image and not hidden by an opaque static prop; runs shorter than glimpse_s "
    "dropped (contracts/event_rules.py: filmed, drop_glimpses)",
    "filmed_min_fraction": FILMED_MIN_FRACTION,
    "glimpse_s": GLIMPSE_S,
    "body_height_fractions": list(BODY_HEIGHT_FRACTIONS),
    "body_side_offsets_m": list(BODY_SIDE_OFFSETS_M),
    "posture_height": dict(POSTURE_HEIGHT),
}
#: the boxes of :func:`filmed`: (B, 7) rows ``cx, cy, cz, sx, sy, sz, yaw`` (world m,
#: full sizes, rad about z)
N_BOX_FIELDS = 7


def body_points(
    xy: ArrayLike, height: ArrayLike, camera_center: ArrayLike
) -> NDArray[np.float64]:
    """(N, K, 3) world points (m) of N persons: K = 7 × 3 points, at
    :data:`BODY_HEIGHT_FRACTIONS` of ``height`` (N,) (m) above the floor point ``xy``
    (N, 2) and :data:`BODY_SIDE_OFFSETS_M` sideways, across the ground direction from
    ``camera_center`` (3,) to the person (any direction when they coincide)."""
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    h = np.broadcast_to(np.asarray(height, dtype=float), (p.shape[0],))
    c = np.asarray(camera_center, dtype=float)
    d = p - c[:2]
    n = np.hypot(d[:, 0], d[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        side = np.where(n[:, None] > 1e-9, np.stack([-d[:, 1], d[:, 0]], 1) / n[:, None], [1, 0])
    zf = np.asarray(BODY_HEIGHT_FRACTIONS)
    off = np.asarray(BODY_SIDE_OFFSETS_M)
    pts = np.empty((p.shape[0], zf.size, off.size, 3))
    pts[..., 0] = p[:, None, None, 0] + off[None, None, :] * side[:, None, None, 0]
    pts[..., 1] = p[:, None, None, 1] + off[None, None, :] * side[:, None, None, 1]
    pts[..., 2] = h[:, None, None] * zf[None, :, None]
    return pts.reshape(p.shape[0], -1, 3)


def _wrap(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles ``a`` (rad) wrapped into [−π, π)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


def hidden_by_boxes(
    origin: ArrayLike, points: ArrayLike, boxes: ArrayLike
) -> NDArray[np.bool_]:
    """(M,) bool: the segment from ``origin`` (3,) to each of ``points`` (M, 3) passes
    through one of ``boxes`` (B, :data:`N_BOX_FIELDS`) before reaching the point (exact
    slab test in each box's frame; a point inside a box is hidden). Only the points
    whose bearing from ``origin`` lies within a box's bearing interval are tested
    against it (the rest cannot be behind it)."""
    o = np.asarray(origin, dtype=float)
    q = np.asarray(points, dtype=float).reshape(-1, 3)
    hidden = np.zeros(q.shape[0], dtype=bool)
    bearing = np.arctan2(q[:, 1] - o[1], q[:, 0] - o[0])
    for b in np.asarray(boxes, dtype=float).reshape(-1, N_BOX_FIELDS):
        c, s = np.cos(b[6]), np.sin(b[6])
        half = b[3:6] / 2
        idx = np.flatnonzero(~hidden)
        a0 = np.arctan2(b[1] - o[1], b[0] - o[0])
        ox, oy = c * (o[0] - b[0]) + s * (o[1] - b[1]), -s * (o[0] - b[0]) + c * (o[1] - b[1])
        if abs(ox) > half[0] or abs(oy) > half[1]:  # seen from outside: a bearing span < π
            sx, sy = np.array([1, 1, -1, -1]) * half[0], np.array([1, -1, 1, -1]) * half[1]
            cx, cy = b[0] + c * sx - s * sy - o[0], b[1] + s * sx + c * sy - o[1]
            rel = _wrap(np.arctan2(cy, cx) - a0)
            prel = _wrap(bearing[idx] - a0)
            idx = idx[(prel >= rel.min() - 1e-9) & (prel <= rel.max() + 1e-9)]
        if not idx.size:
            continue
        R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # world → box
        lo = R @ (o - b[:3])
        d = (q[idx] - b[:3]) @ R.T - lo
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (-half - lo) / d
            t2 = (half - lo) / d
        tmin = np.where(d == 0, np.where(np.abs(lo) <= half, -np.inf, np.inf), np.minimum(t1, t2))
        tmax = np.where(d == 0, np.where(np.abs(lo) <= half, np.inf, -np.inf), np.maximum(t1, t2))
        enter, leave = tmin.max(axis=1), tmax.min(axis=1)
        hidden[idx] |= (enter <= leave) & (leave >= 0) & (enter <= 1)
    return hidden


def filmed(
    camera: Any,
    xy: ArrayLike,
    height: ArrayLike,
    boxes: ArrayLike | None = None,
    min_fraction: float = FILMED_MIN_FRACTION,
) -> NDArray[np.bool_]:
    """(N,) bool: the camera films the person — more than ``min_fraction`` of its
    :func:`body_points` project inside the image of ``camera`` (a
    :class:`contracts.camera.PinholeCamera`), in front of it, and are not hidden from
    its centre by a static prop (``boxes``, :func:`hidden_by_boxes`; other people hide
    nobody from the scene). ``xy`` (N, 2) floor points (m, NaN = absent), ``height``
    (N,) or scalar, m (already scaled by the posture, :data:`POSTURE_HEIGHT`)."""
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    out = np.zeros(p.shape[0], dtype=bool)
    ok = np.isfinite(p).all(axis=1)
    if not ok.any():
        return out
    h = np.broadcast_to(np.asarray(height, dtype=float), (p.shape[0],))[ok]
    pts = body_points(p[ok], h, camera.center)
    n, k = pts.shape[:2]
    flat = pts.reshape(-1, 3)
    uv, front = camera.project(flat)
    seen = front & (uv[:, 0] >= 0) & (uv[:, 0] < camera.width)
    seen &= (uv[:, 1] >= 0) & (uv[:, 1] < camera.height)
    if boxes is not None and np.asarray(boxes).size and seen.any():
        idx = np.flatnonzero(seen)
        seen[idx] = ~hidden_by_boxes(camera.center, flat[idx], boxes)
    out[ok] = seen.reshape(n, k).sum(axis=1) > min_fraction * k
    return out


def drop_glimpses(mask: ArrayLike, fps: float, glimpse_s: float = GLIMPSE_S) -> NDArray[np.bool_]:
    """``mask`` (F,) with every run of True shorter than ``glimpse_s`` (``frames_for``:
    12 frames at 25 fps) set to False:
    a glimpse (a few body points seen at an image edge or past a pillar's edge for a
    frame or two) does not put a person in the scene."""
    m = np.asarray(mask, dtype=bool).copy()
    n = frames_for(glimpse_s, fps)
    starts, stops = bool_runs(m)
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        if b - a < n:
            m[a:b] = False
    return m


def posture_height(height: float, posture: str) -> float:
    """The height (m) of a person of standing ``height`` in ``posture``
    (:data:`POSTURE_HEIGHT`)."""
    return float(height) * POSTURE_HEIGHT.get(str(posture), 1.0)


def fill_gaps(mask: ArrayLike, max_gap: int) -> NDArray[np.bool_]:
    """``mask`` (F,) with every run of False of at most ``max_gap`` frames that lies
    between two True frames set to True."""
    m = np.asarray(mask, dtype=bool).copy()
    if max_gap <= 0 or m.size == 0:
        return m
    starts, stops = bool_runs(~m)
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        if a > 0 and b < m.size and b - a <= max_gap:
            m[a:b] = True
    return m


def stays(present: ArrayLike, fps: float, gap_s: float = PRESENCE_GAP_S) -> list[tuple[int, int]]:
    """Stays (start, stop) (stop exclusive) of one person: runs of ``present`` (F,) with
    absences of at most ``gap_s`` bridged."""
    starts, stops = bool_runs(fill_gaps(present, frames_for(gap_s, fps)))
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def stay_seconds(present: ArrayLike, fps: float, gap_s: float = PRESENCE_GAP_S) -> np.ndarray:
    """(F,) time (s) the person has been in the scene by the end of each frame of a stay,
    (f − start + 1) / fps, NaN outside stays: the evidence of the loitering model."""
    n = np.asarray(present).size
    out = np.full(n, np.nan)
    for a, b in stays(present, fps, gap_s):
        out[a:b] = np.arange(1, b - a + 1) / fps
    return out


def first_onsets(mask: ArrayLike) -> list[int]:
    """First frame of each run of True in ``mask`` (F,)."""
    return bool_runs(mask)[0].tolist()


def loitering_mask(
    present: ArrayLike, fps: float, loiter_s: float = LOITER_S, gap_s: float = PRESENCE_GAP_S
) -> NDArray[np.bool_]:
    """(F,) bool: the person has been in the scene for more than ``loiter_s`` (the exact
    state the loitering model decides from :func:`stay_seconds`)."""
    with np.errstate(invalid="ignore"):
        return stay_seconds(present, fps, gap_s) > loiter_s


def loitering_frames(
    loitering: ArrayLike, present: ArrayLike, fps: float, gap_s: float = PRESENCE_GAP_S
) -> list[tuple[int, int]]:
    """Loitering events of one person (at most one) from its loitering mask (F,): the
    first frame of the mask, with the first frame of its stay — ``[(frame, start)]``.

    With the exact mask (:func:`loitering_mask`) a stay of more than ``round(60 · fps)``
    frames starting at a fires at a + round(60 · fps) (fps = 25: 60 s after a).
    """
    onsets = first_onsets(loitering)
    if not onsets:
        return []
    f = onsets[0]
    start = next((a for a, b in stays(present, fps, gap_s) if a <= f < b), f)
    return [(f, start)]  # fmt: skip


def together_episodes(
    together: ArrayLike,
    fps: float,
    min_together_s: float = TOGETHER_MIN_S,
    gap_s: float = TOGETHER_GAP_S,
) -> list[tuple[int, int]]:
    """Episodes (start, stop) (stop exclusive) of one pair: runs of ``together`` (F,)
    (both present and close) with breaks of at most ``gap_s`` bridged, lasting at least
    ``min_together_s``."""
    starts, stops = bool_runs(fill_gaps(together, frames_for(gap_s, fps)))
    n = max(1, frames_for(min_together_s, fps))
    return [(a, b) for a, b in zip(starts.tolist(), stops.tolist(), strict=True) if b - a >= n]


def _apart(both: NDArray[np.bool_], together: NDArray[np.bool_], a: int, b: int) -> bool:
    """Frames a..b−1 exist, both persons are present and not together on all of them."""
    if a < 0 or b > both.size or a >= b:
        return False
    return bool(both[a:b].all() and not together[a:b].any())


def episode_edges(
    together: ArrayLike,
    both_present: ArrayLike,
    fps: float,
    side: Literal["start", "end"],
    min_together_s: float = TOGETHER_MIN_S,
    gap_s: float = TOGETHER_GAP_S,
    apart_min_s: float = APART_MIN_S,
) -> list[int]:
    """Edge frame indices of one pair's together-episodes: ``side="start"`` the first frame
    of each episode preceded by ``apart_min_s`` of both present and apart (a meeting);
    ``side="end"`` the first frame after each episode followed by ``apart_min_s`` of both
    present and apart (a group split). ``together``, ``both_present``: (F,) bool."""
    tog = np.asarray(together, dtype=bool)
    both = np.asarray(both_present, dtype=bool)
    m = max(1, frames_for(apart_min_s, fps))
    edges = []
    for a, b in together_episodes(tog, fps, min_together_s, gap_s):
        edge, lo, hi = (a, a - m, a) if side == "start" else (b, b, b + m)
        if _apart(both, tog, lo, hi):
            edges.append(edge)
    return edges


def meeting_frames(
    together: ArrayLike, both_present: ArrayLike, fps: float, *args: float
) -> list[int]:
    """Meeting frames of one pair: :func:`episode_edges` at the episodes' starts."""
    return episode_edges(together, both_present, fps, "start", *args)


def split_frames(
    together: ArrayLike, both_present: ArrayLike, fps: float, *args: float
) -> list[int]:
    """Group-split frames of one pair: :func:`episode_edges` after the episodes' ends."""
    return episode_edges(together, both_present, fps, "end", *args)


@dataclass(frozen=True)
class PickUp:
    """A bag on the floor picked up: ``frame`` (index or camera frame, the caller's
    choice — events keep it), ``person_id`` the picker, ``owner_id`` the bag's owner
    (None: unknown), ``xy`` the bag's last floor position (m)."""

    luggage_id: int
    frame: int
    person_id: int
    owner_id: int | None
    xy: tuple[float, float] | None = None


def _xy(p: PickUp) -> list[float] | None:
    return None if p.xy is None else [round(float(p.xy[0]), 4), round(float(p.xy[1]), 4)]


def removal_events(
    pickups: Iterable[PickUp], fps: float, swap_window_s: float = SWAP_WINDOW_S
) -> list[dict[str, Any]]:
    """Theft and bag-swap records from the pick-ups of a recording (module docstring).

    Swaps are paired closest in time first; ties by frame, then luggage id.
    """
    taken = sorted(
        (p for p in pickups if p.owner_id is not None and p.person_id != p.owner_id),
        key=lambda p: (p.frame, p.luggage_id),
    )
    window = frames_for(swap_window_s, fps)
    pairs = sorted(
        (abs(v.frame - u.frame), i, j)
        for i, u in enumerate(taken)
        for j, v in enumerate(taken)
        if i < j
        and u.luggage_id != v.luggage_id
        and u.person_id == v.owner_id
        and v.person_id == u.owner_id
        and abs(v.frame - u.frame) <= window
    )
    used: set[int] = set()
    events: list[dict[str, Any]] = []
    for _, i, j in pairs:
        if i in used or j in used:
            continue
        used.update((i, j))
        u, v = taken[i], taken[j]
        xy = None
        if u.xy is not None and v.xy is not None:
            xy = [round((u.xy[0] + v.xy[0]) / 2, 4), round((u.xy[1] + v.xy[1]) / 2, 4)]
        events.append(
            {
                "type": "bag_swap",
                "frame": int(max(u.frame, v.frame)),
                "luggage_ids": [int(u.luggage_id), int(v.luggage_id)],
                "person_ids": [int(u.person_id), int(v.person_id)],
                "xy": xy,
            }
        )
    for i, p in enumerate(taken):
        if i not in used:
            events.append(
                {
                    "type": "theft",
                    "frame": int(p.frame),
                    "luggage_id": int(p.luggage_id),
                    "owner_id": int(p.owner_id),  # type: ignore[arg-type]
                    "person_id": int(p.person_id),
                    "xy": _xy(p),
                }
            )
    return sort_events(events)


def sort_events(events: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Events in frame order, then by type (the order of :data:`EVENT_FIELDS`), then ids."""
    order = {t: k for k, t in enumerate(EVENT_FIELDS)}

    def key(e: dict[str, Any]) -> tuple[Any, ...]:
        ids = tuple(str(e.get(f)) for f in EVENT_FIELDS.get(e["type"], ()))
        return (int(e["frame"]), order.get(e["type"], len(order)), e["type"], ids)

    return sorted(events, key=key)


def describe(event: dict[str, Any]) -> str:
    """One line for a viewer or a log: the type, then its id fields that are set,
    e.g. ``"theft: luggage_id 101, owner_id 1, person_id 2"`` (any type, any record)."""
    fields = EVENT_FIELDS.get(str(event.get("type")), ())
    parts = [f"{f} {event[f]}" for f in fields if event.get(f) is not None]
    return f"{event.get('type')}: {', '.join(parts)}" if parts else str(event.get("type"))
