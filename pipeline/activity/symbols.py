"""Discretisation of displacements into the nine canonical displacements (paper §4, Fig. 1c).

For consecutive resampled positions ``p_i, p_{i+1}`` (world frame, metres) the
displacement ``d_i = p_{i+1} − p_i`` has length ``r_i`` and direction ``θ_i``:

* ``r_i < 0.2 m`` → symbol ``0`` (stationary; at the 0.5 s step this is 0.4 m/s);
* otherwise → symbol ``1 + floor(((θ_i − offset) mod 360°) / 45°)``, ``1 … 8``.

Convention (the paper's figure does not fix one unambiguously): ``θ`` is measured
counter-clockwise from the world ``+x`` axis; with the default ``offset = 0°`` sector 1
is ``[0°, 45°)`` (between +x and the +x/+y diagonal), sector 3 is ``[90°, 135°)`` (starting
at +y), …, sector 8 is ``[315°, 360°)``. A direction exactly on a boundary goes to the
sector that starts there. ``sector_offset_deg = −22.5`` gives sectors centred on the
compass directions instead.

Motion symbols (:func:`motion_symbols`, the alphabet the segmenter splits on): what an
activity is to the scorer — moving, stationary or playing — does not depend on the
direction someone walks in, only on how they move. The nine canonical displacements
cut a straight walk whose heading lies near a sector edge (or turns by 20°) into two
"activities", and a ball fetch (out and back the same way) at its turning point. What
tells walking (or fetching) from the footwork of play is not a single step — both make
0.2–0.7 m steps — but how far the person gets in a few steps: play stays inside a
metre-wide box, a walker is metres away after two seconds. And what tells waiting
(the partner's wait while the other fetches the ball) from the pauses of play is that a
waiting person stands *still*, while a player's "stationary" steps are small shuffles.
The motion alphabet codes a step by its length ``r_i`` and by its *travel* ``T_i``:

* ``0``: still, ``r_i < still_m`` (default 0.07 m per step: above the tracker's jitter
  on a standing person, 90 % of steps < 0.04 m, below most footwork);
* ``1``: shuffle, ``still_m ≤ r_i < threshold_m`` (0.2 m, the paper's stationary
  threshold);
* moving (``r_i ≥ threshold_m``), slow (``r_i < fast_m``, default 0.45 m per step =
  0.9 m/s): ``2 + b`` with ``b`` the bin of ``T_i`` at ``travel_edges_m`` (0.6, 1.2,
  1.8 m), ``b = 0 … 3``;
* moving and fast: ``6 + max(b − 1, 0)`` (a fast step that gets nowhere, ``b = 0``, is
  footwork like ``b = 1``).

``T_i = max(|p_{i+1} − p_{i+1−h}|, |p_{i+h} − p_i|)`` (``h = horizon`` steps, default
4 = 2 s, clipped at the ends) is the straight-line distance covered by the ``h`` steps
that end with this one or by the ``h`` that start with it: so the first step of a walk
and the last one before a stop already travel, and so do the steps either side of a
fetch's turning point.

Nine symbols, as the canonical displacements, so the Bernaola-Galván constants
calibrated for ``k = 9`` apply unchanged.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .distributions import N_SYMBOLS

__all__ = [
    "FAST_STEP_M",
    "N_SYMBOLS",
    "STATIONARY",
    "STATIONARY_THRESHOLD_M",
    "STILL_STEP_M",
    "TRAVEL_EDGES_M",
    "TRAVEL_HORIZON",
    "displacement_symbols",
    "motion_symbols",
    "trajectory_symbols",
]

STATIONARY = 0
"""Symbol of a displacement shorter than the stationary threshold."""

STATIONARY_THRESHOLD_M = 0.2
"""Minimum displacement per time step of a moving person, metres (paper §4)."""


FAST_STEP_M = 0.45
"""Step of a fast move in the motion alphabet, metres per 0.5-s step (0.9 m/s)."""

STILL_STEP_M = 0.07
"""Longest step of a still person in the motion alphabet, metres per 0.5-s step."""

TRAVEL_HORIZON = 4
"""Steps over which the travel of a move is measured (2 s at the 0.5 s step)."""

TRAVEL_EDGES_M = (0.6, 1.2, 1.8)
"""Bin edges of the travel over :data:`TRAVEL_HORIZON` steps, metres."""


def displacement_symbols(
    displacements: ArrayLike,
    threshold_m: float = STATIONARY_THRESHOLD_M,
    sector_offset_deg: float = 0.0,
) -> NDArray[np.int64]:
    """Map displacement vectors to canonical-displacement symbols ``0 … 8``.

    Args:
        displacements: ``(n, 2)`` displacement vectors, metres, world frame.
        threshold_m: stationary threshold ``r < threshold_m`` → symbol 0.
        sector_offset_deg: angle (degrees, CCW from +x) where sector 1 starts.

    Returns:
        ``(n,)`` int64 symbols.
    """
    d = np.asarray(displacements, dtype=np.float64)
    if d.ndim != 2 or d.shape[1] != 2:
        raise ValueError(f"displacements must be (n, 2), got {d.shape}")
    r = np.hypot(d[:, 0], d[:, 1])
    theta = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    rel = np.mod(theta - sector_offset_deg, 360.0)
    sector = np.floor(rel / 45.0).astype(np.int64) % 8  # rel may round to 360.0
    return np.where(r < threshold_m, STATIONARY, 1 + sector).astype(np.int64)


def trajectory_symbols(
    xy: ArrayLike,
    threshold_m: float = STATIONARY_THRESHOLD_M,
    sector_offset_deg: float = 0.0,
) -> NDArray[np.int64]:
    """Symbol sequence of a resampled trajectory.

    Args:
        xy: ``(M, 2)`` positions at a fixed step (see :func:`.resample.resample_trajectory`),
            metres, world frame.
        threshold_m, sector_offset_deg: see :func:`displacement_symbols`.

    Returns:
        ``(M − 1,)`` symbols; symbol ``i`` describes the step from ``xy[i]`` to ``xy[i+1]``.
    """
    p = np.asarray(xy, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"xy must be (M, 2), got {p.shape}")
    return displacement_symbols(np.diff(p, axis=0), threshold_m, sector_offset_deg)


def motion_symbols(
    xy: ArrayLike,
    threshold_m: float = STATIONARY_THRESHOLD_M,
    fast_m: float = FAST_STEP_M,
    still_m: float = STILL_STEP_M,
    horizon: int = TRAVEL_HORIZON,
    travel_edges_m: tuple[float, float, float] = TRAVEL_EDGES_M,
) -> NDArray[np.int64]:
    """Direction-free motion symbols of a resampled trajectory (see the module doc).

    Args:
        xy: ``(M, 2)`` positions at a fixed step, metres, world frame.
        threshold_m: a shorter step is not moving (metres per step).
        fast_m: a moving step at least this long is fast (metres per step).
        still_m: a step shorter than this is still (metres per step).
        horizon: steps of the travel window (≥ 1).
        travel_edges_m: three increasing travel bin edges, metres.

    Returns:
        ``(M − 1,)`` symbols in ``0 … 8``; symbol ``i`` describes the step from ``xy[i]``
        to ``xy[i+1]``.
    """
    p = np.asarray(xy, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"xy must be (M, 2), got {p.shape}")
    edges = np.asarray(travel_edges_m, dtype=np.float64)
    if edges.shape != (3,) or np.any(np.diff(edges) <= 0):
        raise ValueError("travel_edges_m must be three increasing distances")
    if horizon < 1:
        raise ValueError("horizon must be >= 1")
    if not 0 <= still_m <= threshold_m <= fast_m:
        raise ValueError("need 0 <= still_m <= threshold_m <= fast_m")
    n = max(p.shape[0] - 1, 0)
    d = np.diff(p, axis=0)
    r = np.hypot(d[:, 0], d[:, 1])
    i = np.arange(n)
    back = p[i + 1] - p[np.maximum(i + 1 - horizon, 0)]
    ahead = p[np.minimum(i + horizon, n)] - p[i]
    travel = np.maximum(np.hypot(back[:, 0], back[:, 1]), np.hypot(ahead[:, 0], ahead[:, 1]))
    b = np.searchsorted(edges, travel, side="right")
    moving = np.where(r >= fast_m, 6 + np.maximum(b - 1, 0), 2 + b)
    out = np.where(r >= threshold_m, moving, np.where(r >= still_m, 1, STATIONARY))
    return out.astype(np.int64)
