"""The validity suite's knobs map to the spec fields they name (bench/variants.py), and
suite variants / pipelines / clips select and shape the cells (bench/suite.py)."""

from __future__ import annotations

import math

import pytest

from bench.suite import ScenarioEntry, Suite, check_suite, dataset_key, expand, load_suite
from bench.variants import apply_knobs, seated_owner_distance
from contracts.errors import VigilError
from scenarios.registry import resolve


def test_shadow_strength_sets_the_lighting_field_only():
    spec = resolve("pets-s7")[0]
    out = apply_knobs(spec, {"shadow_strength": 0.85})
    assert out.lighting.shadow_strength == 0.85
    assert out.lighting.model_copy(update={"shadow_strength": spec.lighting.shadow_strength}) == (
        spec.lighting
    )
    with pytest.raises(VigilError, match="between 0 and 1"):
        apply_knobs(spec, {"shadow_strength": 1.5})


def test_merge_offset_adds_a_companion_to_the_owner_s_right_from_its_entry():
    spec = resolve("pets-s1")[0]  # owner 1 enters at (-11.5, 2.0) heading 0 (+x) at 2 s
    out = apply_knobs(spec, {"merge_offset": 0.45})
    assert len(out.actors) == len(spec.actors) + 1
    comp = out.model_dump(mode="json")["actors"][-1]
    assert comp["id"] == 102 and comp["role"] == "companion"  # 1, 11, 12 and bag 101 taken
    enter, walk = (next(v for v in st.values() if v is not None) for st in comp["timeline"])
    assert enter["point"] == pytest.approx([-11.5, 1.55])  # right of heading +x is -y
    assert enter["at"] == 2.0 and enter["heading_deg"] == 0.0
    assert walk["actor"] == 1 and walk["offset"] == [0.0, -0.45]


def test_meet_distance_sets_every_meet_and_needs_one():
    spec = resolve("pets-s4")[0]
    out = apply_knobs(spec, {"meet_distance": 0.6})
    steps = [st for a in out.model_dump(mode="json")["actors"] for st in a["timeline"]]
    assert [st["meet"]["distance"] for st in steps if st.get("meet")] == [0.6]
    with pytest.raises(VigilError, match="meet step"):
        apply_knobs(resolve("pets-s1")[0], {"meet_distance": 0.6})


def test_seated_owner_moves_the_bag_along_the_seat_to_bag_line():
    spec = resolve("pets-seated")[0]
    d = spec.model_dump(mode="json")
    seat, bag = (-0.5, 2.05), (0.4, 1.9)  # pets-seated: last walk before sit, set_down
    assert seated_owner_distance(d) == pytest.approx(math.dist(seat, bag))
    out = apply_knobs(spec, {"seated_owner": 1.6}).model_dump(mode="json")
    assert seated_owner_distance(out) == pytest.approx(1.6)
    drop = next(st["set_down"]["point"] for st in out["actors"][0]["timeline"] if "set_down" in st)
    u = ((bag[0] - seat[0]) / math.dist(seat, bag), (bag[1] - seat[1]) / math.dist(seat, bag))
    assert drop == pytest.approx([seat[0] + 1.6 * u[0], seat[1] + 1.6 * u[1]], abs=1e-6)


def _suite(**kw) -> Suite:
    base = {
        "name": "v",
        "scenarios": [{"name": "pets-s1", "clip": [6, 26]}, "pets-s4"],
        "seeds": [3],
        "variants": [
            {"name": "default"},
            {"name": "m", "knobs": {"merge_offset": 0.45}, "scenarios": ["pets-s1"]},
            {"name": "meet", "knobs": {"meet_distance": 0.6}, "scenarios": ["pets-s4"]},
        ],
        "pipelines": [
            {"name": "vigil"},
            {
                "name": "np",
                "config": {"plausibility": {"enabled": False}},
                "scenarios": ["pets-s4"],
            },
        ],
    }
    return Suite.model_validate({**base, **kw})


def test_variants_and_pipelines_apply_only_to_their_scenarios():
    cells = expand(_suite())
    got = sorted((c.scenario, c.variant.name, c.pipeline.name) for c in cells)
    assert got == [
        ("pets-s1", "default", "vigil"),
        ("pets-s1", "m", "vigil"),
        ("pets-s4", "default", "np"),
        ("pets-s4", "default", "vigil"),
        ("pets-s4", "meet", "np"),
        ("pets-s4", "meet", "vigil"),
    ]
    check_suite(_suite())  # meet_distance is never applied to pets-s1 (it has no meet)
    bad = _suite(variants=[{"name": "x", "knobs": {"crowd": 2}, "scenarios": ["pets-s9"]}])
    with pytest.raises(VigilError) as info:
        check_suite(bad)
    assert info.value.field == "variants[0].scenarios"


def test_clip_gives_the_cell_its_start_and_end_and_its_own_dataset():
    s1 = next(c for c in expand(_suite()) if c.scenario == "pets-s1")
    assert (s1.start, s1.duration) == (6.0, 26.0)
    d = resolve("pets-s1")[0].model_dump(mode="json")
    assert dataset_key(d, 3, 26.0, True, "v") != dataset_key(d, 3, 26.0, True, "v", start=6.0)
    assert dataset_key(d, 3, 26.0, True, "v") == dataset_key(d, 3, 26.0, True, "v", start=0.0)
    with pytest.raises(ValueError, match="before its end"):
        ScenarioEntry(name="pets-s1", clip=(10, 5))
    with pytest.raises(ValueError, match="not both"):
        ScenarioEntry(name="pets-s1", clip=(0, 5), duration=5)
    with pytest.raises(VigilError, match="past pets-s1"):
        check_suite(_suite(scenarios=[{"name": "pets-s1", "clip": [6, 500]}, "pets-s4"]))


def test_the_builtin_validity_suite_covers_the_failure_modes():
    suite, _ = load_suite("validity")
    knobs = {k for v in suite.variants for k in v.knobs}
    assert {"merge_offset", "camera_height", "shadow_strength", "seated_owner"} <= knobs
    assert all(e.clip is None or e.clip[1] - e.clip[0] <= 55 for e in suite.scenarios)


def test_bicycles_append_a_movers_block_once_the_model_exists():
    """movers' interface (COORD.md): ``{kind: movers, bicycles: N, seed}``; 0 adds none."""
    import scenarios.models as models

    spec = resolve("courtyard")[0]
    assert apply_knobs(spec, {"bicycles": 0}) == spec
    if not hasattr(models, "Movers"):  # before the movers branch is merged
        with pytest.raises(VigilError, match="invalid"):
            apply_knobs(spec, {"bicycles": 6})
        return
    out = apply_knobs(spec, {"bicycles": 6}).model_dump(mode="json")
    block = out["population"][-1]
    assert block["kind"] == "movers" and block["bicycles"] == 6
    assert out["population"][:-1] == spec.model_dump(mode="json")["population"]
