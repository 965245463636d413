"""The paper's zone example: a trajectory walking into and out of a rectangle."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.events.zones import RectZone, evaluate_zone, zone_evidence


def test_rect_zone_distance() -> None:
    zone = RectZone(0.0, 0.0, 4.0, 1.0)
    d = zone.distance([[2.0, 0.5], [-3.0, 0.5], [7.0, 5.0], [4.0, 1.0]])
    np.testing.assert_allclose(d, [0.0, 3.0, 5.0, 0.0])
    with pytest.raises(ValueError, match="xmin < xmax"):
        RectZone(1.0, 0.0, 0.0, 1.0)


def test_walk_through_zone_gets_the_four_labels_at_the_right_frames() -> None:
    # 10 fps → E1 lag of 0.5 s = 5 frames; walking +x at 1 m/s along y = 0.5
    fps = 10.0
    f = np.arange(90)
    x = -2.05 + 0.1 * f
    xy = np.stack([x, np.full_like(x, 0.5)], axis=1)
    result = evaluate_zone(xy, RectZone(0.0, 0.0, 4.0, 1.0), fps)
    # inside (E2 = 0) for 0 <= x <= 4  ⇔  frames 21..60; E1 = 0 for frames 26..65
    expected: list[str | None] = [None] * 5  # E1 missing: outside and exiting tie
    expected += ["outside"] * (21 - 5) + ["entering"] * 5 + ["inside"] * 35
    expected += ["exiting"] * 5 + ["outside"] * (90 - 66)
    assert result.labels == expected
    labelled = np.array([lab is not None for lab in expected])
    # deterministic conditionals: the winning posterior is exactly 1
    np.testing.assert_allclose(result.posterior[:, labelled].max(axis=0), 1.0)
    np.testing.assert_allclose(result.posterior[:, :5][[0, 3]], 0.5)


def test_zone_evidence_lag_and_validation() -> None:
    xy = np.stack([np.arange(6.0), np.zeros(6)], axis=1)
    ev = zone_evidence(xy, RectZone(-1.0, -1.0, 0.5, 1.0), fps=4.0, lag_s=0.5)
    np.testing.assert_allclose(ev["E2"], [0, 0.5, 1.5, 2.5, 3.5, 4.5])
    np.testing.assert_allclose(ev["E1"][2:], [0, 0.5, 1.5, 2.5])
    assert np.isnan(ev["E1"][:2]).all()
    with pytest.raises(ValueError, match="fps"):
        zone_evidence(xy, RectZone(0, 0, 1, 1), fps=0.0)
