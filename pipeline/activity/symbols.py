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
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .distributions import N_SYMBOLS

__all__ = [
    "N_SYMBOLS",
    "STATIONARY",
    "STATIONARY_THRESHOLD_M",
    "displacement_symbols",
    "trajectory_symbols",
]

STATIONARY = 0
"""Symbol of a displacement shorter than the stationary threshold."""

STATIONARY_THRESHOLD_M = 0.2
"""Minimum displacement per time step of a moving person, metres (paper §4)."""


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
