"""Activity glue (pipeline.activity.run) on small synthetic track sets."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.activity.config import ActivityConfig, activity_config
from pipeline.activity.run import run_activity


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


def test_without_the_stationary_filter_the_sitters_are_ranked(lab_tracks):
    cfg = activity_config({"interactions": {"stationary_filter": False}})
    inter = run_activity(lab_tracks, cfg, environment="indoor")["interactions"]
    assert any(p["ids"] == [3, 4] for p in inter["ranked_pairs"])
    assert all(p["ids"] != [3, 4] for p in inter["stationary_false_positive_pairs"])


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
    cfg = activity_config({"clustering": {"outdoor_clusters": 2}, "anomaly": {"threshold": 1e-4}})
    doc = run_activity(tracks, cfg, environment="outdoor", session=session)
    flagged = [w["t_start"] for w in doc["anomaly"]["flagged"]]
    assert flagged == [3000.0]
    assert len(doc["anomaly"]["windows"]) == 20


def test_bad_environment_and_config_are_rejected(lab_tracks):
    with pytest.raises(ValueError):
        run_activity(lab_tracks, environment="space")
    from contracts.errors import VigilError

    with pytest.raises(VigilError):
        activity_config({"no_such_field": 1})


def _visit(rng, t0, seat, door=(-4.0, 0.0), sit_s=200.0):
    """Walk 8 s from a door to a seat, sit, walk back: (t, xy) at 10 Hz."""
    t = t0 + np.arange(0.0, 16.0 + sit_s, 0.1)
    door, seat = np.asarray(door, float), np.asarray(seat, float)
    f = np.clip(np.minimum(t - t0, t0 + 16.0 + sit_s - t) / 8.0, 0.0, 1.0)[:, None]
    return t, door + f * (seat - door) + rng.normal(0, 0.01, (t.size, 2))


def test_gaps_split_a_track_into_visits_and_places_reidentify_tracks():
    from pipeline.activity.run import place_identities, segment_tracks

    rng = np.random.default_rng(3)
    a1, a2 = _visit(rng, 0.0, (2.0, 3.0)), _visit(rng, 600.0, (2.05, 2.95))
    b = _visit(rng, 100.0, (-2.0, 3.0), sit_s=900.0)
    cfg = ActivityConfig()
    # one truth person with two visits: pieces, no change point at the gap
    joined = (np.concatenate([a1[0], a2[0]]), np.concatenate([a1[1], a2[1]]))
    segs, info = segment_tracks({1: joined}, cfg)
    assert len(info[1]["visits"]) == 2
    assert {s.piece for s in segs} == {0, 1}
    assert all(not (a1[0][-1] - 1 < c < a2[0][0] + 1) for c in info[1]["change_times"])
    # the tracker's view: three tracks, two of them the same desk at different times
    segs, _ = segment_tracks({10: a1, 11: b, 12: a2}, cfg)
    person, groups = place_identities(segs, cfg)
    assert person == {10: 10, 11: 11, 12: 10}
    assert sorted(g["tracks"] for g in groups) == [[10, 12], [11]]
    doc = run_activity({10: a1, 11: b, 12: a2}, cfg, environment="indoor")
    assert doc["identities"]["method"] == "place"
    pred = doc["prediction"]
    span = doc["session"]
    assert pred["train_until_s"] == pytest.approx(0.5 * (span[0] + span[1]))
    # models: the sequences (parts) before the split (tracks 10 and 11); test: after it
    assert pred["n_models"] == 2 and pred["n_persons"] == 2
    assert doc["prediction_by_track"]["n_persons"] == 2
    # two people at one desk at the same time stay two
    c = _visit(rng, 650.0, (2.0, 3.0), sit_s=100.0)
    segs, _ = segment_tracks({10: a1, 12: a2, 13: c}, cfg)
    person, _ = place_identities(segs, cfg)
    assert person[12] == 10 and person[13] == 13
