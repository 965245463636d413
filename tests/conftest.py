"""Shared fixtures: small hand-written specs on an empty floor."""

from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, settings

# The CLI prints progress lines on stderr when it has no terminal; on a loaded machine a
# slow command would add them to the stderr that the one-error-line tests count. They are
# off for the CLI subprocesses of the tests; tests/bench/test_cli_progress.py and
# tests/contracts/test_progress.py switch them on explicitly.
os.environ.setdefault("VIGIL_PROGRESS", "quiet")


def property_settings(default_examples: int, *health_checks: HealthCheck) -> settings:
    """Hypothesis settings of the property tests: ``VIGIL_PROPERTY_EXAMPLES`` examples
    (else ``default_examples``), derandomized unless ``VIGIL_PROPERTY_RANDOM`` is set, no
    deadline, no example database, and ``too_slow`` plus ``health_checks`` suppressed."""
    return settings(
        max_examples=int(os.environ.get("VIGIL_PROPERTY_EXAMPLES", str(default_examples))),
        deadline=None,
        derandomize=not os.environ.get("VIGIL_PROPERTY_RANDOM"),
        database=None,
        suppress_health_check=[HealthCheck.too_slow, *health_checks],
    )

BASE: dict[str, Any] = {
    "name": "tiny",
    "description": "a tiny test scene",
    "duration": 20.0,
    "tick_hz": 25,
    "environment": {
        "name": "box-room",
        "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5},
        "props": [{"kind": "pillar", "center": [3.0, 3.0], "size": [0.5, 0.5, 3.0]}],
    },
    "luggage": [{"id": 101, "kind": "suitcase"}],
    "actors": [
        {
            "id": 1,
            "role": "owner",
            "carries": [101],
            "timeline": [
                {"enter": {"point": [-4.0, 0.0], "at": 1.0}},
                {"walk": {"to": [[0.0, 0.0]], "speed": 1.0}},
                {"set_down": {"luggage": 101, "point": [0.5, 0.0]}},
                {"stand": {"duration": 2.0}},
                {"leave": {"via": [[-4.5, 0.0]], "speed": 1.0}},
            ],
        }
    ],
    "sensors": {
        "cameras": [
            {
                "name": "cam",
                "width": 160,
                "height": 128,
                "fx": 150,
                "fy": 150,
                "position": [0.0, -4.8, 4.0],
                "look_at": [0.0, 0.0, 0.0],
            }
        ]
    },
}


@pytest.fixture
def base_spec() -> dict[str, Any]:
    return copy.deepcopy(BASE)


@pytest.fixture
def write_spec(tmp_path: Path):
    def _write(data: dict[str, Any], name: str = "spec.yaml") -> Path:
        p = tmp_path / name
        p.write_text(yaml.safe_dump(data))
        return p

    return _write


@pytest.fixture(scope="session")
def tiny_clip(tmp_path_factory) -> Path:
    """A rendered 12 s clip of :data:`BASE` (160×128 camera): one person walks in, sets a
    suitcase down at (0.5, 0), stands 2 s and leaves. Generated once per session."""
    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    spec = copy.deepcopy(BASE)
    spec["duration"] = 12.0
    out, _ = generate(
        spec_from_dict(spec), tmp_path_factory.mktemp("clip") / "tiny", seed=0, render=True
    )
    return out
