"""Behaviours are declared once (the step classes in scenarios/spec.py): their references
to other actors drive the dependency order and cycle check, and their activity labels are
the scorer's label map — a label nobody declared is an error, never a new class."""

from __future__ import annotations

import numpy as np
import pytest

from bench.score_laser import MOTION_CLASSES, truth_change_points
from scenarios import behaviours
from scenarios.behaviours import compile_scenario
from scenarios.models import MOTION_CLASSES as CLASS_NAMES
from scenarios.models import STEP_TYPES, WAIT_ACTIVITY, Meet, Walk, activity_classes
from scenarios.registry import registered, resolve


def test_every_step_type_has_a_behaviour_and_declarations():
    builders = {n[3:] for n in dir(behaviours._Builder) if n.startswith("do_")}
    assert builders == set(STEP_TYPES)
    for name, cls in STEP_TYPES.items():
        assert set(cls.ACTOR_REFS) <= set(cls.model_fields), name
        assert set(cls.CARRIER_REFS) <= set(cls.model_fields), name
        assert set(cls.LUGGAGE_WRITES) <= set(cls.model_fields), name
        assert name == "enter" or cls.ACTIVITIES, f"{name} declares no activity label"
        assert set(cls.ACTIVITIES.values()) <= set(CLASS_NAMES), name


def test_the_scorer_map_is_the_declarations():
    assert activity_classes() == MOTION_CLASSES
    assert WAIT_ACTIVITY.items() <= MOTION_CLASSES.items()
    assert MOTION_CLASSES["group"] == "moving" and MOTION_CLASSES["talk"] == "stationary"


def test_a_label_missing_from_the_scorer_map_is_an_error():
    acts = [{"id": 1, "label": "walk", "t_start": 0.0, "t_end": 10.0},
            {"id": 1, "label": "juggle", "t_start": 10.0, "t_end": 20.0}]  # fmt: skip
    assert truth_change_points(acts) == {1: [10.0]}  # no map: labels as they are
    with pytest.raises(ValueError, match="'juggle' is not in the class map"):
        truth_change_points(acts, classes=MOTION_CLASSES)


def test_an_undeclared_label_fails_compilation(monkeypatch):
    spec = resolve("pets-s1")[0]
    compile_scenario(spec, np.random.default_rng(0), jitter=False)
    monkeypatch.setattr(Walk, "ACTIVITIES", {"stroll": "moving"})
    with pytest.raises(RuntimeError, match="activity label 'walk' is not declared"):
        compile_scenario(spec, np.random.default_rng(0), jitter=False)


def test_declared_actor_refs_order_the_compilation(monkeypatch):
    """pets-s7 has meet/walk_with steps: without their ACTOR_REFS the leader would no
    longer be compiled first and the follower's step fails."""
    spec = resolve("pets-s7")[0]
    if not any(n in ("meet", "walk_with", "follow") for a in spec.actors for s in a.timeline
               for n in s):  # fmt: skip
        pytest.skip("pets-s7 has no actor references")
    deps = {a.id: behaviours._step_dependencies(a, {}) for a in spec.actors}
    assert any(deps.values())
    monkeypatch.setattr(Meet, "ACTOR_REFS", ())
    monkeypatch.setattr(STEP_TYPES["walk_with"], "ACTOR_REFS", ())
    monkeypatch.setattr(STEP_TYPES["follow"], "ACTOR_REFS", ())
    assert not any(behaviours._step_dependencies(a, {}) for a in spec.actors)


@pytest.mark.parametrize("scenario", sorted(registered()))
def test_registered_scenarios_write_only_declared_labels(scenario):
    from scenarios.population import with_population

    spec = resolve(scenario)[0]
    spec, _ = with_population(spec, 0, min(spec.duration, 300.0))
    compiled = compile_scenario(spec, np.random.default_rng(0), jitter=False)
    labels = {lab for tr in compiled.tracks.values() for _, _, lab in tr.activities}
    assert labels and labels <= set(MOTION_CLASSES)
