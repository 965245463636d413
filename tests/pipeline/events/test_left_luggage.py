"""Left-luggage models on hand-built ground-plane scenes with closed-form answers.

Conventions of every scene: 25 fps, a luggage item (id 7) at the origin whose
track starts at the drop-off frame 100; the owner (id 1) stands 0.5 m east of it
and leaves along +x. With the owner walking at v m/s from frame w, its distance
is 0.5 + v (f − w) / 25, so the warning run (> 2 m) starts at the first f with
f − w > 37.5 / v and the alarm run (> 3 m) at the first f with f − w > 62.5 / v;
events come 30 s = 750 frames later. Crossings fall between frames so no test
depends on a distance landing exactly on a threshold.
"""

from __future__ import annotations

import numpy as np
import pytest

from contracts.pets_rules import pets_reference_events
from pipeline.events.left_luggage import (
    LeftLuggageConfig,
    abandon_model,
    detect_left_luggage,
    drop_off_model,
)
from pipeline.events.tracks import grid_tracks

FPS = 25.0
N = 750  # 30 s


def owner_leaving(frames: np.ndarray, pw, walk_from: int = 200, v: float = 1.0) -> np.ndarray:
    end = walk_from + round(20.0 / v * FPS)  # walks 20 m then stops
    x = pw(frames, [(walk_from, 0.5), (end, 20.5)])
    return np.stack([x, np.zeros_like(x)], axis=1)


def luggage(frames: np.ndarray) -> np.ndarray:
    return np.zeros((frames.size, 2))


def scene(
    make_tracks,
    extra: dict | None = None,
    n_frames: int = 2000,
    lug_stop: int | None = None,
    owner_xy: np.ndarray | None = None,
    pw=None,
):
    f = np.arange(n_frames)
    lf = np.arange(100, n_frames if lug_stop is None else lug_stop + 1)
    tracks = {
        1: ("human", f, owner_xy if owner_xy is not None else owner_leaving(f, pw)),
        7: ("luggage", lf, luggage(lf)),
    }
    tracks.update(extra or {})
    return make_tracks(tracks, fps=FPS)


def events_of(result) -> list[tuple[str, int]]:
    return [(e["type"], e["frame"]) for e in result.events]


@pytest.mark.parametrize(
    ("v", "warning_start", "alarm_start"),
    [
        (1.0, 200 + 38, 200 + 63),  # 37.5 → 38, 62.5 → 63
        (0.8, 200 + 47, 200 + 79),
    ],  # 46.875 → 47, 78.125 → 79
)
@pytest.mark.parametrize("smoothing", [1, 5])
def test_owner_walks_away_in_a_straight_line(
    make_tracks, pw, v, warning_start, alarm_start, smoothing
) -> None:
    f = np.arange(2000)
    tracks = scene(make_tracks, owner_xy=owner_leaving(f, pw, v=v), pw=pw)
    result = detect_left_luggage(tracks, LeftLuggageConfig(smoothing_frames=smoothing))
    report = result.to_dict()
    assert report["events"] == [
        {"type": "warning", "frame": warning_start + N, "luggage_id": 7, "owner_id": 1},
        {"type": "alarm", "frame": alarm_start + N, "luggage_id": 7, "owner_id": 1},
    ]
    assert report["drop_offs"] == [
        {
            "luggage_id": 7,
            "owner_id": 1,
            "frame": 100,
            "posterior": pytest.approx(0.99**3 / (0.99**3 + 0.5**3)),
        }
    ]
    assert report["luggage"] == [{"id": 7, "xy": [0.0, 0.0]}]
    assert report["persons_involved"] == 1
    # per-frame posteriors for plotting
    i = int(np.flatnonzero(result.frames == warning_start)[0])
    warn = result.abandon_posterior[("warning", 7, 1)]
    assert warn[i] == pytest.approx(0.99**2 / (0.99**2 + 0.25))
    assert np.nanmax(np.delete(warn, [i, i + 1])) < 0.5  # high only at the crossing (lag 2)
    drop = result.drop_off_posterior[(7, 1)]
    assert drop[100] > 0.8 and drop[101] > 0.8 and drop[102] < 0.1


