"""Canonical displacement symbols of known displacements."""

import numpy as np
import pytest

from pipeline.activity.resample import resample_trajectory
from pipeline.activity.symbols import displacement_symbols, trajectory_symbols


@pytest.mark.parametrize(
    ("d", "symbol"),
    [
        ((0.0, 0.0), 0),
        ((0.1, 0.1), 0),
        ((0.0, -0.199), 0),
        ((0.2, 0.0), 1),  # exactly the threshold counts as moving
        ((1.0, 0.0), 1),
        ((1.0, 0.5), 1),
        ((1.0, 1.0), 2),  # 45 degrees starts sector 2
        ((0.0, 1.0), 3),
        ((-1.0, 1.0), 4),
        ((-1.0, 0.0), 5),
        ((-1.0, -1.0), 6),
        ((0.0, -1.0), 7),
        ((1.0, -1.0), 8),
        ((1.0, -0.01), 8),
        ((1.0, -1e-20), 1),  # rounds to 360 degrees -> wraps to sector 1
    ],
)
def test_known_displacements(d, symbol):
    assert displacement_symbols(np.array([d]))[0] == symbol


def test_sector_offset_centres_sectors():
    d = np.array([[1.0, 0.0], [1.0, 1.0], [1.0, -0.3]])
    np.testing.assert_array_equal(displacement_symbols(d, sector_offset_deg=-22.5), [1, 2, 1])


def test_walk_north_then_stand():
    t = np.arange(0.0, 10.01, 0.25)
    y = np.where(t < 5.0, t, 5.0)  # 1 m/s north for 5 s, then stand
    tr, pr = resample_trajectory(t, np.stack([np.zeros_like(t), y], axis=1))
    sym = trajectory_symbols(pr)
    assert sym.shape == (tr.size - 1,)
    assert np.all(sym[:9] == 3)  # 0.5 m steps in +y
    assert np.all(sym[11:] == 0)


def test_shape_errors():
    with pytest.raises(ValueError):
        displacement_symbols(np.zeros((3, 3)))
    with pytest.raises(ValueError):
        trajectory_symbols(np.zeros(5))
