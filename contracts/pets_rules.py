"""The PETS 2006 left-luggage rule set, stated once: the truth writer
(:mod:`sim.truth_events`, on the simulator's true positions) and the event layer
(:mod:`pipeline.events.left_luggage`, on tracked positions) both call these functions.

Deterministic logic on per-frame arrays (frames are indices 0..F−1 sampled at ``fps``;
distances in metres on the ground plane, +inf where a person or the luggage is absent).
For one luggage item with owner O (its first carrier) and a threshold distance d
(:data:`WARNING_M` = 2 m for the warning, :data:`ALARM_M` = 3 m for the alarm):

* **owner attendance** at frame f: dist(O, L)[f] <= d (an absent owner is infinitely
  far);
* **second-party attendance** (:func:`second_party_attendance`): a person P ≠ O
  attends the luggage on every frame of a maximal run of consecutive frames with
  dist(P, L) <= :data:`ATTEND_RADIUS_M` (1.0 m) that lasts at least
  :data:`ATTEND_MIN_S` (2.0 s), i.e. at least ``ceil(2.0 · fps)`` frames
  (:func:`min_run_frames`; a run of n frames lasts n / fps seconds). The whole run
  counts, from its first frame — attendance is judged offline, over the complete
  recording; a passer-by inside 1 m for less than 2 s never attends;
* **unattended** at frame f: the luggage is on the floor, the owner does not attend and
  no second party attends;
* **event** (:func:`unattended_event_frames`): a maximal run of unattended frames
  starting at frame s raises the event at e = s + round(30 · fps)
  (:data:`UNATTENDED_S`, :func:`frames_for`) — the first frame at which the luggage has
  been unattended for 30 consecutive seconds — when frames s..e are all unattended.
  A run must follow an attended frame: a run that starts at the first frame the
  luggage exists (never attended since it appeared: no owner) raises nothing. A run
  cut by attendance, or by the luggage being picked up, restarts at the next run;
* **at most once**: by default each event type fires once per (luggage, owner); with
  ``refire`` every completed run fires;
* **persons involved** (:func:`involved_mask`): the owner and everyone within
  :data:`INVOLVED_RADIUS_M` (3 m) of the luggage on at least ``min_frames`` frames
  between the drop-off and the alarm (the truth counts one frame; the pipeline asks for
  ``involved_min_s`` so that track fragments of a few frames are not people).

Where the two former copies differed (kept identical on every registered scenario):
the attendance minimum was ``round(2 · fps)`` in the truth and ``ceil(2 · fps)`` in the
pipeline — equal whenever 2 · fps is an integer (25 frames/s: 50 frames); ``ceil`` is
the rule's "at least 2 s". The pipeline required a run to follow an attended frame, the
truth did not — they differ only for luggage unattended on its very first frame, which
a valid scene cannot produce (luggage enters carried and is set down within 1 m of its
carrier).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ALARM_M",
    "ATTEND_MIN_S",
    "ATTEND_RADIUS_M",
    "INVOLVED_RADIUS_M",
    "UNATTENDED_S",
    "WARNING_M",
    "bool_runs",
    "frames_for",
    "involved_mask",
    "min_run_frames",
    "pets_reference_events",
    "run_completes",
    "second_party_attendance",
    "unattended_event_frames",
]

#: owner farther than this (m) → the warning rule's unattended
WARNING_M = 2.0
#: owner farther than this (m) → the alarm rule's unattended
ALARM_M = 3.0
#: an event fires after this long unattended (s)
UNATTENDED_S = 30.0
#: a second party attends within this distance (m) …
ATTEND_RADIUS_M = 1.0
#: … for at least this long (s)
ATTEND_MIN_S = 2.0
#: persons involved come within this distance (m)
INVOLVED_RADIUS_M = 3.0


def frames_for(seconds: float, fps: float) -> int:
    """Whole number of frames in ``seconds`` at ``fps`` (rounded to nearest)."""
    return round(seconds * fps)


def min_run_frames(seconds: float, fps: float) -> int:
    """Fewest frames (≥ 1) of a run lasting at least ``seconds`` (n frames last n / fps s)."""
    return max(1, math.ceil(seconds * fps - 1e-9))


def bool_runs(mask: ArrayLike) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Maximal runs of True in a 1-D bool array: (starts, stops), stops exclusive."""
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    d = np.diff(np.concatenate([[0], m, [0]]))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def second_party_attendance(
    distances: ArrayLike,
    fps: float,
    radius_m: float = ATTEND_RADIUS_M,
    min_duration_s: float = ATTEND_MIN_S,
) -> NDArray[np.bool_]:
    """Frames on which each person attends the luggage, shape like ``distances``.

    ``distances``: (P, F) (or (F,)) person–luggage distances in metres, +inf/NaN where
    the person or the luggage is absent. A frame is attended by person p when it belongs
    to a maximal run of frames with distance <= ``radius_m`` of at least
    :func:`min_run_frames` ``(min_duration_s, fps)`` frames.
    """
    d = np.asarray(distances, dtype=float)
    single = d.ndim == 1
    d2 = np.atleast_2d(d)
    if d2.ndim != 2:
        raise ValueError(f"distances must have shape (P, F) or (F,), got {d.shape}")
    min_frames = min_run_frames(min_duration_s, fps)
    out = np.zeros(d2.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        close = d2 <= radius_m
    for p in range(d2.shape[0]):
        starts, stops = bool_runs(close[p])
        for a, b in zip(starts, stops, strict=True):
            if b - a >= min_frames:
                out[p, a:b] = True
    return out[0] if single else out


def run_completes(attended: ArrayLike, s: int, n_frames: int, stop: int) -> bool:
    """True when frames s..s+n_frames are all unattended (``attended`` False) and
    s + n_frames <= stop (the luggage still exists at the event frame)."""
    att = np.asarray(attended, dtype=bool)
    e = s + n_frames
    return e <= stop and not att[s : e + 1].any()


def unattended_event_frames(
    unattended: ArrayLike, first: int, n_frames: int, *, refire: bool = False
) -> list[int]:
    """Event frame indices of the temporal rule (module docstring).

    Args:
        unattended: (F,) bool, True where the luggage is on the floor and nobody
            attends it (False wherever the luggage does not exist).
        first: first frame index of the luggage's presence (a run starting there was
            never attended and raises nothing).
        n_frames: the unattended period, frames (:func:`frames_for` of 30 s).
        refire: every completed run fires (default: the first only).
    """
    events: list[int] = []
    starts, stops = bool_runs(unattended)
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        if a <= first or b - a <= n_frames:
            continue
        events.append(a + n_frames)
        if not refire:
            break
    return events


def involved_mask(
    distances: ArrayLike,
    start: int,
    end: int,
    radius_m: float = INVOLVED_RADIUS_M,
    min_frames: int = 1,
) -> NDArray[np.bool_]:
    """(P,) bool: person p comes within ``radius_m`` of the luggage on at least
    ``min_frames`` of the frames ``start..end`` (inclusive). ``distances``: (P, F) m."""
    d = np.asarray(distances, dtype=float).reshape(-1, np.shape(distances)[-1])
    with np.errstate(invalid="ignore"):
        near = d[:, start : end + 1] <= radius_m
    return near.sum(axis=1) >= max(1, min_frames)


def pets_reference_events(
    owner_distance: ArrayLike,
    other_distances: ArrayLike,
    start: int,
    stop: int,
    fps: float,
    *,
    warning_m: float = WARNING_M,
    alarm_m: float = ALARM_M,
    unattended_s: float = UNATTENDED_S,
    attend_radius_m: float = ATTEND_RADIUS_M,
    attend_min_s: float = ATTEND_MIN_S,
    refire: bool = False,
) -> dict[str, list[int]]:
    """Warning and alarm frame indices for one luggage item and its owner.

    ``owner_distance``: (F,) owner–luggage distance (m; inf/NaN when absent);
    ``other_distances``: (P, F) distances of every other person (P may be 0);
    ``start``/``stop``: drop-off frame index and last frame index of the luggage (it is
    taken to exist on every frame in between). Returns ``{"warning": [...], "alarm": [...]}``.
    """
    owner = np.asarray(owner_distance, dtype=float)
    others = np.asarray(other_distances, dtype=float).reshape(-1, owner.size)
    second = second_party_attendance(others, fps, attend_radius_m, attend_min_s).any(axis=0)
    present = np.zeros(owner.size, dtype=bool)
    present[start : stop + 1] = True
    n = frames_for(unattended_s, fps)
    out: dict[str, list[int]] = {}
    for name, d in (("warning", warning_m), ("alarm", alarm_m)):
        with np.errstate(invalid="ignore"):
            unattended = present & ~((owner <= d) | second)
        out[name] = unattended_event_frames(unattended, start, n, refire=refire)
    return out