def test_owner_re_attends_after_20_s_and_the_run_restarts(make_tracks, pw) -> None:
    f = np.arange(2000)
    # out to 10.5 m (frames 200–450), wait, back to 0.5 m (500–750), stand 5 s, leave again
    x = pw(f, [(200, 0.5), (450, 10.5), (500, 10.5), (750, 0.5), (875, 0.5), (1375, 20.5)])
    owner = np.stack([x, np.zeros_like(x)], axis=1)
    # first warning run 238..712 (19 s) is cut when the owner is back within 2 m at 713
    result = detect_left_luggage(scene(make_tracks, owner_xy=owner, pw=pw))
    assert events_of(result) == [("warning", 875 + 38 + N), ("alarm", 875 + 63 + N)]
    # nothing fires 30 s after the first departure
    assert ("warning", 238 + N) not in events_of(result)


@pytest.mark.parametrize(("speed", "interrupts"), [(1.0, False), (0.5, True)])
def test_passer_by_within_one_metre(make_tracks, pw, speed: float, interrupts: bool) -> None:
    # passer-by on y = 0.6 m: inside 1 m while |x| <= 0.8 m, i.e. 1.6 m of path:
    # 1.6 s at 1 m/s (no attendance), 3.2 s at 0.5 m/s (attendance)
    f = np.arange(500, 1500)
    x = -10.02 + speed * (f - 500) / FPS
    passer = ("human", f, np.stack([x, np.full_like(x, 0.6)], axis=1))
    result = detect_left_luggage(scene(make_tracks, {2: passer}, pw=pw))
    if not interrupts:
        assert events_of(result) == [("warning", 238 + N), ("alarm", 263 + N)]
    else:
        # close while x in [-0.8, 0.8]: frames 961..1040 at 0.5 m/s; restart at 1041
        assert events_of(result) == [("warning", 1041 + N), ("alarm", 1041 + N)]
    assert result.persons_involved == 2


@pytest.mark.parametrize(("n_near", "min_s", "involved"), [(20, 1.0, 1), (25, 1.0, 2), (1, 0.0, 2)])
def test_persons_involved_need_a_minimum_time_near_the_bag(
    make_tracks, pw, n_near: int, min_s: float, involved: int
) -> None:
    # a fragment track 2 m from the bag for n_near frames (1 s = 25 frames at 25 fps)
    f = np.arange(300, 300 + n_near)
    frag = ("human", f, np.tile([2.0, 0.0], (n_near, 1)))
    cfg = LeftLuggageConfig(involved_min_s=min_s)
    result = detect_left_luggage(scene(make_tracks, {2: frag}, pw=pw), cfg)
    assert result.persons_involved == involved


def test_second_party_standing_at_half_a_metre_for_5_s(make_tracks, pw) -> None:
    # second party walks up along +y at 1 m/s from 10.02 m (frame 600), stands at 0.5 m
    # from 838 to 963, then walks away: within 1 m on frames 826..975 (6 s)
    f = np.arange(600, 1400)
    y = pw(f, [(600, -10.02), (838, -0.5), (963, -0.5), (1463, -20.5)])
    second = ("human", f, np.stack([np.zeros_like(y), y], axis=1))
    result = detect_left_luggage(scene(make_tracks, {3: second}, pw=pw))
    # the owner is beyond 3 m by then, so both runs restart at 976
    assert events_of(result) == [("warning", 976 + N), ("alarm", 976 + N)]
    assert result.persons_involved == 2


@pytest.mark.parametrize(
    ("lug_stop", "expected"),
    [(987, []), (988, [("warning", 988)]), (1013, [("warning", 988), ("alarm", 1013)])],
)
def test_luggage_picked_up_before_the_event(make_tracks, pw, lug_stop, expected) -> None:
    result = detect_left_luggage(scene(make_tracks, lug_stop=lug_stop, pw=pw))
    assert events_of(result) == expected


def test_temporary_set_down_is_picked_up_without_events(make_tracks, pw) -> None:
    f = np.arange(1500)
    # owner steps 4 m away for 10 s, comes back and picks the luggage up at frame 700
    x = pw(f, [(200, 0.5), (300, 4.5), (550, 4.5), (650, 0.5)])
    owner = np.stack([x, np.zeros_like(x)], axis=1)
    result = detect_left_luggage(
        scene(make_tracks, owner_xy=owner, n_frames=1500, lug_stop=700, pw=pw)
    )
    assert result.events == []
    assert [d["frame"] for d in result.drop_offs] == [100]
    assert result.persons_involved == 1


def test_closest_person_is_the_owner(make_tracks, pw) -> None:
    f = np.arange(2000)
    friend = ("human", f, np.tile([0.0, 1.2], (f.size, 1)))  # stays at 1.2 m forever
    result = detect_left_luggage(scene(make_tracks, {4: friend}, pw=pw))
    assert [d["owner_id"] for d in result.drop_offs] == [1]
    # the friend stays within 2 m but beyond 1 m: no attendance, the owner's rule fires
    assert events_of(result) == [("warning", 238 + N), ("alarm", 263 + N)]
    assert result.persons_involved == 2


