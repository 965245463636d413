"""Per-track box histories (trajectories) accumulated by the trackers."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from pipeline.video.boxes import Box

__all__ = ["Trajectory"]


@dataclass
class Trajectory:
    """Boxes of one track over time.

    Attributes:
        track_id: the tracker's identity.
        boxes: frame index (0-based) → box (x, y, w, h) in px.
        kind: latest class label given by the tracker (e.g. "luggage", "mobile", "human").
    """

    track_id: int
    boxes: dict[int, Box] = field(default_factory=dict)
    kind: str = ""

    def add(self, frame: int, box: Box) -> None:
        """Record the box at ``frame`` (overwrites an earlier value for that frame)."""
        self.boxes[int(frame)] = tuple(float(v) for v in box)  # type: ignore[assignment]

    @property
    def frames(self) -> list[int]:
        """Frames with a box, ascending."""
        return sorted(self.boxes)

    @property
    def first_frame(self) -> int:
        return min(self.boxes)

    @property
    def last_frame(self) -> int:
        return max(self.boxes)

    def __len__(self) -> int:
        return len(self.boxes)

    def as_arrays(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """(frames (T,), boxes (T, 4)) sorted by frame."""
        frames = self.frames
        boxes = np.array([self.boxes[f] for f in frames], dtype=np.float64).reshape(-1, 4)
        return np.asarray(frames, dtype=np.int64), boxes
