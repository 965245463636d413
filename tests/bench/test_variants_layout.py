"""The layout knobs of bench.variants: bag_shift_x / bag_shift_y move the event script,
layout_mirror mirrors it; entries slide along the floor edge; a bag moved off the floor
or out of cam3's view is one line naming the knob."""

from __future__ import annotations

import pytest

from bench.heldout import resolve_variant, scenario_label, scenario_name
from bench.variants import apply_knobs
from contracts.errors import VigilError
from scenarios.registry import resolve


def _steps(spec, actor_id: int) -> list[dict]:
    actor = next(a for a in spec.model_dump(mode="json")["actors"] if a["id"] == actor_id)
    return actor["timeline"]


def _step(spec, actor_id: int, kind: str) -> dict:
    return next(st[kind] for st in _steps(spec, actor_id) if kind in st)


def test_bag_shift_moves_the_event_script_not_the_background() -> None:
    spec, _ = resolve("pets-theft")
    moved = apply_knobs(spec, {"bag_shift_x": 2.0, "bag_shift_y": -1.0})
    assert _step(moved, 1, "set_down")["point"] == [2.5, -1.5]  # was [0.5, -0.5]
    assert _step(moved, 3, "walk")["to"][-1] == [2.55, -1.1]  # the thief walks to it
    assert _step(moved, 2, "talk")["face"] == [-0.3, 0.0]
    # the owner enters 0.5 m from the west edge: x stays, y moves along the edge
    assert _step(moved, 1, "enter")["point"] == [-11.5, -2.5]
    assert _steps(moved, 11) == _steps(spec, 11)  # background passer-by unchanged
    assert apply_knobs(spec, {"bag_shift_x": 0.0}) == spec


def test_seated_owner_bench_moves_with_the_script() -> None:
    spec, _ = resolve("pets-seated")
    moved = apply_knobs(spec, {"bag_shift_y": -3.0})
    benches = lambda s: sorted(tuple(p.center[:2]) for p in s.environment.props  # noqa: E731
                               if p.kind == "bench")  # fmt: skip
    assert (-0.5, -0.5) in benches(moved) and (-0.5, 2.5) not in benches(moved)
    assert (-3.0, -4.5) in benches(moved)  # the concourse's own bench stays
    assert _step(moved, 1, "set_down")["point"] == [0.4, -1.1]


def test_layout_mirror_flips_sides_and_headings() -> None:
    spec, _ = resolve("pets-s6")
    m = apply_knobs(spec, {"layout_mirror": 1})
    yb = -0.78  # mirror line: the bag's y
    assert _step(m, 1, "set_down")["point"] == [0.8, -0.78]
    assert _step(m, 1, "enter")["point"] == [-11.5, round(2 * yb + 4.0, 6)]
    assert _step(m, 2, "walk_with")["offset"] == [0.0, -0.75]


@pytest.mark.parametrize(
    ("knobs", "words"),
    [({"bag_shift_y": -9.8}, "off the floor"), ({"bag_shift_x": 9.0}, "out of view of cam3")],
)
def test_a_bag_moved_off_the_floor_or_view_is_one_line(knobs, words) -> None:
    spec, _ = resolve("pets-theft")
    with pytest.raises(VigilError) as err:
        apply_knobs(spec, knobs)
    msg = str(err.value)
    assert words in msg and f"knobs.{next(iter(knobs))}" in msg and "\n" not in msg


def test_heldout_variant_names() -> None:
    assert scenario_name("theft@bag_shift_x=2") == "pets-theft@bag_shift_x=2"
    assert scenario_label("pets-s1@layout_mirror=1") == "S1@layout_mirror=1"
    spec, _ = resolve_variant("pets-theft@bag_shift_x=1.5,layout_mirror=1")
    assert _step(spec, 1, "set_down")["point"] == [2.0, -0.5]


def test_variant_yaml_round_trips(tmp_path) -> None:
    from bench.variants import main

    out = tmp_path / "v.yaml"
    assert main(["pets-theft", "bag_shift_x=2", "bag_shift_y=-1.5", "--out", str(out)]) == 0
    spec, _ = resolve(str(out))
    base, _ = resolve("pets-theft")
    assert spec == apply_knobs(base, {"bag_shift_x": 2, "bag_shift_y": -1.5})
    assert main(["pets-theft", "bag_shift_x=40"]) == 2


def test_seed_checker_takes_variants() -> None:
    from bench.check import check_scenario

    res = check_scenario("pets-theft@bag_shift_x=2,layout_mirror=1", [3], 0.5)
    assert [r.ok for r in res] == [True]
