"""Up-front budgets and hostile specs (issue 13.3 and 13.4): one error, before any work."""

from __future__ import annotations

import copy
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from contracts.errors import VigilError
from scenarios import budget
from scenarios.budget import (
    MAX_ACTORS,
    MAX_CAMERA_FRAMES,
    MAX_KEYFRAMES,
    MAX_OBJECT_TICKS,
    MAX_TICKS,
    check_budget,
    check_duration,
    check_object_ticks,
    check_session,
    expected_generated_actors,
    tick_count,
)
from scenarios.registry import registered, resolve
from scenarios.spec import load_spec, spec_from_dict

SPECS = Path(__file__).resolve().parents[2] / "scenarios" / "specs"


def bomb(levels: int = 9) -> str:
    """The billion laughs of the issue as a spec's ``name`` (the first field: its error
    message used to quote the whole input)."""
    lines = ["description: billion laughs", "duration: 10"]
    lines.append('a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]')
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    lines.append(f"name: *a{levels - 1}")
    return "\n".join(lines) + "\n"


def test_alias_bomb_spec_is_one_error_within_a_second(tmp_path: Path) -> None:
    p = tmp_path / "bomb.yaml"
    p.write_text(bomb())
    assert p.stat().st_size < 600
    t0 = time.process_time()
    with pytest.raises(VigilError) as info:
        load_spec(p)
    assert time.process_time() - t0 < 1.0
    assert info.value.file == str(p.resolve())
    assert "nodes once aliases are expanded" in info.value.problem


def test_alias_bomb_in_an_extends_base_is_caught(tmp_path: Path) -> None:
    (tmp_path / "base.yaml").write_text(bomb())
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.yaml\nname: child\n")
    with pytest.raises(VigilError, match="alias bomb") as info:
        load_spec(child)
    assert info.value.file.endswith("base.yaml")


def test_tick_count_closed_form() -> None:
    assert tick_count(120.0, 25.0) == 3001  # pets-s1: 0 … 120 s inclusive
    assert tick_count(12600.0, 20.0) == 252_001  # courtyard, 3.5 h
    assert tick_count(0.1, 3.0) == 1


@pytest.mark.parametrize("value", [1e7, 1e12, 1e300, math.inf, math.nan, 0.0, -1.0, "ten"])
def test_duration_range(value: Any) -> None:
    with pytest.raises(VigilError) as info:
        check_duration(value, field="--duration")
    assert info.value.field == "--duration"


def test_duration_at_the_limit_is_a_duration() -> None:
    assert check_duration("1e6") == 1e6


def test_the_issues_spec_is_rejected_at_load(tmp_path: Path) -> None:
    # duration 1e6 s at 1000 Hz was inside the old limits and allocated 7.45 GiB of tick
    # times (1e9 float64) up front
    p = tmp_path / "long.yaml"
    p.write_text(f"extends: {SPECS / 'pets-s1.yaml'}\nduration: 1.0e6\ntick_hz: 1000\n")
    with pytest.raises(VigilError) as info:
        load_spec(p)
    assert info.value.field == "duration"
    assert "1,000,000,001 ticks, more than the limit of 10,000,000" in info.value.problem


def test_ticks_limit_is_exact() -> None:
    spec, _ = resolve("pets-s1")  # 25 Hz: 399,999.96 s is 10,000,000 ticks
    check_session(spec, (MAX_TICKS - 1) / 25.0)
    with pytest.raises(VigilError, match="10,000,001 ticks"):
        check_session(spec, MAX_TICKS / 25.0)


def test_frames_times_cameras() -> None:
    spec, _ = resolve("pets-s1")  # four 25 fps cameras; cam3 alone when selected
    check_budget(spec, (MAX_CAMERA_FRAMES - 1) / 25.0, render=True, cameras=["cam3"])
    with pytest.raises(VigilError) as info:
        check_budget(spec, MAX_CAMERA_FRAMES / 25.0, render=True, cameras=["cam3"])
    assert info.value.field == "sensors.cameras"
    check_budget(spec, (MAX_CAMERA_FRAMES / 4 - 1) / 25.0, render=True)
    with pytest.raises(VigilError, match="with 4 camera"):
        check_budget(spec, MAX_CAMERA_FRAMES / 4 / 25.0, render=True)
    check_budget(spec, MAX_CAMERA_FRAMES / 25.0, render=False)  # --no-render: no frames


def test_laser_readings(monkeypatch: pytest.MonkeyPatch) -> None:
    spec, _ = resolve("courtyard")  # two lasers of 361 beams at 10 Hz
    monkeypatch.setattr(budget, "MAX_LASER_READINGS", 2 * 361 * 1001)
    check_budget(spec, 100.0, render=False)  # 1,001 scans each
    with pytest.raises(VigilError, match="722,722") as info:
        check_budget(spec, 100.1, render=False)  # 1,002 scans each
    assert info.value.field == "sensors.lasers"
    check_budget(spec, 100.1, render=False, lasers=False)  # --no-lasers


