"""Registration from data on tiny synthetic scenes: walkers seen by two lasers, a yard
whose walls cannot tell a laser from its mirror image, relaxation over a loop."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.laser.background import BackgroundModel
from pipeline.laser.registration import pose_error
from pipeline.laser.registration_background import match_scans
from pipeline.laser.registration_people import (
    Tracklet,
    consensus,
    fit_rigid,
    link_tracklets,
    pair_hypotheses,
    scan_centres,
)
from pipeline.laser.registration_refine import refine_pair
from pipeline.laser.registration_relax import Constraint, relax
from pipeline.laser.scans import Pose2D, compose, invert, transform_points

BEARINGS = np.linspace(-np.pi / 2, np.pi / 2, 361)
SQUARE = [((-5, -5), (5, -5)), ((5, -5), (5, 5)), ((5, 5), (-5, 5)), ((-5, 5), (-5, -5))]
# two lasers in opposite corners of the square, facing each other (the courtyard)
P0 = Pose2D(-4.85, -4.85, np.radians(45.0))
P1 = Pose2D(4.85, 4.85, np.radians(-135.0))


def _cast(pose: Pose2D, segs, circles=()) -> np.ndarray:
    """Ranges (361,) of a laser at ``pose`` (world) against segments and circles
    ``(centre, radius)``; inf = no hit."""
    a = BEARINGS + pose.yaw
    o = np.array([pose.x, pose.y])
    d = np.stack([np.cos(a), np.sin(a)], axis=1)
    best = np.full(a.size, np.inf)
    for p, q in segs:
        p, q = np.asarray(p, float), np.asarray(q, float)
        e = q - p
        den = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
        with np.errstate(divide="ignore", invalid="ignore"):
            r = ((p - o)[0] * (-e[1]) - (p - o)[1] * (-e[0])) / den
            s = (d[:, 0] * (p - o)[1] - d[:, 1] * (p - o)[0]) / den
        ok = (np.abs(den) > 1e-12) & (r > 1e-6) & (s >= 0) & (s <= 1)
        best = np.where(ok & (r < best), r, best)
    for c, rad in circles:
        oc = o - np.asarray(c, float)
        b = d @ oc
        disc = b * b - (oc @ oc - rad * rad)
        with np.errstate(invalid="ignore"):
            r = -b - np.sqrt(disc)
        ok = (disc >= 0) & (r > 0)
        best = np.where(ok & (r < best), r, best)
    return best


def _walk(t: np.ndarray, start, end) -> np.ndarray:
    """Straight walk from ``start`` to ``end`` over the span of ``t`` (world, m)."""
    f = ((t - t[0]) / (t[-1] - t[0]))[:, None]
    return (1 - f) * np.asarray(start, float) + f * np.asarray(end, float)


def _tracklets(pose: Pose2D, t: np.ndarray, walkers: list[np.ndarray], rng) -> list[Tracklet]:
    """A laser's tracklets of ``walkers`` (each (S, 2) world) in a square yard."""
    static = _cast(pose, SQUARE)
    bg = BackgroundModel(static)
    scans = np.array([_cast(pose, SQUARE, [(w[s], 0.12) for w in walkers]) for s in range(t.size)])
    scans = scans + rng.normal(0.0, 0.005, scans.shape)
    return link_tracklets(t, scan_centres(scans, BEARINGS, bg))


def _background(pose: Pose2D) -> np.ndarray:
    r = _cast(pose, SQUARE)
    ok = np.isfinite(r)
    return np.stack([r[ok] * np.cos(BEARINGS[ok]), r[ok] * np.sin(BEARINGS[ok])], axis=1)


def test_fit_rigid_recovers_a_transform_exactly():
    rng = np.random.default_rng(1)
    b = rng.uniform(-3, 3, (7, 2))
    truth = Pose2D(1.5, -2.0, 2.8)
    pose = fit_rigid(transform_points(b, truth), b)
    dt, dyaw = pose_error(pose, truth)
    assert dt < 1e-9 and dyaw < 1e-12


