"""PETS left-luggage truth rules on hand-made trajectories with closed-form answers."""

from __future__ import annotations

import numpy as np

from sim.truth_events import events_document, luggage_truth

FPS = 25.0


def _frames(seconds: float) -> np.ndarray:
    return np.arange(int(seconds * FPS) + 1)


def _bag(frames: np.ndarray, start: int, xy=(0.0, 0.0), stop: int | None = None) -> np.ndarray:
    out = np.full((len(frames), 2), np.nan)
    out[start:stop] = xy
    return out


def _walk_away(frames, start_frame, speed, d0=0.5, stop_at=None):
    """Owner at d0 m east of the origin, walking east from ``start_frame`` at ``speed``."""
    t = (frames - start_frame) / FPS
    x = d0 + speed * np.clip(t, 0, None)
    if stop_at is not None:
        x = np.minimum(x, stop_at)
    return np.stack([x, np.zeros_like(x)], axis=1)


def test_straight_walk_away_closed_form():
    f = _frames(120)
    owner = _walk_away(f, 1000, speed=1.0)  # crosses 2 m after 1.5 s, 3 m after 2.5 s
    lt = luggage_truth(101, f, _bag(f, 500), 1, owner, {}, FPS)
    # first frame with d > 2: 1000 + 1.5*25 = 1037.5 -> 1038; + 750
    assert lt.warning_frame == 1038 + 750
    assert lt.alarm_frame == 1063 + 750
    assert lt.xy == (0.0, 0.0)
    assert lt.persons_involved == [1]


def test_owner_reattends_after_20_s_restarts_the_run():
    f = _frames(150)
    owner = _walk_away(f, 1000, speed=1.0, stop_at=4.0)
    back = 1000 + 20 * 25
    owner[back : back + 100] = [0.5, 0.0]  # back next to the bag for 4 s
    owner[back + 100 :] = [4.0, 0.0]  # then away again
    lt = luggage_truth(101, f, _bag(f, 500), 1, owner, {}, FPS)
    assert lt.alarm_frame == back + 100 + 750
    assert lt.warning_frame == back + 100 + 750


def test_passer_by_within_1m_briefly_does_not_attend():
    f = _frames(120)
    owner = _walk_away(f, 1000, speed=2.0, stop_at=10.0)
    # passer-by crosses at 0.6 m from the bag at 1.3 m/s: within 1 m for 1.23 s
    t = f / FPS
    px = -10.0 + 1.3 * (t - 30.0)
    passer = np.stack([px, np.full_like(px, 0.6)], axis=1)
    passer[t < 30.0] = np.nan
    lt = luggage_truth(101, f, _bag(f, 500), 1, owner, {2: passer}, FPS)
    alone = luggage_truth(101, f, _bag(f, 500), 1, owner, {}, FPS)
    assert lt.alarm_frame == alone.alarm_frame is not None
    assert lt.persons_involved == [1, 2]


def test_second_party_standing_by_the_bag_interrupts():
    f = _frames(150)
    owner = _walk_away(f, 1000, speed=2.0, stop_at=10.0)
    other = np.full((len(f), 2), np.nan)
    s = 1000 + 10 * 25
    other[s : s + 125] = [0.5, 0.5]  # 5 s at 0.71 m
    lt = luggage_truth(101, f, _bag(f, 500), 1, owner, {2: other}, FPS)
    assert lt.alarm_frame == s + 125 + 750


def test_bag_picked_up_before_30_s_fires_nothing():
    f = _frames(120)
    owner = _walk_away(f, 1000, speed=1.0, stop_at=3.5)
    lt = luggage_truth(101, f, _bag(f, 500, stop=1000 + 25 * 25), 1, owner, {}, FPS)
    assert lt.warning_frame is None and lt.alarm_frame is None


def test_owner_leaving_the_scene_counts_as_far():
    f = _frames(120)
    owner = np.full((len(f), 2), np.nan)
    owner[:1000] = [0.5, 0.0]
    lt = luggage_truth(101, f, _bag(f, 500), 1, owner, {}, FPS)
    assert lt.alarm_frame == 1000 + 750


def test_events_document_reference_check():
    f = _frames(120)
    lt = luggage_truth(101, f, _bag(f, 500, xy=(0.2, -0.4)), 1, _walk_away(f, 1000, 1.0), {}, FPS)
    doc = events_document(
        [lt],
        {
            "warning_frame": lt.warning_frame + 1,
            "alarm_frame": lt.alarm_frame,
            "luggage_xy": (0.2, -0.43),
            "persons": 1,
            "luggage": 1,
        },
    )
    assert [e["type"] for e in doc["events"]] == ["warning", "alarm"]
    assert doc["reference_check"]["matches_reference"] is True
    doc = events_document([lt], {"warning_frame": lt.warning_frame + 2})
    assert doc["reference_check"]["matches_reference"] is False
    assert "warning frame" in doc["reference_check"]["deviations"][0]


def test_agrees_with_pipeline_rule_set():
    """The truth writer and the pipeline's exact rule set implement one definition."""
    from contracts import pets_rules
    rng = np.random.default_rng(7)
    f = _frames(100)
    for _ in range(5):
        start = int(rng.integers(600, 900))
        owner = _walk_away(f, start, speed=float(rng.uniform(0.6, 1.8)), stop_at=8.0)
        other = np.full((len(f), 2), np.nan)
        s = start + int(rng.integers(100, 500))
        other[s : s + int(rng.integers(20, 200))] = [0.3, 0.6]
        lt = luggage_truth(101, f, _bag(f, 300), 1, owner, {2: other}, FPS)
        d_owner = np.hypot(owner[:, 0], owner[:, 1])
        d_other = np.hypot(other[:, 0], other[:, 1])
        ref = pets_rules.pets_reference_events(
            d_owner, [np.where(np.isnan(d_other), np.inf, d_other)], 300, len(f) - 1, FPS
        )
        assert (ref["warning"][0] if ref["warning"] else None) == lt.warning_frame
        assert (ref["alarm"][0] if ref["alarm"] else None) == lt.alarm_frame
