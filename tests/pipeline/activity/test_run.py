"""Activity glue (pipeline.activity.run) on small synthetic track sets."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.activity.run import ActivityConfig, activity_config, run_activity


def _still(rng, t, at, sigma=0.02):
    return np.asarray(at, float) + rng.normal(0, sigma, (t.size, 2))


def _wander(rng, t, centre, step=0.35):
    """Random walk of 0.35 m per 0.5 s, pulled back to ``centre`` (a ping-pong player)."""
    xy = np.zeros((t.size, 2))
    p = np.asarray(centre, float).copy()
    for i in range(t.size):
        if i and i % 5 == 0:
            a = rng.uniform(0, 2 * np.pi)
            p = p + step * np.array([np.cos(a), np.sin(a)]) + 0.3 * (centre - p)
        xy[i] = p
    return xy + rng.normal(0, 0.01, xy.shape)


@pytest.fixture
def lab_tracks():
    rng = np.random.default_rng(21)
    t = np.arange(0.0, 300.0, 0.1)
    players_a = _wander(rng, t, np.array([-2.0, 0.0]))
    players_b = _wander(rng, t, np.array([2.0, 0.0]))
    sitters = [_still(rng, t, (-3.0, 3.0)), _still(rng, t, (3.0, 3.0))]
    # a walker: sits 100 s, walks east 20 s at 1 m/s, sits again
    w = np.clip(t - 100.0, 0, 20)
    walker = np.stack([-2 + w, np.full_like(t, -3.0)], 1) + rng.normal(0, 0.02, (t.size, 2))
    return {1: (t, players_a), 2: (t, players_b), 3: (t, sitters[0]), 4: (t, sitters[1]),
            5: (t, walker)}  # fmt: skip


def test_lab_like_tracks_rank_the_players_first_and_flag_stationary_pairs(lab_tracks):
    doc = run_activity(lab_tracks, ActivityConfig(), environment="indoor")
    assert doc["n_tracks_segmented"] == 5
    # walker: sit | walk | sit, changes at 100 s and 120 s
    np.testing.assert_allclose(doc["tracks"]["5"]["change_times"], [100.0, 120.0], atol=1.5)
    inter = doc["interactions"]
    assert inter["ranked_pairs"][0]["ids"] == [1, 2]
    # the two sitters are similar but stationary: reported as such, never ranked
    assert any(p["ids"] == [3, 4] for p in inter["stationary_false_positive_pairs"])
    assert all(p["ids"] != [3, 4] for p in inter["ranked_pairs"])
    assert inter["n_stationary_candidates"] >= 1
    assert doc["markov_models"] == 5
    assert [r["history_length"] for r in doc["prediction"]["by_history"]] == list(range(7, 14))
    assert doc["anomaly"]["windows"] == []  # session (300 s) shorter than... one window
    assert doc["anomaly"]["note"]


def test_poisson_anomaly_flags_a_burst_window():
    rng = np.random.default_rng(5)
    tracks = {}
    session = (0.0, 6000.0)
    # crossings west → east, Poisson 2 per 5 min, plus 25 in the window 3000-3300 s
    starts = np.sort(np.concatenate([rng.uniform(0, 5980, 40), rng.uniform(3000, 3280, 25)]))
    for k, s0 in enumerate(starts):
        t = s0 + np.arange(0.0, 12.0, 0.1)
        x = -5 + (t - s0) * 0.8
        tracks[k] = (t, np.stack([x, 0.5 + rng.normal(0, 0.02, t.size)], 1))
    cfg = activity_config({"outdoor_clusters": 2, "anomaly_threshold": 1e-4})
    doc = run_activity(tracks, cfg, environment="outdoor", session=session)
    flagged = [w["t_start"] for w in doc["anomaly"]["flagged"]]
    assert flagged == [3000.0]
    assert len(doc["anomaly"]["windows"]) == 20


def test_bad_environment_and_config_are_rejected(lab_tracks):
    with pytest.raises(ValueError):
        run_activity(lab_tracks, environment="space")
    from sim.errors import VigilError

    with pytest.raises(VigilError):
        activity_config({"no_such_field": 1})
