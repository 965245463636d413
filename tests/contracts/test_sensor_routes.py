"""The sensor → pipeline → scoring table and its users."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from contracts.errors import VigilError
from contracts.sensors import (
    SENSOR_ROUTES,
    load,
    pipeline_names,
    primary_route,
    route_of_pipeline,
    routes_for,
    spec_sensor_types,
)


def test_routes_in_priority_order():
    assert pipeline_names() == ("video", "laser")
    assert [r.pipeline for r in routes_for({"laser", "camera"})] == ["video", "laser"]
    assert [r.pipeline for r in routes_for({"laser", "radar"})] == ["laser"]
    assert primary_route({"laser"}).pipeline == "laser"  # type: ignore[union-attr]
    assert primary_route({"radar"}) is None
    assert route_of_pipeline("laser").sensor == "laser"  # type: ignore[union-attr]
    assert route_of_pipeline("sonar") is None


def test_every_reference_resolves():
    for r in SENSOR_ROUTES:
        assert callable(load(r.runner)) and callable(load(r.scorer))
        assert isinstance(load(r.config), type)
        assert r.blocks


def test_spec_sensor_types():
    both = SimpleNamespace(sensors=SimpleNamespace(cameras=[1], lasers=[2]))
    assert spec_sensor_types(both) == {"camera", "laser"}
    assert spec_sensor_types(SimpleNamespace(sensors=SimpleNamespace(cameras=[], lasers=[2]))) == {
        "laser"
    }
    assert spec_sensor_types(object()) == set()


def test_users_read_the_table():
    """run (pipeline_kind), config (config_class) and suites (_pipeline_of) agree with it."""
    from bench.suite import _pipeline_of
    from pipeline.config import PIPELINES, config_class
    from pipeline.run import pipeline_kind

    assert pipeline_names() == PIPELINES
    for r in SENSOR_ROUTES:
        assert config_class(r.pipeline) is load(r.config)
        assert pipeline_kind({"sensors": [{"type": r.sensor}]}) == r.pipeline
    mixed = {"sensors": [{"type": "laser"}, {"type": "camera"}]}
    assert pipeline_kind(mixed) == "video"
    spec = SimpleNamespace(sensors=SimpleNamespace(cameras=[1], lasers=[2]))
    assert _pipeline_of(spec) == "video"
    with pytest.raises(VigilError):
        pipeline_kind({"sensors": [{"type": "radar"}]})
