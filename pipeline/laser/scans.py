"""Laser scans on disk and the 2-D geometry of laser frames (pipeline side, no truth).

A vigil laser dataset holds, per laser ``DIR/<name>/`` (see ``sim/laser.py``), a
LaserScan-shaped ``meta.json`` (``angle_min``, ``angle_increment``, ``n_beams``,
``range_min``, ``range_max``, the laser ``pose`` ``{x, y, z, yaw}`` in the world frame
and the chunk list) and ``scans-NNNN.npz`` chunks with ``t (S,)`` seconds and
``ranges (S, B)`` metres in REP-117 encoding (``+inf`` no return, ``-inf`` too close,
``NaN`` invalid). The chunks also carry per-beam truth (``true_range``, ``hit_id``);
this module never reads those: the pipeline sees only what a real laser reports.

Frames: a *laser frame* has x along the central beam, y to its left (CCW bearings,
radians); the *world frame* is the ground plane, metres. A 2-D pose ``(x, y, yaw)``
maps laser-frame points ``p`` to world points ``R(yaw) p + (x, y)``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.dataset import read_json as _read_json
from sim.errors import VigilError

__all__ = [
    "LaserInfo",
    "Pose2D",
    "compose",
    "invert",
    "iter_chunks",
    "laser_infos",
    "read_ranges",
    "transform_points",
]


@dataclass(frozen=True)
class Pose2D:
    """A rigid 2-D transform: laser frame → world frame (metres, radians)."""

    x: float
    y: float
    yaw: float

    def matrix(self) -> NDArray[np.float64]:
        """``(3, 3)`` homogeneous matrix."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s, self.x], [s, c, self.y], [0.0, 0.0, 1.0]])

    def as_dict(self) -> dict[str, float]:
        return {"x": float(self.x), "y": float(self.y), "yaw": float(self.yaw)}


def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """``a ∘ b``: first ``b`` then ``a`` (points of b's frame to a's parent frame)."""
    c, s = np.cos(a.yaw), np.sin(a.yaw)
    yaw = float(np.arctan2(np.sin(a.yaw + b.yaw), np.cos(a.yaw + b.yaw)))
    return Pose2D(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, yaw)


def invert(a: Pose2D) -> Pose2D:
    """Inverse transform of ``a``."""
    c, s = np.cos(a.yaw), np.sin(a.yaw)
    return Pose2D(-(c * a.x + s * a.y), -(-s * a.x + c * a.y), -a.yaw)


def transform_points(points: ArrayLike, pose: Pose2D) -> NDArray[np.float64]:
    """Apply ``pose`` to ``(..., 2)`` points (metres)."""
    p = np.asarray(points, dtype=np.float64)
    c, s = np.cos(pose.yaw), np.sin(pose.yaw)
    out = np.empty_like(p)
    out[..., 0] = c * p[..., 0] - s * p[..., 1] + pose.x
    out[..., 1] = s * p[..., 0] + c * p[..., 1] + pose.y
    return out


@dataclass(frozen=True)
class LaserInfo:
    """Metadata of one laser (from ``meta.json``).

    Attributes:
        name: laser name (its folder in the dataset).
        root: the laser's folder.
        bearings: ``(B,)`` beam bearings in the laser frame, radians.
        range_min, range_max: valid range interval, metres.
        pose: stored laser pose in the world frame.
        rate_hz: scan rate.
        chunks: chunk file names in scan order.
        n_scans: total number of scans.
    """

    name: str
    root: Path
    bearings: NDArray[np.float64]
    range_min: float
    range_max: float
    pose: Pose2D
    rate_hz: float
    chunks: tuple[str, ...]
    n_scans: int

    @property
    def n_beams(self) -> int:
        return int(self.bearings.size)

    def to_local(self, ranges: ArrayLike) -> NDArray[np.float64]:
        """Laser-frame points ``(..., B, 2)`` of ranges ``(..., B)``; non-finite → NaN."""
        r = np.asarray(ranges, dtype=np.float64)
        r = np.where(np.isfinite(r), r, np.nan)
        return np.stack([r * np.cos(self.bearings), r * np.sin(self.bearings)], axis=-1)


def laser_infos(dataset_dir: str | Path) -> list[LaserInfo]:
    """The lasers of a dataset, in manifest order.

    Raises:
        VigilError: no manifest, no laser sensors, or a malformed ``meta.json``.
    """
    root = Path(dataset_dir)
    manifest = _read_json(root / "manifest.json")
    out = []
    for s in manifest.get("sensors", []):
        if s.get("type") != "laser":
            continue
        meta_path = root / s.get("meta", f"{s['name']}/meta.json")
        meta = _read_json(meta_path)
        try:
            n = int(meta["n_beams"])
            bearings = float(meta["angle_min"]) + np.arange(n) * float(meta["angle_increment"])
            pose = meta["pose"]
            info = LaserInfo(
                name=str(meta.get("name", s["name"])),
                root=meta_path.parent,
                bearings=bearings,
                range_min=float(meta["range_min"]),
                range_max=float(meta["range_max"]),
                pose=Pose2D(float(pose["x"]), float(pose["y"]), float(pose["yaw"])),
                rate_hz=float(meta.get("rate_hz", 1.0 / float(meta.get("scan_time", 0.1)))),
                chunks=tuple(str(c["file"]) for c in meta.get("chunks", [])),
                n_scans=int(meta.get("scans", sum(c["n_scans"] for c in meta.get("chunks", [])))),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise VigilError(f"malformed laser metadata ({exc!r})", file=meta_path) from None
        out.append(info)
    if not out:
        raise VigilError("dataset has no laser sensors", file=root / "manifest.json")
    return out


def iter_chunks(info: LaserInfo) -> Iterator[tuple[NDArray[np.float64], NDArray[np.float32]]]:
    """Yield ``(t (S,), ranges (S, B))`` chunk by chunk (only the sensor readings)."""
    for name in info.chunks:
        path = info.root / name
        if not path.is_file():
            raise VigilError("missing scan chunk", file=path)
        with np.load(path) as z:
            yield np.asarray(z["t"], dtype=np.float64), np.asarray(z["ranges"], dtype=np.float32)


def read_ranges(info: LaserInfo) -> tuple[NDArray[np.float64], NDArray[np.float32]]:
    """All scans of one laser: ``t (S,)`` seconds and ``ranges (S, B)`` metres."""
    ts, rs = [], []
    for t, r in iter_chunks(info):
        ts.append(t)
        rs.append(r)
    if not ts:
        return np.zeros(0), np.zeros((0, info.n_beams), np.float32)
    return np.concatenate(ts), np.concatenate(rs)