def test_a_track_born_with_the_bag_is_not_its_owner(make_tracks, pw) -> None:
    # a piece of silhouette split off with the bag: born 2 frames before it, closer to it
    # than the carrier (0.3 m vs the owner's 0.5 m), gone after 1.3 s
    piece_f = np.arange(98, 131)
    piece = ("human", piece_f, np.tile([0.0, 0.3], (piece_f.size, 1)))
    tracks = scene(make_tracks, {4: piece}, pw=pw)
    result = detect_left_luggage(tracks)
    assert [d["owner_id"] for d in result.drop_offs] == [1]
    assert events_of(result) == [("warning", 238 + N), ("alarm", 263 + N)]
    # without the rule (nor the owner window and chain) the piece is the owner: it is
    # gone at frame 131, the clocks start
    old = detect_left_luggage(
        tracks, LeftLuggageConfig(carrier_min_s=0.0, owner_window_s=0.0, handoff_m=0.0)
    )
    assert [d["owner_id"] for d in old.drop_offs] == [4]
    assert events_of(old)[0][1] < 238 + N
    # when every candidate is young (the carrier's track began 0.4 s before the bag's),
    # the closest one is still the owner
    f = np.arange(90, 2000)
    lf = np.arange(100, 2000)
    young = make_tracks(
        {1: ("human", f, owner_leaving(f, pw)), 7: ("luggage", lf, luggage(lf))}, fps=FPS
    )
    assert [d["owner_id"] for d in detect_left_luggage(young).drop_offs] == [1]


def test_nobody_close_at_appearance_means_no_drop_off(make_tracks, pw) -> None:
    f = np.arange(2000)
    far_owner = np.tile([1.8, 0.0], (f.size, 1))
    result = detect_left_luggage(scene(make_tracks, owner_xy=far_owner, pw=pw))
    assert result.drop_offs == [] and result.events == [] and result.luggage == []


def test_contextual_rule_ablation_static_luggage_and_walker(make_tracks) -> None:
    # a static "luggage" present from the first frame (E1 unknown: no drop-off) and a
    # person walking past on y = 1 m at 1 m/s: distance <= 2 m while |x| <= √3,
    # <= 3 m while |x| <= √8
    f = np.arange(1200)
    x = -10.02 + f / FPS
    tracks = make_tracks(
        {
            5: ("luggage", f, np.zeros((f.size, 2))),
            2: ("human", f, np.stack([x, np.ones_like(x)], axis=1)),
        },
        fps=FPS,
    )
    contextual = detect_left_luggage(tracks)
    assert contextual.to_dict() == {
        "events": [],
        "luggage": [],
        "persons_involved": 0,
        "drop_offs": [],
    }
    ablation = detect_left_luggage(tracks, LeftLuggageConfig(contextual_rule=False))
    # x > √3 = 1.732 from frame 294 (x = 1.74); x > √8 = 2.828 from frame 322 (x = 2.86)
    assert events_of(ablation) == [("warning", 294 + N), ("alarm", 322 + N)]
    assert ablation.to_dict()["luggage"] == [{"id": 5, "xy": [0.0, 0.0]}]


def test_contextual_rule_ablation_adds_passer_by_events(make_tracks, pw) -> None:
    f = np.arange(500, 1700)
    x = -10.02 + (f - 500) / FPS
    passer = ("human", f, np.stack([x, np.full_like(x, 0.6)], axis=1))
    tracks = scene(make_tracks, {2: passer}, n_frames=2000, pw=pw)
    contextual = detect_left_luggage(tracks)
    ablation = detect_left_luggage(tracks, LeftLuggageConfig(contextual_rule=False))
    assert len(contextual.events) == 2
    # the passer leaves 2 m (x > √3.64) at frame 799 and 3 m (x > √8.64) at frame 824
    extra = [(e["type"], e["frame"]) for e in ablation.events if e["owner_id"] == 2]
    assert extra == [("warning", 799 + N), ("alarm", 824 + N)]
    assert len(ablation.events) == 4


