"""Laser scans on disk and the 2-D geometry of laser frames (pipeline side, no truth).

A vigil laser dataset holds, per laser ``DIR/<name>/`` (see ``sim/laser.py``), a
LaserScan-shaped ``meta.json`` (``angle_min``, ``angle_increment``, ``n_beams``,
``range_min``, ``range_max``, the laser ``pose`` ``{x, y, z, yaw}`` in the world frame
and the chunk list) and ``scans-NNNN.npz`` chunks with ``t (S,)`` seconds and
``ranges (S, B)`` metres in REP-117 encoding (``+inf`` no return, ``-inf`` too close,
``NaN`` invalid). The chunks also carry per-beam truth (``true_range``, ``hit_id``);
this module never reads those: the pipeline sees only what a real laser reports.

Damaged recordings: a chunk file that is missing, truncated or corrupt, and scans missing
inside a readable chunk, are *gaps*: :func:`iter_chunks` skips them and, given a list,
records each as a :class:`ScanGap` (file, scan index range, time range, problem), so a
pipeline carries on over the rest and reports what it could not use — as the video
pipeline does for unreadable frames.

Frames: a *laser frame* has x along the central beam, y to its left (CCW bearings,
radians); the *world frame* is the ground plane, metres. A 2-D pose ``(x, y, yaw)``
maps laser-frame points ``p`` to world points ``R(yaw) p + (x, y)``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from contracts import paths
from contracts.errors import VigilError
from contracts.io import read_json as _read_json
from contracts.io import read_manifest, read_npz

__all__ = [
    "ChunkInfo",
    "LaserInfo",
    "Pose2D",
    "ScanGap",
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
class ChunkInfo:
    """One scan chunk as ``meta.json`` lists it: scans ``first_scan … first_scan + n_scans
    − 1`` (0-based index over the laser's whole session) taken ``t_first … t_last`` s."""

    file: str
    first_scan: int
    n_scans: int
    t_first: float | None = None
    t_last: float | None = None


@dataclass(frozen=True)
class ScanGap:
    """Scans of one laser that could not be used: ``first_scan … last_scan`` (inclusive,
    session scan indices) of chunk ``file``, taken ``t_first … t_last`` s (None when the
    metadata does not say), and the ``problem`` (``missing``, ``corrupt (...)``,
    ``missing scans ...``)."""

    laser: str
    file: str
    first_scan: int
    last_scan: int
    t_first: float | None
    t_last: float | None
    problem: str

    @property
    def n_scans(self) -> int:
        """Scans lost (0 = unknown: the metadata does not say how many the chunk held)."""
        return max(0, self.last_scan - self.first_scan + 1)

    def as_dict(self) -> dict[str, object]:
        t = None
        if self.t_first is not None and self.t_last is not None:
            t = [round(self.t_first, 6), round(self.t_last, 6)]
        return {
            "file": self.file,
            "scans": [self.first_scan, self.last_scan] if self.n_scans else None,
            "n_scans": self.n_scans,
            "t": t,
            "problem": self.problem,
        }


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
        chunk_info: what ``meta.json`` says of each chunk (same order as ``chunks``).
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
    chunk_info: tuple[ChunkInfo, ...] = ()

    @property
    def n_beams(self) -> int:
        return int(self.bearings.size)

    def chunk(self, k: int) -> ChunkInfo:
        """Metadata of chunk ``k`` (file name only, scan count 0 = unknown, when the
        info was built without ``chunk_info``)."""
        if k < len(self.chunk_info):
            return self.chunk_info[k]
        return ChunkInfo(self.chunks[k], 0, 0)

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
    manifest = read_manifest(root)  # validated: sensors a list of named, typed entries
    out = []
    for s in manifest.get("sensors", []):
        if s.get("type") != "laser":
            continue
        meta_path = root / s.get("meta", paths.laser_meta(s["name"]))
        meta = _read_json(meta_path, root)
        try:
            n = int(meta["n_beams"])
            bearings = float(meta["angle_min"]) + np.arange(n) * float(meta["angle_increment"])
            pose = meta["pose"]
            chunk_info, first = [], 0
            for c in meta.get("chunks", []):
                n_c = int(c.get("n_scans", 0))
                t0, t1 = c.get("t_first"), c.get("t_last")
                chunk_info.append(
                    ChunkInfo(
                        str(c["file"]),
                        int(c.get("first_scan", first)),
                        n_c,
                        None if t0 is None else float(t0),
                        None if t1 is None else float(t1),
                    )
                )
                first = chunk_info[-1].first_scan + n_c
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
                chunk_info=tuple(chunk_info),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise VigilError(f"malformed laser metadata ({exc!r})", file=meta_path) from None
        out.append(info)
    if not out:
        raise VigilError("dataset has no laser sensors", file=root / paths.MANIFEST)
    return out


def _read_chunk(
    info: LaserInfo, k: int
) -> tuple[NDArray[np.float64], NDArray[np.float32]] | str:
    """Chunk ``k``'s ``(t (S,), ranges (S, B))``, or the problem that makes it unusable."""
    path = info.root / info.chunks[k]
    try:
        z = read_npz(path, ("t", "ranges"), root=path.parents[1])
    except VigilError as exc:
        return exc.problem
    t, r = z["t"], z["ranges"]
    B = info.n_beams
    if t.ndim != 1 or r.ndim != 2 or r.shape != (t.shape[0], B):
        return f"corrupt (t {t.shape}, ranges {r.shape}; expected (S,) and (S, {B}))"
    if not (np.issubdtype(t.dtype, np.number) and np.issubdtype(r.dtype, np.number)):
        return f"corrupt (t is {t.dtype}, ranges {r.dtype}; expected numbers)"
    return t.astype(np.float64), r.astype(np.float32, copy=False)


def _index_runs(idx: NDArray[np.int64]) -> list[tuple[int, int]]:
    """Sorted integer indices → inclusive ``(first, last)`` runs."""
    if idx.size == 0:
        return []
    cuts = np.flatnonzero(np.diff(idx) != 1) + 1
    return [(int(g[0]), int(g[-1])) for g in np.split(idx, cuts)]


def iter_chunks(
    info: LaserInfo, gaps: list[ScanGap] | None = None
) -> Iterator[tuple[NDArray[np.float64], NDArray[np.float32]]]:
    """Yield ``(t (S,), ranges (S, B))`` chunk by chunk (only the sensor readings).

    Scans come out in strictly increasing time. With ``gaps=None`` an unreadable chunk
    raises :class:`VigilError`; with a list, unreadable chunks are skipped, and they and
    the scans missing from readable chunks (found from the chunk's ``first_scan``,
    ``n_scans`` and ``t_first`` in ``meta.json`` at ``rate_hz``; rows with a non-finite
    or out-of-order time count as missing) are appended to ``gaps`` as :class:`ScanGap`.
    """
    period = 1.0 / info.rate_hz if info.rate_hz > 0 else None
    t_prev = -np.inf
    for k, name in enumerate(info.chunks):
        c = info.chunk(k)
        got = _read_chunk(info, k)
        if isinstance(got, str):
            if gaps is None:
                raise VigilError(f"unreadable scan chunk: {got}", file=info.root / name)
            gaps.append(
                ScanGap(info.name, name, c.first_scan, c.first_scan + c.n_scans - 1,
                        c.t_first, c.t_last, got)
            )  # fmt: skip
            continue
        t, r = got
        # keep the rows that advance in time (the stream stays strictly increasing); the
        # others (non-finite or out-of-order times) are reported below as missing scans
        tt = np.where(np.isfinite(t), t, -np.inf)
        before = np.maximum.accumulate(np.concatenate([[t_prev], tt]))[:-1]
        ok = tt > before
        t, r = t[ok], r[ok]
        step = period
        if c.n_scans > 1 and c.t_first is not None and c.t_last is not None:
            step = (c.t_last - c.t_first) / (c.n_scans - 1)  # the chunk's own scan period
        t_first = c.t_first
        if (
            gaps is not None
            and c.n_scans > 0
            and t_first is not None
            and step is not None
            and math.isfinite(t_first)
            and math.isfinite(step)
            and step > 0
        ):
            seen = np.rint((t - t_first) / step).astype(np.int64)
            missing = np.setdiff1d(np.arange(c.n_scans), seen)
            for a, b in _index_runs(missing):
                gaps.append(
                    ScanGap(info.name, name, c.first_scan + a, c.first_scan + b,
                            t_first + a * step, t_first + b * step,
                            f"missing scans (chunk holds {t.size} of {c.n_scans})")
                )  # fmt: skip
        if t.size:
            t_prev = float(t[-1])
            yield t, r


def read_ranges(info: LaserInfo) -> tuple[NDArray[np.float64], NDArray[np.float32]]:
    """All scans of one laser: ``t (S,)`` seconds and ``ranges (S, B)`` metres."""
    ts, rs = [], []
    for t, r in iter_chunks(info):
        ts.append(t)
        rs.append(r)
    if not ts:
        return np.zeros(0), np.zeros((0, info.n_beams), np.float32)
    return np.concatenate(ts), np.concatenate(rs)
