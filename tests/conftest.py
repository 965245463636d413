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
# rich wraps the CLI's lines at the terminal width (80 without one); the temporary paths of
# pytest-xdist workers (…/popen-gw1/…) would wrap the lines that tests look for.
os.environ.setdefault("COLUMNS", "300")


@pytest.fixture(scope="session", autouse=True)
def every_recording_verifies(tmp_path_factory: pytest.TempPathFactory):
    """After the whole session: every rerun recording that any test made (a file under the
    session's temporary directory that starts with rerun's ``RRF2`` magic) passes
    ``rerun rrd verify``. Files that tests write to be refused carry no such magic."""
    yield
    import shutil
    import subprocess
    import sys

    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    if not Path(rerun).is_file():
        return
    base = tmp_path_factory.getbasetemp()
    rrds = []
    for f in sorted(base.rglob("*.rrd")):
        if f.is_file() and not f.is_symlink():
            with open(f, "rb") as fh:
                if fh.read(4) == b"RRF2":
                    rrds.append(str(f))
    for i in range(0, len(rrds), 50):
        r = subprocess.run([rerun, "rrd", "verify", *rrds[i:i + 50]], capture_output=True,
                           text=True, timeout=600)  # fmt: skip
        assert r.returncode == 0, f"rerun rrd verify failed: {r.stderr[-2000:]}"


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