@pytest.mark.parametrize("refire", [False, True])
def test_fires_once_unless_refire(make_tracks, pw, refire: bool) -> None:
    f = np.arange(3200)
    # leave at 200 (warning 988, alarm 1013), come back at ~1100, leave again at 1300
    x = pw(f, [(200, 0.5), (700, 20.5), (1000, 20.5), (1500, 0.5), (1600, 0.5), (2100, 20.5)])
    owner = np.stack([x, np.zeros_like(x)], axis=1)
    result = detect_left_luggage(
        scene(make_tracks, owner_xy=owner, n_frames=3200, pw=pw), LeftLuggageConfig(refire=refire)
    )
    first = [("warning", 238 + N), ("alarm", 263 + N)]
    second = [("warning", 1600 + 38 + N), ("alarm", 1600 + 63 + N)]
    assert events_of(result) == (first + second if refire else first)


def test_config_validation() -> None:
    with pytest.raises(ValueError, match=r"can never be exceeded.*0\.8859"):
        LeftLuggageConfig(drop_off_threshold=0.9)
    with pytest.raises(ValueError, match="smoothing_frames"):
        LeftLuggageConfig(smoothing_frames=4)
    with pytest.raises(ValueError, match="alarm_distance_m"):
        LeftLuggageConfig(alarm_distance_m=-3.0)
    assert LeftLuggageConfig().replace(alarm_distance_m=4.0).alarm_distance_m == 4.0


def test_models_are_the_papers() -> None:
    cfg = LeftLuggageConfig()
    drop = drop_off_model(cfg)
    post = drop.posterior({"E1": [1, 1, 0], "E2": [1, 1, 1], "E3": [1.0, 2.0, 1.0]})["drop_off"]
    np.testing.assert_allclose(
        post,
        [
            0.99**3 / (0.99**3 + 0.125),
            0.99**2 * 0.01 / (0.99**2 * 0.01 + 0.125),
            0.99**2 * 0.01 / (0.99**2 * 0.01 + 0.125),
        ],
    )
    ab = abandon_model(cfg, 3.0)
    post = ab.posterior({"E1": [2.9, 3.1], "E2": [3.1, 3.2]})["abandon"]
    np.testing.assert_allclose(post, [0.99**2 / (0.99**2 + 0.25), 0.01 * 0.99 / (0.0099 + 0.25)])


def _random_walker(
    rng: np.random.Generator, n: int, start_xy, near_p: float, close_p: float
) -> np.ndarray:
    """Waypoint walker at 1.2 m/s with random dwells; waypoints near/far/very close."""
    xy = np.empty((n, 2))
    pos = np.asarray(start_xy, dtype=float)
    f = 0
    while f < n:
        dwell = int(rng.integers(10, 400))
        xy[f : f + dwell] = pos
        f += dwell
        u = rng.random()
        if u < close_p:
            r = rng.uniform(0.2, 0.95)
        elif u < close_p + near_p:
            r = rng.uniform(1.0, 4.0)
        else:
            r = rng.uniform(6.0, 25.0)
        ang = rng.uniform(0, 2 * np.pi)
        target = r * np.array([np.cos(ang), np.sin(ang)])
        steps = max(1, int(np.linalg.norm(target - pos) / (1.2 / FPS)))
        path = pos + (target - pos) * (np.arange(1, steps + 1)[:, None] / steps)
        xy[f : f + steps] = path[: max(0, min(steps, n - f))]
        f += steps
        pos = target
    return xy