def test_scan_centre_of_a_circle_is_its_centre():
    pose = Pose2D(0.0, 0.0, 0.0)
    bg = BackgroundModel(np.full(361, np.inf))
    for centre in ([4.0, 0.0], [2.5, 1.2], [8.0, -3.0]):
        r = _cast(pose, [], [(centre, 0.12)])
        c = scan_centres(r[None], BEARINGS, bg)[0]
        assert c.shape == (1, 2)
        # apex + radius along the middle bearing: off by at most half a beam laterally
        assert np.hypot(*(c[0] - centre)) < 0.5 * np.radians(0.5) * np.hypot(*centre) + 0.01


def test_tracklets_end_where_two_people_become_ambiguous():
    t = np.arange(0.0, 4.0, 0.1)
    a = _walk(t, [0.0, 0.0], [4.0, 0.0])
    b = _walk(t, [4.0, 0.1], [0.0, 0.1])  # passes within 0.1 m of a at t = 2 s
    centres = [np.array([a[s], b[s]]) for s in range(t.size)]
    tls = link_tracklets(t, centres, min_samples=5, min_extent_m=0.5)
    assert len(tls) == 4  # both walkers cut at the meeting, no swapped identity
    for tr in tls:
        on_a = np.allclose(tr.xy[:, 1], 0.0)
        on_b = np.allclose(tr.xy[:, 1], 0.1)
        assert on_a or on_b


def test_walls_of_a_square_yard_cannot_tell_the_laser_from_its_mirror():
    rng = np.random.default_rng(3)
    s0 = _background(P0) + rng.normal(0, 0.005, (_background(P0).shape))
    s1 = _background(P1) + rng.normal(0, 0.005, (_background(P1).shape))
    truth = compose(invert(P0), P1)
    mirror = Pose2D(0.0, 0.0, 0.0)  # the two corner views are the same scan
    fit_t = refine_pair(s1, s0, truth)
    fit_m = refine_pair(s1, s0, mirror)
    assert pose_error(fit_m.pose, truth)[0] > 10.0
    # the mirror explains the walls better than the truth (the two views are the same
    # scan, while the true pose overlaps them only in part): background alone fails
    assert fit_m.inlier_fraction > 0.99 > fit_t.inlier_fraction
    assert pose_error(fit_t.pose, truth)[0] < 0.05  # the truth is a fixed point, too
    m = match_scans(s1, s0, target_scan=(BEARINGS, _cast(P0, SQUARE)))
    assert pose_error(m.pose, truth)[0] > 10.0


def test_a_walker_seen_by_both_lasers_breaks_the_symmetry():
    rng = np.random.default_rng(5)
    t = np.round(np.arange(0.0, 12.0, 0.1), 6)
    walkers = [
        np.concatenate([_walk(t[:60], [-3.0, 2.5], [3.0, -1.0]), np.full((60, 2), 40.0)]),
        np.concatenate([np.full((60, 2), 40.0), _walk(t[60:], [2.0, 3.5], [-1.0, -3.5])]),
    ]
    tr0 = _tracklets(P0, t, walkers, rng)
    tr1 = _tracklets(P1, t, walkers, rng)
    assert len(tr0) == 2 and len(tr1) == 2
    cons = consensus(pair_hypotheses(tr0, tr1))
    truth = compose(invert(P0), P1)
    assert cons.n_support == 2 and cons.runner_up_support == 0
    dt, dyaw = pose_error(cons.pose, truth)
    assert dt < 0.3 and np.degrees(dyaw) < 2.0
    # from the people's transform the walls pull it in, the mirror stays out of reach
    fit = refine_pair(_background(P1), _background(P0), cons.pose, people=(cons.a, cons.b))
    dt, dyaw = pose_error(fit.pose, truth)
    assert dt < 0.05 and np.degrees(dyaw) < 0.5
    assert fit.people_rms_m < 0.1
    # same input → same output
    again = consensus(pair_hypotheses(tr0, tr1))
    assert again.pose == cons.pose and np.array_equal(again.a, cons.a)


def _info(sx: float, sy: float, syaw: float) -> np.ndarray:
    return np.diag([1 / sx**2, 1 / sy**2, 1 / syaw**2])


