"""Resampling every 0.5 s with 3-point least-squares lines."""

import numpy as np
import pytest

from pipeline.activity.resample import resample_trajectory


def test_straight_line_constant_speed_is_exact():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.05, 0.4, size=60)) + 2.0
    v = np.array([0.8, -0.3])
    x0 = np.array([1.0, 4.0])
    xy = x0 + (t - t[0])[:, None] * v
    tr, pr = resample_trajectory(t, xy)
    n_expected = int(np.floor((t[-1] - t[0]) / 0.5)) + 1
    assert tr.shape == (n_expected,) and pr.shape == (n_expected, 2)
    np.testing.assert_allclose(tr, t[0] + 0.5 * np.arange(n_expected), atol=1e-12)
    np.testing.assert_allclose(pr, x0 + (tr - t[0])[:, None] * v, atol=1e-12)


def test_three_point_least_squares_by_hand():
    # y = 0, 1, 0 at t = 0, 1, 2: LS line is y = 1/3 (slope 0); x = t is exact.
    t = np.array([0.0, 1.0, 2.0])
    xy = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    tr, pr = resample_trajectory(t, xy, dt=0.5)
    np.testing.assert_allclose(tr, [0, 0.5, 1, 1.5, 2])
    np.testing.assert_allclose(pr[:, 0], tr, atol=1e-15)
    np.testing.assert_allclose(pr[:, 1], 1 / 3, atol=1e-15)


def test_window_is_centred_on_nearest_sample():
    # Samples at 0, 1, 2, 3 with y = 0, 0, 3, 3. At tau = 1.0 the window is (0, 1, 2):
    # slope 1.5, mean 1 at t = 1 -> y = 1. At tau = 2.0 the window is (1, 2, 3): y = 2.
    t = np.arange(4.0)
    xy = np.stack([t, [0.0, 0.0, 3.0, 3.0]], axis=1)
    _, pr = resample_trajectory(t, xy, dt=1.0)
    np.testing.assert_allclose(pr[:, 1], [-0.5, 1.0, 2.0, 3.5], atol=1e-14)


def test_two_samples_interpolate():
    _, pr = resample_trajectory([0.0, 1.0], [[0.0, 0.0], [2.0, 1.0]])
    np.testing.assert_allclose(pr, [[0, 0], [1, 0.5], [2, 1]])


@pytest.mark.parametrize(
    ("t", "xy"),
    [
        ([0.0, 1.0, 1.0], np.zeros((3, 2))),
        ([0.0, 2.0, 1.0], np.zeros((3, 2))),
        ([0.0], np.zeros((1, 2))),
        ([0.0, 1.0], np.zeros((3, 2))),
    ],
)
def test_invalid_inputs(t, xy):
    with pytest.raises(ValueError):
        resample_trajectory(t, xy)
