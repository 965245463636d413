"""The paper's zone example (§3.1): is an object outside, entering, inside or exiting a zone?

Evidence (ground-plane metres, world frame): E1 = distance between the object and
the zone ``lag_s`` (0.5 s) ago, E2 = distance now; the distance is 0 inside the
zone. The model is the shipped file ``models/zone.yaml`` (four competing
hypotheses, equal priors, deterministic threshold conditionals).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from pipeline.events.model_file import EventModel, load_event_model
from pipeline.events.models import model_path

__all__ = ["RectZone", "ZoneResult", "evaluate_zone", "load_zone_model", "zone_evidence"]


@dataclass(frozen=True)
class RectZone:
    """Axis-aligned rectangle [xmin, xmax] × [ymin, ymax] on the ground plane (metres)."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def __post_init__(self) -> None:
        if not (self.xmin < self.xmax and self.ymin < self.ymax):
            raise ValueError(
                f"RectZone needs xmin < xmax and ymin < ymax, got "
                f"({self.xmin}, {self.ymin}, {self.xmax}, {self.ymax})"
            )

    def distance(self, xy: ArrayLike) -> np.ndarray:
        """Euclidean distance (m) from points ``xy`` of shape (T, 2) to the zone; 0 inside."""
        p = np.asarray(xy, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2:
            raise ValueError(f"xy must have shape (T, 2), got {p.shape}")
        dx = np.maximum(np.maximum(self.xmin - p[:, 0], p[:, 0] - self.xmax), 0.0)
        dy = np.maximum(np.maximum(self.ymin - p[:, 1], p[:, 1] - self.ymax), 0.0)
        return np.hypot(dx, dy)


@dataclass(frozen=True)
class ZoneResult:
    """Output of :func:`evaluate_zone` for a trajectory of T frames.

    ``posterior``: (4, T) in the order of ``hypotheses``; ``labels``: per frame the
    most probable hypothesis, or None where the maximum is not unique (e.g. the
    first ``lag`` frames, when E1 is missing and "outside" ties with "exiting").
    """

    hypotheses: tuple[str, ...]
    posterior: np.ndarray
    labels: list[str | None]
    evidence: dict[str, np.ndarray]


def load_zone_model() -> EventModel:
    """The shipped zone model (``pipeline/events/models/zone.yaml``)."""
    return load_event_model(model_path("zone"))


def zone_evidence(
    xy: ArrayLike, zone: RectZone, fps: float, lag_s: float = 0.5
) -> dict[str, np.ndarray]:
    """E1 (distance ``lag_s`` ago) and E2 (distance now), each of shape (T,), metres.

    ``xy`` (T, 2) are positions sampled at ``fps`` frames per second; the lag is
    rounded to the nearest whole number of frames (at least 1). E1 is NaN (missing
    evidence) for the first ``lag`` frames.
    """
    if fps <= 0 or lag_s <= 0:
        raise ValueError(f"fps and lag_s must be > 0, got fps={fps}, lag_s={lag_s}")
    d = zone.distance(xy)
    lag = max(1, round(lag_s * fps))
    e1 = np.full_like(d, np.nan)
    if d.size > lag:
        e1[lag:] = d[:-lag]
    return {"E1": e1, "E2": d}


def evaluate_zone(
    xy: ArrayLike,
    zone: RectZone,
    fps: float,
    *,
    lag_s: float = 0.5,
    model: EventModel | None = None,
) -> ZoneResult:
    """Run the zone model (default: the shipped file) on a trajectory ``xy`` (T, 2)."""
    model = model if model is not None else load_zone_model()
    evidence = zone_evidence(xy, zone, fps, lag_s)
    post = model.posterior_array(evidence)
    labels: list[str | None] = []
    for column in post.T:
        if np.any(np.isnan(column)):
            labels.append(None)
            continue
        best = np.flatnonzero(column == column.max())
        labels.append(model.hypotheses[int(best[0])] if best.size == 1 else None)
    return ZoneResult(model.hypotheses, post, labels, evidence)