@pytest.mark.parametrize("refire", [False, True])
def test_bayesian_pipeline_matches_the_truth_definition(make_tracks, refire: bool) -> None:
    """On random scenes the Bayesian pipeline reproduces the PETS rule set exactly."""
    rng = np.random.default_rng(20060618)
    cfg = LeftLuggageConfig(smoothing_frames=1, refire=refire)
    n_events = n_changed = 0
    for _ in range(25):
        n = 4000
        f = np.arange(n)
        drop = int(rng.integers(30, 200))
        stop = int(rng.integers(n // 2, n))
        owner = _random_walker(rng, n, (0.5, 0.0), near_p=0.2, close_p=0.05)
        owner[: drop + 1] = [0.5, 0.0]
        specs = {
            1: ("human", f, owner),
            7: ("luggage", np.arange(drop, stop + 1), np.zeros((stop + 1 - drop, 2))),
        }
        for pid in (2, 3, 4):
            start = rng.uniform(-20, 20, size=2)
            specs[pid] = ("human", f, _random_walker(rng, n, start, near_p=0.3, close_p=0.2))
        tracks = make_tracks(specs, fps=FPS)
        result = detect_left_luggage(tracks, cfg)
        grid = grid_tracks(tracks, 1)
        d = {pid: np.hypot(*grid.xy[grid.row(pid)].T) for pid in (1, 2, 3, 4)}
        ref = pets_reference_events(
            d[1], np.stack([d[2], d[3], d[4]]), start=drop, stop=stop, fps=FPS, refire=refire
        )
        expected = sorted([(t, int(i)) for t in ref for i in ref[t]], key=lambda e: (e[1], e[0]))
        got = sorted(events_of(result), key=lambda e: (e[1], e[0]))
        assert got == expected
        assert [x["frame"] for x in result.drop_offs] == [drop]
        n_events += len(got)
        alone = pets_reference_events(
            d[1], np.zeros((0, n)), start=drop, stop=stop, fps=FPS, refire=refire
        )
        n_changed += alone != ref
    # the random scenes do exercise the rule, including second-party interruptions
    assert n_events >= 20
    assert n_changed >= 3


def test_shipped_model_files_match_the_code_models() -> None:
    from pipeline.events.model_file import load_event_model
    from pipeline.events.models import model_path

    cfg = LeftLuggageConfig()
    grid = np.array(np.meshgrid([0.0, 1.0], [0.0, 1.0], [0.5, 1.49, 1.51, 4.0])).reshape(3, -1)
    ev = {"E1": grid[0], "E2": grid[1], "E3": grid[2]}
    np.testing.assert_allclose(
        load_event_model(model_path("drop_off")).posterior_array(ev),
        drop_off_model(cfg).posterior_array(ev),
    )
    d = np.array(np.meshgrid([1.0, 2.9, 3.1, 5.0], [1.0, 2.9, 3.1, 5.0])).reshape(2, -1)
    ev2 = {"E1": d[0], "E2": d[1]}
    np.testing.assert_allclose(
        load_event_model(model_path("abandon")).posterior_array(ev2),
        abandon_model(cfg, 3.0).posterior_array(ev2),
    )


def test_a_companion_closer_for_a_moment_is_not_the_owner(make_tracks) -> None:
    # carrier 1 stands 0.5 m from the bag; companion 2 stands 0.8 m from it but steps to
    # 0.3 m for the 10 frames around the drop-off (frame 100)
    f, lf = np.arange(0, 400), np.arange(100, 400)
    comp = np.where(np.abs(f - 100)[:, None] <= 5, [0.0, 0.3], [0.0, 0.8])
    tracks = make_tracks(
        {1: ("human", f, np.tile([0.5, 0.0], (f.size, 1))), 2: ("human", f, comp),
         7: ("luggage", lf, np.zeros((lf.size, 2)))}, fps=FPS)  # fmt: skip
    assert [d["owner_id"] for d in detect_left_luggage(tracks).drop_offs] == [1]
    one_frame = detect_left_luggage(tracks, LeftLuggageConfig(owner_window_s=0.0))
    assert [d["owner_id"] for d in one_frame.drop_offs] == [2]


def test_a_companion_swept_past_the_drop_is_not_the_owner(make_tracks) -> None:
    # carrier 1 stands still 0.7 m east of the bag the whole time; companion 2 stands
    # 0.5 m north of it (closer) but swings 1 m east and back over the 0.8 s
    # around the drop-off (frame 100), as a walk-with companion does while the carrier
    # turns to set the bag down (pets-s6 seeds 5, 17, 28, 30, 34)
    f, lf = np.arange(0, 400), np.arange(100, 400)
    k = np.clip((f - 90) / 20.0, 0.0, 1.0)  # 0 → 1 over frames 90–110
    swing = np.sin(np.pi * k)  # out and back, m (the bag stays within 1.5 m of both)
    comp = np.stack([swing, np.full(f.size, 0.5)], axis=1)
    tracks = make_tracks(
        {1: ("human", f, np.tile([0.7, 0.0], (f.size, 1))), 2: ("human", f, comp),
         7: ("luggage", lf, np.zeros((lf.size, 2)))}, fps=FPS)  # fmt: skip
    assert [d["owner_id"] for d in detect_left_luggage(tracks).drop_offs] == [1]
    # without the rule the companion is the owner: his median distance over ±2 s is 0.5 m
    off = detect_left_luggage(tracks, LeftLuggageConfig(setdown_still_m=0.0))
    assert [d["owner_id"] for d in off.drop_offs] == [2]
    # both swept (nobody stood still): the closest one over the window, as before
    both = make_tracks(
        {1: ("human", f, np.stack([np.full(f.size, 0.7), -swing], axis=1)),
         2: ("human", f, comp), 7: ("luggage", lf, np.zeros((lf.size, 2)))}, fps=FPS)  # fmt: skip
    assert [d["owner_id"] for d in detect_left_luggage(both).drop_offs] == [2]