def test_expected_population_closed_form(base_spec: dict[str, Any]) -> None:
    d = copy.deepcopy(base_spec)
    d["population"] = [
        {
            "kind": "poisson_routes",
            "routes": [{"name": "r", "path": [[-4, 0], [4, 0]], "rate_per_min": 6.0}],
            "t_start": 10.0,
            "group_prob": 0.5,
            "group_size": [2, 4],
            "follow_prob": 0.25,
        },
        {
            "kind": "burst",
            "at": 5.0,
            "count": 7,
            "routes": [{"name": "b", "path": [[0, -4], [0, 4]]}],
        },
    ]
    spec = spec_from_dict(d)
    # 6/min over 100 s = 10 arrivals × (1 + 0.5 × 3 + 0.25) people, plus the burst's 7
    assert expected_generated_actors(spec, 110.0) == pytest.approx(10 * 2.75 + 7)
    assert expected_generated_actors(spec, 4.0) == 0  # before t_start and the burst


def test_runaway_population_is_refused_before_expansion(base_spec: dict[str, Any]) -> None:
    d = copy.deepcopy(base_spec)
    d["population"] = [
        {
            "kind": "poisson_routes",
            "routes": [
                {"name": f"r{i}", "path": [[-4, i * 0.1], [4, i * 0.1]], "rate_per_min": 60}
                for i in range(20)
            ],
        }
    ]
    d["duration"] = 10.0
    spec = spec_from_dict(d)
    with pytest.raises(VigilError) as info:
        check_session(spec, 5000.0)  # 20 routes × 1/s × 5000 s = 100,000 people
    assert info.value.field == "population"
    assert f"more than the limit of {MAX_ACTORS:,}" in info.value.problem


def test_object_ticks_closed_form() -> None:
    # 10 s at 10 Hz = 101 ticks; a person from 2 s to 5 s: floor(30) + 2 = 32 ticks
    # (the window's rounding margin); one present until the end: min(101, 102) = 101
    assert check_object_ticks([(2.0, 5.0), (0.0, math.inf)], 0, 10.0, 10.0, 10.0) == 133
    assert check_object_ticks([(2.0, 5.0)], 2, 10.0, 10.0, 10.0) == 32 + 2 * 101
    with pytest.raises(VigilError, match="object-ticks") as info:
        check_object_ticks([(0.0, math.inf)] * 2, 0, MAX_OBJECT_TICKS / 20.0, 10.0, 10.0)
    assert info.value.field == "actors"


def test_left_luggage_series_count(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(budget, "MAX_OBJECT_TICKS", 1000)
    presence = [(0.0, 1.0)] * 20  # 20 people briefly, one bag
    check_object_ticks(presence, 0, 40.0, 1.0, 25.0)  # no luggage: no dense series
    with pytest.raises(VigilError, match="20 person tracks × 1,001 frames") as info:
        check_object_ticks(presence, 1, 40.0, 1.0, 25.0)
    assert info.value.field == "luggage"


def test_simulation_checks_before_allocating(tmp_path: Path) -> None:
    from sim.simulate import Simulation

    spec, _ = resolve("pets-s1")
    for d in (1e7, 1e12, 1e300):
        with pytest.raises(VigilError, match="longer than the limit"):
            Simulation(spec, duration=d, pose_people=False)
    with pytest.raises(VigilError, match="ticks, more than the limit"):
        Simulation(spec, duration=5e5, pose_people=False)


def test_lazy_tick_times_equal_the_full_array() -> None:
    from sim.simulate import Simulation

    spec, _ = resolve("pets-s1")
    sim = Simulation(spec, duration=20.0, pose_people=False)
    times = np.arange(sim.n_ticks) * sim.dt
    assert np.array_equal(sim.tick_times(0, sim.n_ticks), times)
    rng = np.random.default_rng(3)
    qs = [*times, *(times - 1e-9), *np.nextafter(times, np.inf), *rng.uniform(-1, 21, 500)]
    qs += [math.inf, -math.inf, math.nan, 0.0]
    for q in qs:
        assert sim.first_tick_at(float(q)) == int(np.searchsorted(times, q, side="left")), q


@pytest.mark.parametrize(
    "step",
    [
        {"play_pingpong": {"area": [-1, -1, 1, 1], "face": [2, 0], "duration": 1e9}},
        {
            "play_pingpong": {
                "area": [-1, -1, 1, 1],
                "face": [2, 0],
                "duration": 10,
                "step_m": [1e-300, 1e-300],
                "pause_s": 0,
            }
        },
        {"sit": {"duration": 1e12, "fidget_m": 0.1, "fidget_s": 0.01}},
    ],
    ids=["rally-of-1e9-s", "steps-of-1e-300-m", "fidgeting-for-1e12-s"],
)
def test_steps_that_never_end_hit_the_keyframe_limit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, step: dict[str, Any]
) -> None:
    import scenarios.behaviours as behaviours

    monkeypatch.setattr(behaviours, "MAX_KEYFRAMES", 5000)  # the same loop, sooner
    spec = {
        "name": "hostile",
        "description": "a step without end",
        "duration": 10,
        "tick_hz": 20,
        "environment": {
            "name": "room",
            "floor": {"x_min": -4, "y_min": -4, "x_max": 4, "y_max": 4},
        },
        "actors": [{"id": 1, "timeline": [{"enter": {"point": [0, 0]}}, step]}],
    }
    p = tmp_path / "hostile.yaml"
    p.write_text(yaml.safe_dump(spec))
    with pytest.raises(VigilError, match="more than 5,000 motion keyframes") as info:
        load_spec(p)
    assert info.value.field == f"actors[0].timeline[1].{next(iter(step))}"


def test_every_registered_scenario_is_inside_the_limits() -> None:
    assert MAX_KEYFRAMES >= 5 * 67_333  # the 3-h lab compiles about 67,000 keyframes
    for name in registered():
        spec, _ = resolve(name)
        check_budget(spec, render=True)
