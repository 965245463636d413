"""Per-beam background model of one laser and the foreground test (paper §3, Fod et al. 2002).

Static surfaces (walls, furniture) return the same range on a beam scan after scan;
people only ever make a beam *shorter*. The background range of beam ``i`` is therefore a
high percentile of the valid readings of that beam over a training set of scans (default
the 90th: a person standing in a beam for up to ~10 % of the training scans does not
enter the background). Readings without a return (``+inf``) count as "very far", so a
beam that sees nothing beyond ``range_max`` most of the time gets an infinite background.
A beam with no valid readings at all gets an infinite background too.

A reading ``r`` on beam ``i`` is *foreground* when it is finite, not below ``range_min``
and clearly shorter than the background: ``r < bg_i − margin``. ``−inf`` (too close) and
``NaN`` (invalid) readings are never foreground (a real tracker cannot place them).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["BackgroundModel", "training_indices"]


def training_indices(n_scans: int, max_scans: int) -> NDArray[np.int64]:
    """Evenly spread indices of at most ``max_scans`` of ``n_scans`` scans."""
    if n_scans <= 0:
        return np.zeros(0, np.int64)
    k = min(n_scans, max(1, max_scans))
    return np.unique(np.linspace(0, n_scans - 1, k).round().astype(np.int64))


@dataclass(frozen=True)
class BackgroundModel:
    """Background ranges of one laser.

    Attributes:
        ranges: ``(B,)`` background range per beam, metres (``inf`` = nothing static).
        margin_m: a reading is foreground if shorter than ``ranges − margin_m``.
        range_min: readings below this are not foreground, metres.
    """

    ranges: NDArray[np.float64]
    margin_m: float = 0.15
    range_min: float = 0.0

    @classmethod
    def fit(
        cls,
        scans: ArrayLike,
        *,
        percentile: float = 90.0,
        margin_m: float = 0.15,
        range_min: float = 0.0,
    ) -> BackgroundModel:
        """Fit from training scans.

        Args:
            scans: ``(S, B)`` REP-117 ranges, metres.
            percentile: percentile of the per-beam readings taken as background (0–100).
            margin_m: foreground margin, metres (several times the range noise).
            range_min: the laser's minimum range, metres.
        """
        r = np.asarray(scans, dtype=np.float64)
        if r.ndim != 2 or r.shape[0] < 1:
            raise ValueError(f"scans must be (S, B) with S >= 1, got {r.shape}")
        if not 0.0 <= percentile <= 100.0:
            raise ValueError("percentile must lie in [0, 100]")
        # +inf stays +inf (far); -inf (too close) and NaN (invalid) are excluded.
        valid = ~np.isnan(r) & (r != -np.inf)
        big = np.where(valid, np.where(np.isinf(r), np.finfo(np.float64).max, r), np.nan)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN beams
            bg = np.nanpercentile(big, percentile, axis=0, method="higher")
        bg = np.where(np.isnan(bg) | (bg >= np.finfo(np.float64).max / 2), np.inf, bg)
        return cls(bg, float(margin_m), float(range_min))

    def foreground(self, scans: ArrayLike) -> NDArray[np.bool_]:
        """Foreground mask ``(..., B)`` of ranges ``(..., B)`` (see module docstring)."""
        r = np.asarray(scans)
        if r.shape[-1] != self.ranges.size:
            raise ValueError(f"expected {self.ranges.size} beams, got {r.shape[-1]}")
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r >= self.range_min) & (r < self.ranges - self.margin_m)

    def background_points(self, bearings: ArrayLike) -> NDArray[np.float64]:
        """Laser-frame points ``(M, 2)`` of the finite background beams, metres."""
        b = np.asarray(bearings, dtype=np.float64)
        ok = np.isfinite(self.ranges)
        r = self.ranges[ok]
        return np.stack([r * np.cos(b[ok]), r * np.sin(b[ok])], axis=1)
