"""Tracks, smoothing and trajectory features."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from pipeline.events.features import (
    direction,
    median_smooth,
    pairwise_distance,
    speed,
    velocity,
)
from pipeline.events.tracks import GroundTracks, grid_tracks


def test_median_smooth_removes_spike_and_keeps_monotone_tracks() -> None:
    x = np.array([1.0, 1.0, 1.0, 9.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(median_smooth(x, 3), np.ones(7))
    ramp = np.linspace(2.0, 5.0, 11)
    np.testing.assert_allclose(median_smooth(ramp, 5), ramp)
    # zero padding (scipy.signal.medfilt) drags the ends towards 0; nearest does not
    down = ramp[::-1]
    assert signal.medfilt(down, 5)[0] == pytest.approx(4.4)
    np.testing.assert_allclose(median_smooth(down, 5), down)
    xy = np.stack([ramp, ramp[::-1]], axis=1)
    np.testing.assert_allclose(median_smooth(xy, 5), xy)
    with pytest.raises(ValueError, match="odd"):
        median_smooth(x, 4)


def test_speed_and_direction_of_straight_walk() -> None:
    t = np.arange(10) / 25.0
    xy = np.stack([1.0 + 0.6 * t, 2.0 - 0.8 * t], axis=1)  # 1 m/s heading (0.6, -0.8)
    np.testing.assert_allclose(velocity(xy, t), np.tile([0.6, -0.8], (10, 1)), atol=1e-12)
    np.testing.assert_allclose(speed(xy, t), 1.0)
    np.testing.assert_allclose(direction(xy, t), np.arctan2(-0.8, 0.6))
    with pytest.raises(ValueError, match="increasing"):
        speed(xy, t[::-1])


def test_pairwise_distance_is_infinite_when_absent() -> None:
    a = np.array([[0.0, 0.0], [np.nan, np.nan], [1.0, 1.0]])
    b = np.array([[3.0, 4.0], [0.0, 0.0], [1.0, 1.0]])
    np.testing.assert_allclose(pairwise_distance(a, b), [5.0, np.inf, 0.0])


def test_grid_interpolates_gaps_and_marks_presence() -> None:
    tracks = GroundTracks(
        frame=np.array([10, 11, 14, 12, 13]),
        t=np.array([0.4, 0.44, 0.56, 0.48, 0.52]),
        id=np.array([1, 1, 1, 2, 2]),
        kind=np.array(["person", "person", "person", "luggage", "luggage"]),
        x=np.array([0.0, 1.0, 4.0, 5.0, 5.0]),
        y=np.zeros(5),
    )
    grid = grid_tracks(tracks, smoothing_frames=1)
    np.testing.assert_array_equal(grid.frames, np.arange(10, 15))
    assert list(grid.kinds) == ["human", "luggage"]
    np.testing.assert_allclose(grid.xy[0, :, 0], [0, 1, 2, 3, 4])  # gap 12–13 interpolated
    np.testing.assert_array_equal(grid.present[1], [False, False, True, True, False])
    assert grid.span(grid.row(2)) == (2, 3)
    # a 2-frame gap (12, 13) is bridged with max_gap_frames >= 2, absent below
    short = grid_tracks(tracks, smoothing_frames=1, max_gap_frames=1)
    np.testing.assert_array_equal(short.present[0], [True, True, False, False, True])
    bridged = grid_tracks(tracks, smoothing_frames=1, max_gap_frames=2)
    np.testing.assert_array_equal(bridged.present[0], [True] * 5)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"x": np.zeros(2)}, "equal length"),
        ({"kind": np.array(["human", "dog", "human"])}, "'human' or 'luggage'"),
        ({"frame": np.array([0, 0, 1])}, "duplicate"),
        (
            {
                "kind": np.array(["human", "luggage", "human"]),
                "frame": np.array([0, 1, 2]),
                "id": np.array([1, 1, 1]),
            },
            "several kinds",
        ),
        ({"fps": 0.0}, "fps"),
        ({"y": np.array([0.0, np.nan, 0.0])}, "finite"),
    ],
)
def test_ground_tracks_validation(kwargs: dict, message: str) -> None:
    base = {
        "frame": np.array([0, 1, 2]),
        "t": np.array([0.0, 0.04, 0.08]),
        "id": np.array([1, 1, 1]),
        "kind": np.array(["human"] * 3),
        "x": np.zeros(3),
        "y": np.zeros(3),
    }
    base.update(kwargs)
    with pytest.raises(ValueError, match=message):
        GroundTracks(**base)


def test_ground_tracks_from_table_reads_type_column(tmp_path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from pipeline.events.tracks import read_ground_tracks

    table = pa.table(
        {
            "t": [0.0, 0.04],
            "frame": [0, 1],
            "id": [3, 3],
            "type": ["person", "person"],
            "x": [1.0, 2.0],
            "y": [0.0, 0.0],
        }
    )
    pq.write_table(table, tmp_path / "trajectories.parquet")
    tracks = read_ground_tracks(tmp_path / "trajectories.parquet", fps=25.0)
    assert list(tracks.kind) == ["human", "human"]
    np.testing.assert_array_equal(tracks.ids("human"), [3])
