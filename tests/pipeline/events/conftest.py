"""Shared helpers for the event-layer tests: building hand-made ground-plane scenes."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from pipeline.events.tracks import GroundTracks

# (kind, frames (N,), xy (N, 2)) per track id
TrackSpec = tuple[str, np.ndarray, np.ndarray]


def build_tracks(tracks: dict[int, TrackSpec], fps: float = 25.0) -> GroundTracks:
    """GroundTracks from ``{id: (kind, frames, xy)}``; t = frame / fps."""
    frame, tid, kind, x, y = [], [], [], [], []
    for i, (k, fr, xy) in tracks.items():
        fr = np.asarray(fr, dtype=int)
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        assert xy.shape[0] == fr.size
        frame.append(fr)
        tid.append(np.full(fr.size, i))
        kind.append(np.full(fr.size, k))
        x.append(xy[:, 0])
        y.append(xy[:, 1])
    frames = np.concatenate(frame)
    return GroundTracks(
        frame=frames,
        t=frames / fps,
        id=np.concatenate(tid),
        kind=np.concatenate(kind),
        x=np.concatenate(x),
        y=np.concatenate(y),
        fps=fps,
    )


def piecewise(frames: np.ndarray, knots: list[tuple[int, float]]) -> np.ndarray:
    """Piecewise-linear coordinate through (frame, value) knots, constant outside them."""
    kf, kv = zip(*knots, strict=True)
    return np.interp(frames, kf, kv)


def gap_track(
    kind: str, after_xy: tuple[float, float], walk_m_s: float = 0.0, fps: float = 25.0
) -> TrackSpec:
    """Frames 0-99 ending at the origin (walking along +x at ``walk_m_s`` m/s up to it),
    unseen for 300 frames (12 s at 25 fps), frames 400-499 at ``after_xy`` (m)."""
    fr = np.r_[0:100, 400:500]
    xy = np.zeros((fr.size, 2))
    xy[:100, 0] = (fr[:100] - 99) * walk_m_s / fps
    xy[100:] = after_xy
    return kind, fr, xy


@pytest.fixture
def make_tracks() -> Callable[..., GroundTracks]:
    return build_tracks


@pytest.fixture
def pw() -> Callable[[np.ndarray, list[tuple[int, float]]], np.ndarray]:
    return piecewise
