"""The PETS 2006 left-luggage rule set, stated exactly — the definition of the truth.

This module is deterministic logic on distance arrays, with no Bayesian layer.
Ground truth applies it to the simulator's true positions; the Bayesian
pipeline (:mod:`pipeline.events.left_luggage`) is built to reproduce it exactly
on the same positions, and the tests check that.

Frames are indices 0..F−1 into per-frame arrays sampled at ``fps``. For one
luggage item with owner O, from the drop-off frame ``start`` to the last frame
``stop`` at which the luggage exists, and a threshold distance d (2 m warning,
3 m alarm):

* **owner attendance** at frame f: dist(O, L)[f] <= d (an absent owner is
  infinitely far);
* **second-party attendance**: a person P ≠ O attends the luggage on every frame
  of a maximal run of consecutive frames with dist(P, L) <= 1.0 m that lasts at
  least 2.0 s, i.e. at least ``ceil(2.0 · fps)`` frames (a run of n frames lasts
  n / fps seconds). The whole run counts, from its first frame — attendance is
  judged offline, over the complete recording; a passer-by inside 1 m for less
  than 2 s never attends;
* **attended** = owner attendance or second-party attendance;
* **separation run**: a maximal run of unattended frames that starts at a frame
  s with start < s and frame s − 1 attended (a luggage item is attended when it
  is set down; one never attended since it appeared has no owner and no event);
* **event**: the run starting at s raises the event at frame e = s + round(30 · fps)
  — the first frame at which the luggage has been unattended for 30 consecutive
  seconds — provided frames s..e are all unattended and e <= stop. A run cut by
  attendance (re-attendance by the owner, attendance by a second party) restarts
  at the next separation run; if the luggage disappears (picked up) first, no event.
* **at most once**: by default each event type fires once per (luggage, owner)
  — after firing, later runs for the same luggage do not fire again. With
  ``refire=True`` every completed run fires (a new full 30 s run after an
  interruption).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "bool_runs",
    "frames_for",
    "pets_reference_events",
    "run_completes",
    "second_party_attendance",
    "separation_run_starts",
    "unattended_event_indices",
]


def frames_for(seconds: float, fps: float) -> int:
    """Whole number of frames in ``seconds`` at ``fps`` (rounded to nearest)."""
    return round(seconds * fps)


def bool_runs(mask: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Maximal runs of True in a 1-D bool array: (starts, stops), stops exclusive."""
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    d = np.diff(np.concatenate([[0], m, [0]]))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def second_party_attendance(
    distances: ArrayLike, fps: float, radius_m: float = 1.0, min_duration_s: float = 2.0
) -> np.ndarray:
    """Frames on which each person attends the luggage, shape like ``distances``.

    ``distances``: (P, F) (or (F,)) person–luggage distances in metres, +inf/NaN
    where the person is absent. A frame is attended by person p when it belongs
    to a maximal run of frames with distance <= ``radius_m`` of at least
    ``ceil(min_duration_s · fps)`` frames.
    """
    d = np.asarray(distances, dtype=float)
    single = d.ndim == 1
    d2 = np.atleast_2d(d)
    if d2.ndim != 2:
        raise ValueError(f"distances must have shape (P, F) or (F,), got {d.shape}")
    min_frames = max(1, math.ceil(min_duration_s * fps - 1e-9))
    out = np.zeros(d2.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        close = d2 <= radius_m
    for p in range(d2.shape[0]):
        starts, stops = bool_runs(close[p])
        for a, b in zip(starts, stops, strict=True):
            if b - a >= min_frames:
                out[p, a:b] = True
    return out[0] if single else out


def separation_run_starts(attended: ArrayLike, start: int, stop: int) -> np.ndarray:
    """Frames s in (start, stop] with ``attended[s-1]`` and not ``attended[s]``."""
    att = np.asarray(attended, dtype=bool)
    s = np.arange(start + 1, stop + 1)
    return s[att[s - 1] & ~att[s]]


def run_completes(attended: ArrayLike, s: int, n_frames: int, stop: int) -> bool:
    """True when frames s..s+n_frames are all unattended and s + n_frames <= stop."""
    att = np.asarray(attended, dtype=bool)
    e = s + n_frames
    return e <= stop and not att[s : e + 1].any()


def unattended_event_indices(
    attended: ArrayLike, start: int, stop: int, n_frames: int, *, refire: bool = False
) -> list[int]:
    """Event frame indices of the temporal rule (see the module docstring).

    ``attended``: (F,) bool; ``start``/``stop``: first/last frame index of the
    luggage's (post-drop-off) presence; ``n_frames``: the unattended period in frames.
    """
    events: list[int] = []
    for s in separation_run_starts(attended, start, stop):
        if run_completes(attended, int(s), n_frames, stop):
            events.append(int(s) + n_frames)
            if not refire:
                break
    return events


def pets_reference_events(
    owner_distance: ArrayLike,
    other_distances: ArrayLike,
    start: int,
    stop: int,
    fps: float,
    *,
    warning_m: float = 2.0,
    alarm_m: float = 3.0,
    unattended_s: float = 30.0,
    attend_radius_m: float = 1.0,
    attend_min_s: float = 2.0,
    refire: bool = False,
) -> dict[str, list[int]]:
    """Warning and alarm frame indices for one luggage item and its owner.

    ``owner_distance``: (F,) owner–luggage distance (m; inf/NaN when absent);
    ``other_distances``: (P, F) distances of every other person (P may be 0);
    ``start``/``stop``: drop-off frame index and last frame index of the luggage.
    Returns ``{"warning": [...], "alarm": [...]}``.
    """
    owner = np.asarray(owner_distance, dtype=float)
    others = np.asarray(other_distances, dtype=float).reshape(-1, owner.size)
    second = second_party_attendance(others, fps, attend_radius_m, attend_min_s).any(axis=0)
    n = frames_for(unattended_s, fps)
    out: dict[str, list[int]] = {}
    for name, d in (("warning", warning_m), ("alarm", alarm_m)):
        with np.errstate(invalid="ignore"):
            attended = (owner <= d) | second
        out[name] = unattended_event_indices(attended, start, stop, n, refire=refire)
    return out
