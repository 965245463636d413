"""Ground-plane tracks: the input of the event layer, and their dense per-frame grid.

:class:`GroundTracks` is the long ("one row per object per frame") form the
trackers produce and ``truth/trajectories.parquet`` stores. :func:`grid_tracks`
turns it into a :class:`TrackGrid` — one row per track on a contiguous frame axis,
median-smoothed, with detection gaps inside a track linearly interpolated.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.events.features import median_smooth

__all__ = [
    "KINDS",
    "GroundTracks",
    "TrackGrid",
    "bag_ghosts",
    "ghost_pieces",
    "grid_tracks",
    "read_ground_tracks",
    "still_before",
]

#: object kinds the left-luggage models distinguish
KINDS = ("human", "luggage")
_KIND_ALIASES = {"human": "human", "person": "human", "luggage": "luggage"}


@dataclass(frozen=True)
class GroundTracks:
    """Tracks on the ground plane, one row per object per frame (all arrays shape (N,)).

    ``frame``: int video frame index; ``t``: time in seconds; ``id``: int track id;
    ``kind``: "human" or "luggage" ("person" is accepted and stored as "human");
    ``x``, ``y``: ground-plane position in metres, world frame; ``fps``: frame rate
    of the ``frame`` axis (frames per second). Each (id, frame) appears at most once
    and each id has a single kind.
    """

    frame: np.ndarray
    t: np.ndarray
    id: np.ndarray
    kind: np.ndarray
    x: np.ndarray
    y: np.ndarray
    fps: float = 25.0

    def __post_init__(self) -> None:
        cols = {
            "frame": np.asarray(self.frame),
            "t": np.asarray(self.t, dtype=float),
            "id": np.asarray(self.id),
            "kind": np.asarray(self.kind).astype(str),
            "x": np.asarray(self.x, dtype=float),
            "y": np.asarray(self.y, dtype=float),
        }
        for name, arr in cols.items():
            if arr.ndim != 1:
                raise ValueError(f"GroundTracks.{name} must be 1-D, got shape {arr.shape}")
        lengths = {name: arr.size for name, arr in cols.items()}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"GroundTracks columns must have equal length, got {lengths}")
        for name in ("frame", "id"):
            arr = cols[name]
            if arr.size and not np.all(np.equal(np.mod(arr, 1), 0)):
                raise ValueError(f"GroundTracks.{name} must hold integers")
            cols[name] = arr.astype(np.int64)
        for name in ("t", "x", "y"):
            if not np.all(np.isfinite(cols[name])):
                raise ValueError(f"GroundTracks.{name} must be finite")
        bad = sorted(set(cols["kind"]) - set(_KIND_ALIASES))
        if bad:
            raise ValueError(f"GroundTracks.kind must be 'human' or 'luggage', got {bad}")
        cols["kind"] = np.array([_KIND_ALIASES[k] for k in cols["kind"]], dtype=str)
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise ValueError(f"fps must be > 0, got {self.fps!r}")
        if cols["id"].size:
            pairs = np.stack([cols["id"], cols["frame"]], axis=1)
            if np.unique(pairs, axis=0).shape[0] != pairs.shape[0]:
                raise ValueError("GroundTracks has duplicate (id, frame) rows")
            ids, inverse = np.unique(cols["id"], return_inverse=True)
            for k, tid in enumerate(ids):
                kinds = set(cols["kind"][inverse == k])
                if len(kinds) > 1:
                    raise ValueError(f"track {tid} has several kinds {sorted(kinds)}")
        for name, arr in cols.items():
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "fps", float(self.fps))

    @classmethod
    def from_table(cls, table: Any, fps: float = 25.0) -> GroundTracks:
        """From a column mapping or a pyarrow Table with ``frame, t, id, x, y`` and
        ``kind`` (or ``type``, as in ``truth/trajectories.parquet``)."""
        if hasattr(table, "to_pydict"):
            table = table.to_pydict()
        if not isinstance(table, Mapping):
            raise TypeError("table must be a mapping of columns or a pyarrow Table")
        kind_col = "kind" if "kind" in table else "type"
        missing = [c for c in ("frame", "t", "id", "x", "y", kind_col) if c not in table]
        if missing:
            raise ValueError(f"table lacks columns {missing}")
        return cls(
            frame=np.asarray(table["frame"]),
            t=np.asarray(table["t"]),
            id=np.asarray(table["id"]),
            kind=np.asarray(table[kind_col]),
            x=np.asarray(table["x"]),
            y=np.asarray(table["y"]),
            fps=fps,
        )

    def __len__(self) -> int:
        return int(self.frame.size)

    def ids(self, kind: str | None = None) -> np.ndarray:
        """Sorted unique track ids, optionally of one kind."""
        ids = self.id if kind is None else self.id[self.kind == _KIND_ALIASES[kind]]
        return np.unique(ids)


def read_ground_tracks(path: str | Path, fps: float = 25.0) -> GroundTracks:
    """Read a trajectories table (``.parquet`` via pyarrow, or ``.csv``)."""
    path = Path(path)
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        return GroundTracks.from_table(pq.read_table(path), fps=fps)
    if path.suffix == ".csv":
        import pyarrow.csv as pcsv

        return GroundTracks.from_table(pcsv.read_csv(path), fps=fps)
    raise ValueError(f"unsupported trajectories file {path} (want .parquet or .csv)")


@dataclass(frozen=True)
class TrackGrid:
    """Tracks resampled on a contiguous frame axis.

    ``frames``: (F,) consecutive frame numbers; ``ids``: (K,) track ids;
    ``kinds``: (K,) "human"/"luggage"; ``xy``: (K, F, 2) smoothed ground-plane
    positions in metres (world frame), NaN outside a track's lifetime;
    ``present``: (K, F) bool, True from a track's first to its last frame
    (a track exists over its whole lifetime; gaps are interpolated).
    ``held``: (K, F) bool or None, True on the frames where a track is present only
    because it was held across an occlusion (``luggage_hold_m`` and ``person_hold_m`` of
    :func:`grid_tracks`): there the bag or the still person is assumed but was not
    observed, so evidence about a bag's *appearance* (the drop-off's E1) reads
    ``present & ~held``.
    """

    frames: np.ndarray
    ids: np.ndarray
    kinds: np.ndarray
    xy: np.ndarray
    present: np.ndarray
    fps: float
    held: np.ndarray | None = None

    def observed(self, row: int) -> np.ndarray:
        """(F,) bool: frames on which track ``row`` is present and not only held."""
        if self.held is None:
            return self.present[row]
        return self.present[row] & ~self.held[row]

    def row(self, track_id: int) -> int:
        """Row index of ``track_id``; KeyError if absent."""
        hits = np.flatnonzero(self.ids == track_id)
        if hits.size == 0:
            raise KeyError(f"no track {track_id}")
        return int(hits[0])

    def rows(self, kind: str) -> np.ndarray:
        """Row indices of the tracks of ``kind``."""
        return np.flatnonzero(self.kinds == _KIND_ALIASES[kind])

    def span(self, row: int) -> tuple[int, int]:
        """(first, last) frame index (into ``frames``) of track ``row``, inclusive."""
        idx = np.flatnonzero(self.present[row])
        return int(idx[0]), int(idx[-1])


def ghost_pieces(
    frames: np.ndarray,
    xy: np.ndarray,
    min_frames: int,
    gap_frames: int,
    apart_frames: int | None,
    jump_m_s: float,
    fps: float,
) -> np.ndarray:
    """(N,) bool: the samples of one track (sorted ``frames``, (N,) int; ``xy``, (N, 2)
    ground positions, m) that lie in a *ghost piece*.

    A *piece* is a run of samples cut off from the rest of the track by more than
    ``gap_frames`` missing frames. A piece of fewer than ``min_frames`` samples (not the
    track's longest) is a ghost when every neighbouring piece it has (before, after) is
    either *apart* from it — more than ``apart_frames`` missing frames between them
    (the grid's ``max_gap``: the track is absent there; None = never) — or *too far*
    for the gap: reaching it needs more than ``jump_m_s`` (m/s) between the facing
    samples. 0 for ``min_frames`` = no ghosts.

    Why: a person tracker that has lost someone re-acquires the id for a few frames
    on whatever still blob is left where they stood — their bag. pets-s7 held-out
    seed 9: the owner's id came back on the bag for 2 frames 13 s after he left;
    pets-s5 seed 6: for 2 frames 1 s after, 2.6 m behind him. Those frames read as
    "the owner is back at the bag". A still person detected on and off (a piece where
    the neighbours are) is no ghost."""
    ghost = np.zeros(frames.size, dtype=bool)
    if min_frames <= 0 or frames.size < 2:
        return ghost
    cut = np.diff(frames) - 1 > gap_frames
    for a, b in _detached_pieces(frames, xy, cut, min_frames, apart_frames, jump_m_s, fps, 0.0):
        ghost[a:b] = True
    return ghost


def _detached_pieces(
    frames: np.ndarray,
    xy: np.ndarray,
    cut: np.ndarray,
    min_frames: int,
    apart_frames: int | None,
    jump_m_s: float,
    fps: float,
    slack_m: float,
) -> list[tuple[int, int]]:
    """(start, stop) sample indices (stop exclusive) of the pieces of a track cut where
    ``cut`` ((N - 1,) bool, between sample i and i + 1) is set that are shorter than
    ``min_frames``, not the longest, and detached from each neighbouring piece: more
    than ``apart_frames`` missing frames (None = never) or farther than ``jump_m_s``
    (m/s) times the time between the facing samples plus ``slack_m`` (m)."""
    n = frames.size
    cuts = np.flatnonzero(cut) + 1  # first index of each new run
    starts = np.concatenate([[0], cuts])
    stops = np.concatenate([cuts, [n]])  # exclusive
    if starts.size == 1:
        return []
    longest = int(np.argmax(stops - starts))

    def detached(i: int, j: int) -> bool:  # sample i of the piece, j of its neighbour
        missing = abs(int(frames[j]) - int(frames[i])) - 1
        if apart_frames is not None and missing > apart_frames:
            return True
        reach = jump_m_s * (missing + 1) / fps + slack_m
        return float(np.hypot(*(xy[j] - xy[i]))) > reach

    out = []
    for k, (a, b) in enumerate(zip(starts.tolist(), stops.tolist(), strict=True)):
        if k == longest or b - a >= min_frames:
            continue
        before = k == 0 or detached(a, a - 1)
        after = k == starts.size - 1 or detached(b - 1, b)
        if before and after:
            out.append((a, b))
    return out


def bag_ghosts(
    frames: np.ndarray,
    xy: np.ndarray,
    min_frames: int,
    gap_frames: int,
    apart_frames: int | None,
    jump_m_s: float,
    fps: float,
    bags: list[tuple[int, int, float, float]],
    near_m: float,
    slack_m: float,
) -> np.ndarray:
    """(N,) bool: the samples of one human track (as :func:`ghost_pieces`) in a short
    piece that lies *on a bag* and is cut off from the rest of the track by gaps or by
    jumps no person makes.

    Pieces are cut where more than ``gap_frames`` frames are missing, and also where
    consecutive samples are farther apart than ``jump_m_s`` (m/s) times their time step
    plus ``slack_m`` (m, the ground point's noise). A piece of fewer than ``min_frames``
    samples (not the track's longest) whose mean position is within ``near_m`` (m) of a
    bag — ``bags``: (first frame, last frame, x, y) of each luggage track, its median
    position, m — during that bag's life, and whose neighbours (before, after) are
    apart (more than ``apart_frames`` missing) or out of reach (the same speed plus
    slack), is a ghost. 0 for ``min_frames`` or ``near_m`` = none.

    Why: the gap rule of :func:`ghost_pieces` misses a re-acquisition that follows the
    owner's last sample after only a frame or two. pets-s2 seed 0: the leaving owner's
    track is 1.1 m from the bag at frame 1527, on the bag (0.04–0.19 m) at 1530–1540,
    then 3.7 m away at 1552, so both clocks started 17 frames late."""
    ghost = np.zeros(frames.size, dtype=bool)
    if min_frames <= 0 or near_m <= 0 or frames.size < 2 or not bags:
        return ghost
    df = np.diff(frames)
    step = np.hypot(*np.diff(xy, axis=0).T)
    cut = (df - 1 > gap_frames) | (step > jump_m_s * df / fps + slack_m)
    pieces = _detached_pieces(frames, xy, cut, min_frames, apart_frames, jump_m_s, fps, slack_m)
    for a, b in pieces:
        cx, cy = xy[a:b].mean(axis=0)
        on_bag = any(
            f0 <= frames[a] and frames[b - 1] <= f1 and math.hypot(cx - x, cy - y) <= near_m
            for f0, f1, x, y in bags
        )
        ghost[a:b] = on_bag
    return ghost


#: the time (s) over which a person's speed before a gap is measured (``person_hold_m``)
HOLD_STILL_S = 0.5


def still_before(frames: np.ndarray, xy: np.ndarray, fps: float, limit_m_s: float) -> np.ndarray:
    """(N,) bool: for each sample of one track (sorted ``frames``, (N,) int; ``xy``,
    (N, 2) ground positions, m), whether the track moved slower than ``limit_m_s`` (m/s)
    from its sample :data:`HOLD_STILL_S` earlier (the first sample at or after
    ``frame − HOLD_STILL_S · fps``) to it; False where no earlier sample lies in that
    window (a speed needs two samples)."""
    k = max(1, round(HOLD_STILL_S * fps))
    j = np.searchsorted(frames, frames - k)  # first sample at or after frame − k
    dt = (frames - frames[j]) / fps
    moved = np.hypot(*(xy - xy[j]).T)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (dt > 0) & (moved < limit_m_s * dt)


def grid_tracks(
    tracks: GroundTracks,
    smoothing_frames: int = 5,
    max_gap_frames: int | None = None,
    ghost_frames: int = 0,
    ghost_gap_frames: int = 0,
    ghost_jump_m_s: float = 2.0,
    ghost_bag_m: float = 0.0,
    ghost_slack_m: float = 0.5,
    luggage_hold_m: float = 0.0,
    person_hold_m: float = 0.0,
    person_still_m_s: float = 0.3,
) -> TrackGrid:
    """Smooth each track with a median filter of ``smoothing_frames`` samples (odd,
    1 = off) and place it on the contiguous frame grid of the whole recording.

    First the *ghost pieces* of every human track are dropped (:func:`ghost_pieces`
    with ``ghost_frames``, ``ghost_gap_frames``, ``max_gap_frames`` and
    ``ghost_jump_m_s``, on the raw positions; ``ghost_frames`` 0 = none), then the pieces
    on a bag (:func:`bag_ghosts`, ``ghost_bag_m`` m of a luggage track's median position,
    ``ghost_slack_m`` m of ground-point noise; ``ghost_bag_m`` 0 = none). Smoothing runs over
    each track's own samples in frame order (edges use the
    nearest sample, see :func:`pipeline.events.features.median_smooth`); frames
    missing inside a track are then linearly interpolated, across gaps of at most
    ``max_gap_frames`` frames (None = any gap); inside longer gaps the track is absent,
    except that a *luggage* track stays present (at its interpolated position) across a
    gap of any length whose samples on either side lie within ``luggage_hold_m`` m of
    each other (0 = off): a bag does not move while it is unobserved, so a gap that ends
    where it began is an occlusion — someone standing in front of it — not an absence.
    A *human* track is held the same way across a gap whose ends lie within
    ``person_hold_m`` m of each other (0 = off) when the person stood still before it
    (slower than ``person_still_m_s`` m/s over the last :data:`HOLD_STILL_S` of samples,
    :func:`still_before`): a seated or standing person the detector lost, and whom the
    tracker picks up again on the same spot, never left it (pets-seated mirrored, seed
    7: the seated owner's track lost for 68 s and resumed 0.17 m from where it ended).
    """
    if len(tracks) == 0:
        raise ValueError("GroundTracks is empty")
    f0, f1 = int(tracks.frame.min()), int(tracks.frame.max())
    frames = np.arange(f0, f1 + 1)
    ids = tracks.ids()
    xy = np.full((ids.size, frames.size, 2), np.nan)
    present = np.zeros((ids.size, frames.size), dtype=bool)
    held = np.zeros((ids.size, frames.size), dtype=bool)
    kinds = np.empty(ids.size, dtype=object)
    bags: list[tuple[int, int, float, float]] = []
    if ghost_bag_m > 0:
        for tid in ids:
            s_ = tracks.id == tid
            if tracks.kind[s_][0] == "luggage":
                fr = tracks.frame[s_]
                mx, my = float(np.median(tracks.x[s_])), float(np.median(tracks.y[s_]))
                bags.append((int(fr.min()), int(fr.max()), mx, my))
    for k, tid in enumerate(ids):
        sel = np.flatnonzero(tracks.id == tid)
        sel = sel[np.argsort(tracks.frame[sel], kind="stable")]
        if tracks.kind[sel[0]] == "human":
            raw = np.stack([tracks.x[sel], tracks.y[sel]], axis=1)
            drop = ghost_pieces(tracks.frame[sel], raw, ghost_frames, ghost_gap_frames,
                                max_gap_frames, ghost_jump_m_s, tracks.fps)  # fmt: skip
            drop |= bag_ghosts(tracks.frame[sel], raw, ghost_frames, ghost_gap_frames,
                               max_gap_frames, ghost_jump_m_s, tracks.fps, bags,
                               ghost_bag_m, ghost_slack_m)  # fmt: skip
            sel = sel[~drop]
        fr = tracks.frame[sel]
        pos = median_smooth(np.stack([tracks.x[sel], tracks.y[sel]], axis=1), smoothing_frames)
        kinds[k] = tracks.kind[sel[0]]
        span = np.arange(fr[0], fr[-1] + 1)
        if max_gap_frames is not None:
            # keep the frames that lie in a gap of at most max_gap_frames
            nxt = np.searchsorted(fr, span)  # index of the first sample >= frame
            prv = np.maximum(nxt - 1, 0)
            missing = fr[nxt] - fr[prv] - 1  # frames missing in the gap
            keep = (fr[nxt] == span) | (missing <= max_gap_frames)
            hold_m = luggage_hold_m if kinds[k] == "luggage" else person_hold_m
            if hold_m > 0:
                moved = np.hypot(*(pos[nxt] - pos[prv]).T)  # m between the gap's ends
                hold = ~keep & (moved <= hold_m)
                if kinds[k] != "luggage" and hold.any():
                    hold &= still_before(fr, pos, tracks.fps, person_still_m_s)[prv]
                held[k, span[hold] - f0] = True
                keep |= hold
            span = span[keep]
        cols = span - f0
        xy[k, cols, 0] = np.interp(span, fr, pos[:, 0])
        xy[k, cols, 1] = np.interp(span, fr, pos[:, 1])
        present[k, cols] = True
    return TrackGrid(frames, ids, kinds.astype(str), xy, present, tracks.fps,
                     held if held.any() else None)
