"""Ray starts once per bench (issue 14 item 8): both phases (datasets, then cells) run on
the one ``ray.init`` that ``run_suite`` made, without a ``runtime_env`` (one made Ray
start the job's workers a second time, ≈ 7 s). A stand-in ``ray`` module counts the
calls; the cell work is replaced by stubs, so no cluster and no simulation is needed."""

from __future__ import annotations

import sys
import types
from typing import Any

import pytest

import bench.suite as suite_mod
from bench.suite import Suite, run_suite


class _Ref:
    def __init__(self, value: Any) -> None:
        self.value = value


def _fake_ray() -> types.ModuleType:
    ray = types.ModuleType("ray")
    ray.calls = {"init": [], "shutdown": 0, "tasks": []}  # type: ignore[attr-defined]
    state = {"up": False}

    def init(address=None, **kwargs):
        ray.calls["init"].append({"address": address, **kwargs})
        state["up"] = True

    def shutdown():
        ray.calls["shutdown"] += 1
        state["up"] = False

    def remote(**opts):
        def wrap(fn):
            def submit(*args):
                assert state["up"], "a task was submitted with Ray not started"
                ray.calls["tasks"].append(fn.__name__)
                return _Ref(fn(*args))

            return types.SimpleNamespace(remote=submit)

        return wrap

    ray.init = init  # type: ignore[attr-defined]
    ray.shutdown = shutdown  # type: ignore[attr-defined]
    ray.is_initialized = lambda: state["up"]  # type: ignore[attr-defined]
    ray.remote = remote  # type: ignore[attr-defined]
    ray.wait = lambda refs, num_returns=1: (refs[:num_returns], refs[num_returns:])  # type: ignore[attr-defined]
    ray.get = lambda ref: ref.value  # type: ignore[attr-defined]
    return ray


@pytest.fixture
def fake_ray(monkeypatch):
    ray = _fake_ray()
    monkeypatch.setitem(sys.modules, "ray", ray)

    def prepare(cell, out, version):  # phase 1 stand-in: no simulation
        return {}, None

    def cell_task(cell, out, version):  # phase 2 stand-in: a record without scores work
        return suite_mod._record(cell, {"events": {}}, cached=False), None

    monkeypatch.setattr(suite_mod, "_prepare_task", prepare)
    monkeypatch.setattr(suite_mod, "_ray_cell", cell_task)
    return ray


def _suite() -> Suite:
    return Suite(
        name="tiny",
        scenarios=["pets-s3"],
        seeds=[0, 1, 2],
        duration=2.0,
        render=False,
        pipelines=[{"name": "a", "from_truth": True}, {"name": "b", "from_truth": True}],
    )


def test_one_ray_start_serves_both_phases(fake_ray, tmp_path):
    res = run_suite(_suite(), tmp_path / "b", ray_address="local")
    assert len(res.records) == 6 and not res.failures
    (init,) = fake_ray.calls["init"]  # once, not once per phase
    assert init["address"] is None and "runtime_env" not in init
    assert fake_ray.calls["shutdown"] == 1
    # 3 datasets (one per seed) in phase 1, then 6 cells, all on that one start
    assert fake_ray.calls["tasks"] == ["prepare"] * 3 + ["cell_task"] * 6


def test_a_bench_inside_a_running_ray_neither_starts_nor_stops_it(fake_ray, tmp_path):
    fake_ray.init(address="auto")
    run_suite(_suite(), tmp_path / "b", ray_address="auto")
    assert len(fake_ray.calls["init"]) == 1 and fake_ray.calls["shutdown"] == 0
