"""Benchmark suites: expansion, caching, resume, identical local and Ray results, report."""

from __future__ import annotations

import json

import pytest
import yaml

from bench.report import write_report
from bench.suite import Suite, dataset_key, expand, load_suite, run_suite
from bench.variants import apply_knobs
from contracts.errors import VigilError
from scenarios.population import with_population
from scenarios.registry import resolve


def test_builtin_suites_load_and_expand():
    for name in ("smoke", "pets", "stress", "laser", "laser-stress", "demo", "validity"):
        suite, _ = load_suite(name)
        cells = expand(suite)
        names = [e if isinstance(e, str) else e.name for e in suite.scenarios]
        assert len(cells) == len(suite.seeds) * sum(
            1
            for sc in names
            for v in suite.variants
            for p in suite.pipelines
            if v.applies_to(sc) and p.applies_to(sc)
        )
        assert len({c.cell_id for c in cells}) == len(cells)


def test_bad_suite_names_field(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(
        yaml.safe_dump(
            {"name": "x", "scenarios": ["pets-s1"], "seeds": [], "variants": [{"name": "a"}]}
        )
    )
    with pytest.raises(VigilError) as info:
        load_suite(str(p))
    assert info.value.file == str(p) and info.value.field == "seeds"


def test_knobs_apply_and_validate():
    spec, _ = resolve("pets-s7")
    crowded = apply_knobs(spec, {"crowd": 5, "clutter": 3, "noise_sigma": 7.0})
    assert crowded.actors == spec.actors and crowded.population[-1].people == 5
    assert len(with_population(crowded, 3, crowded.duration)[1].actors) == 5
    assert len(crowded.environment.props) == len(spec.environment.props) + 3
    assert crowded.sensors.cameras[0].noise_sigma == 7.0
    # the same variant is the same everywhere (seeded by scenario, knob and value)
    again = apply_knobs(spec, {"crowd": 5, "clutter": 3, "noise_sigma": 7.0})
    assert again == crowded
    with pytest.raises(VigilError, match="unknown knob"):
        apply_knobs(spec, {"rain": 1})


def test_dataset_key_changes_with_inputs():
    spec, _ = resolve("pets-s1")
    d = spec.model_dump(mode="json")
    k = dataset_key(d, 0, None, True, "v1")
    assert k == dataset_key(d, 0, None, True, "v1")
    assert (
        len(
            {
                k,
                dataset_key(d, 1, None, True, "v1"),
                dataset_key(d, 0, 5.0, True, "v1"),
                dataset_key(d, 0, None, True, "v2"),
            }
        )
        == 4
    )


def _tiny_suite() -> Suite:
    return Suite(
        name="tiny",
        scenarios=["pets-s3"],
        seeds=[0, 1],
        duration=3.0,
        render=True,
        cameras=["cam3"],
        pipelines=[{"name": "oracle", "from_truth": True}],
    )


def test_run_resume_and_report(tmp_path):
    res = run_suite(_tiny_suite(), tmp_path / "b")
    assert len(res.records) == 2 and not res.failures
    assert not any(r["cached"] for r in res.records)
    again = run_suite(_tiny_suite(), tmp_path / "b")
    assert all(r["cached"] for r in again.records)  # resumed: nothing recomputed
    md, html = write_report(tmp_path / "b")
    assert "## Tracking" in md.read_text() and html.read_text().startswith("<!doctype html>")


def test_ray_matches_local(tmp_path):
    """A real local Ray instance (one start, ≈ 7 s) renders, runs and scores like the local
    path; one seed of 2 s (the start count: tests/bench/test_suite_ray_once.py)."""
    pytest.importorskip("ray")
    suite = _tiny_suite().model_copy(update={"seeds": [1], "duration": 2.0})
    local = run_suite(suite, tmp_path / "local")
    remote = run_suite(suite, tmp_path / "ray", ray_address="local")
    assert len(local.records) == 1 and not local.failures and not remote.failures

    def strip(rec):
        s = dict(rec["scores"])
        s.pop("cell", None)
        s.pop("timing", None)
        return rec["cell"], json.dumps(s, sort_keys=True, default=str)

    assert sorted(map(strip, local.records)) == sorted(map(strip, remote.records))


def test_damaged_cached_scores_fail_the_cell_in_one_line(tmp_path):
    """A cell's cached scores.json is read through contracts.io: a damaged one is a failed
    cell naming the file, not an internal error (JSONDecodeError) that stops the bench."""
    suite = _tiny_suite().model_copy(update={"seeds": [0]})
    run_suite(suite, tmp_path / "b")
    (cached,) = (tmp_path / "b" / "cells").glob("*/scores.json")
    cached.write_text("{")
    res = run_suite(suite, tmp_path / "b")
    (f,) = res.failures
    assert "scores.json: invalid JSON" in f["error"], f


def test_suite_camera_selection_checked_and_keyed() -> None:
    """``cameras`` names cameras every camera scenario has, travels with each cell, and
    enters the dataset key only when given (keys without it are unchanged)."""
    from bench.suite import check_suite
    from contracts.errors import VigilError

    good = Suite(name="c", scenarios=["pets-s1"], cameras=["cam3"], render=False)
    check_suite(good)
    assert {c.cameras for c in expand(good)} == {("cam3",)}
    bad = Suite(name="c", scenarios=["pets-s1"], cameras=["cam9"], render=False)
    with pytest.raises(VigilError, match="no camera named 'cam9'") as info:
        check_suite(bad)
    assert info.value.field == "cameras"
    d = {"name": "x"}
    assert dataset_key(d, 0, None, True, "v") == dataset_key(d, 0, None, True, "v", None)
    assert dataset_key(d, 0, None, True, "v") != dataset_key(d, 0, None, True, "v", ("cam3",))