def test_relaxation_weights_two_measurements_of_one_pair():
    h = _info(0.01, 0.01, 0.001)
    cs = [
        Constraint(0, 1, Pose2D(2.0, 0.0, 0.0), 3 * h, True, 1.0),
        Constraint(0, 1, Pose2D(2.1, 0.0, 0.0), h, True, 1.0),
    ]
    rel = relax(2, cs)
    assert rel.poses[1] is not None
    assert rel.poses[1].x == pytest.approx(2.025, abs=1e-6)  # information-weighted mean
    assert rel.poses[1].y == pytest.approx(0.0, abs=1e-9)


def test_relaxation_over_a_loop_of_three_lasers_rejects_a_mirror_match():
    truth = [Pose2D(0.0, 0.0, 0.0), Pose2D(6.0, 1.0, np.pi), Pose2D(3.0, -4.0, np.pi / 2)]
    rng = np.random.default_rng(9)
    h = _info(0.02, 0.02, 0.002)

    def rel_pose(i, j, noise=True):
        p = compose(invert(truth[i]), truth[j])
        if noise:
            e = rng.normal(0, [0.01, 0.01, 0.001])
            p = compose(Pose2D(*e), p)
        return p

    mirror = compose(Pose2D(0.0, 0.0, np.pi), rel_pose(1, 2, noise=False))
    cs = [
        Constraint(0, 1, rel_pose(0, 1), h, True, 30.0),
        Constraint(1, 2, mirror, h, False, 500.0),  # background-only, wrong
        Constraint(1, 2, rel_pose(1, 2), h, True, 20.0),
        Constraint(0, 2, rel_pose(0, 2), h, True, 25.0),
    ]
    rel = relax(3, cs)
    assert rel.rejected == [1]
    assert rel.used == [0, 2, 3]
    assert all(rel.confident)
    for k in (1, 2):
        dt, dyaw = pose_error(rel.poses[k], truth[k])
        assert dt < 0.05 and np.degrees(dyaw) < 0.5
    assert max(r[0] for r in rel.residuals) < 0.05
    # a laser reached only through a background-only pair is not confident
    lone = relax(3, [cs[0], cs[1]])
    assert lone.confident == [True, True, False]


def test_tracking_poses_fall_back_to_the_stored_ones_when_not_confident():
    from pipeline.laser.registration import choose_poses

    stored = [P0, P1]
    relative = [Pose2D(0.0, 0.0, 0.0), compose(invert(P0), P1)]
    report = {"confident": True, "fallback_reasons": []}
    poses, used = choose_poses("estimated", stored, relative, report)
    assert used == "estimated" and report["fallback"] is None
    assert pose_error(poses[1], P1)[0] < 1e-9  # the rig placed by the anchor's pose
    report = {"confident": False, "fallback_reasons": ["laser2: no constraint"]}
    poses, used = choose_poses("estimated", stored, relative, report)
    assert used == "stored" and poses == stored
    assert report["used_for_tracking"] == "stored" and "laser2" in report["fallback"]
    assert choose_poses("stored", stored, relative, {"confident": True})[1] == "stored"


def test_static_points_are_the_median_of_the_static_readings():
    from pipeline.laser.registration import static_points

    bearings = np.array([0.0, np.pi / 2, -np.pi / 2])
    # beam 0: wall at 2 m, noisy, a person once; beam 1: nothing; beam 2: wall at 3 m
    scans = np.array(
        [[2.00, np.inf, 3.0], [2.02, np.inf, 3.0], [1.98, np.inf, 3.0], [1.20, np.inf, 3.0]],
        np.float32,
    )
    bg = BackgroundModel(np.array([2.02, np.inf, 3.0]))  # a high percentile: too long
    pts = static_points([scans[:2], scans[2:]], bg, bearings)
    np.testing.assert_allclose(pts, [[2.0, 0.0], [0.0, -3.0]], atol=1e-6)
    # without scans: the model's own ranges
    np.testing.assert_allclose(static_points([], bg, bearings), [[2.02, 0], [0, -3]], atol=1e-9)
