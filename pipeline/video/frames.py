"""Reading a camera's frames from a dataset directory, with gap reporting and read-ahead.

A camera sensor of a dataset (``manifest.json`` → ``sensors[i]`` with ``type ==
"camera"``) stores its frames as ``DIR/<cam>/frames/NNNNNN.jpg`` (0-based frame
index, 6 digits). Frames are RGB images written by OpenCV, i.e. BGR files;
:func:`read_frame` returns ``(H, W, 3)`` uint8 BGR arrays, the OpenCV convention
the video pipeline uses throughout.

A frame that is missing, cannot be decoded or has the wrong size is a *gap*:
:class:`FrameSource` yields ``None`` for it and records it, so a pipeline can
carry on (trackers coast over the gap) and report the gaps.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from contracts import paths

__all__ = ["FrameGap", "FrameSource", "frame_path", "read_frame"]


def frame_path(camera_dir: Path, index: int) -> Path:
    """Path of frame ``index`` (0-based) of a camera directory (:func:`contracts.paths.frame`)."""
    return camera_dir.parent / paths.frame(camera_dir.name, index)


def read_frame(
    path: Path, shape: tuple[int, int] | None = None, root: Path | None = None
) -> NDArray[np.uint8] | str:
    """Decode one frame as (H, W, 3) uint8 BGR, or return the problem as a string.

    Only a regular file inside the dataset is read (:mod:`contracts.safe_open`): a frame
    that is a FIFO, a device or a symbolic link out of the dataset is a gap, never opened.

    Args:
        path: JPEG file ``DATASET/<cam>/frames/NNNNNN.jpg``.
        shape: expected (H, W) in px, or None to accept any size.
        root: the dataset directory (None = three levels above ``path``).
    """
    from contracts.errors import VigilError
    from contracts.safe_open import read_dataset_bytes

    root = Path(path).parents[2] if root is None else root
    try:
        data = read_dataset_bytes(path, root)
    except VigilError as exc:
        return "missing" if exc.problem == "missing file" else exc.problem
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if img is None:
        return "corrupt (cannot be decoded)"
    if shape is not None and img.shape[:2] != tuple(shape):
        return f"wrong size {img.shape[1]}x{img.shape[0]} (expected {shape[1]}x{shape[0]})"
    return img


@dataclass(frozen=True)
class FrameGap:
    """A frame the pipeline could not use: 0-based ``frame`` index and the ``problem``."""

    frame: int
    problem: str


@dataclass
class FrameSource:
    """Frames ``0 … n_frames − 1`` of one camera directory, decoded ahead on threads.

    Attributes:
        camera_dir: ``DIR/<cam>``.
        n_frames: number of frames the manifest lists.
        shape: expected (H, W) px (None = take the first good frame's size).
        prefetch: frames decoded ahead (OpenCV releases the GIL while decoding).
        gaps: filled while iterating.
    """

    camera_dir: Path
    n_frames: int
    shape: tuple[int, int] | None = None
    prefetch: int = 8
    workers: int = 2
    gaps: list[FrameGap] = field(default_factory=list)

    def get(self, index: int) -> NDArray[np.uint8] | None:
        """One frame (BGR) or None if it is a gap (the gap is *not* recorded)."""
        img = read_frame(frame_path(self.camera_dir, index), self.shape)
        return None if isinstance(img, str) else img

    def __iter__(self) -> Iterator[tuple[int, NDArray[np.uint8] | None]]:
        """Yield ``(frame index, BGR frame or None)`` in order, recording gaps."""
        self.gaps = []
        with ThreadPoolExecutor(max_workers=max(1, self.workers)) as pool:
            pending = []
            nxt = 0
            for i in range(self.n_frames):
                while nxt < self.n_frames and nxt < i + max(1, self.prefetch):
                    pending.append(
                        pool.submit(read_frame, frame_path(self.camera_dir, nxt), self.shape)
                    )
                    nxt += 1
                img = pending.pop(0).result()
                if isinstance(img, str):
                    self.gaps.append(FrameGap(i, img))
                    yield i, None
                else:
                    yield i, img
