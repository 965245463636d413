"""Property: any suite file gives either a runnable suite or one clear :class:`VigilError`.

Hypothesis starts from the built-in suites (``bench/suites/*.yaml``) and mutates them:
deletes keys, replaces values with wrong types, negative, huge or non-finite numbers,
empty or random unicode strings, inserts unknown keys (an unknown knob, a field that does
not exist), and at the text level truncates the YAML or splices in garbage bytes.
:func:`bench.suite.load_suite` must then either raise one clear error naming the suite
file, or return a suite whose every cell is ready to run: unique cell ids, scenarios that
resolve, knobs that apply; and the first cell's dataset generates (2 s, truth only).

``VIGIL_PROPERTY_EXAMPLES`` / ``VIGIL_PROPERTY_RANDOM`` as in
``tests/scenarios/test_spec_properties.py``.
"""

from __future__ import annotations

import copy
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given
from hypothesis import strategies as st

from bench.suite import SUITE_DIR, expand, load_suite
from bench.variants import apply_knobs
from contracts.errors import VigilError
from scenarios.registry import resolve
from sim.dataset import MANIFEST, verify_dataset
from sim.generate import generate
from tests.conftest import property_settings

SETTINGS = property_settings(40, HealthCheck.data_too_large)

#: built-in suite → (raw YAML text, mapping)
BASES: dict[str, tuple[str, dict[str, Any]]] = {
    p.stem: (p.read_text(), yaml.safe_load(p.read_text())) for p in sorted(SUITE_DIR.glob("*.yaml"))
}

bad_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, -1, -3.5, 1e9, 1e30, 1e308, 10**40, 0.5, 2, 16]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.just(""),
    st.text(max_size=12),
    # names that mean something to a suite: real and unreal scenarios, knobs, a path
    st.sampled_from(["pets-s3", "corridor", "pets-s99", "crowd", "clutter", "n_lasers",
                     "rain", "a__b", "/nonexistent/spec.yaml", "[/x]", "\x00"]),
)  # fmt: skip
bad_values = st.one_of(
    bad_scalars,
    st.lists(bad_scalars, max_size=3),
    st.dictionaries(st.sampled_from(["crowd", "lighting", "rain", "name", "knobs"]), bad_scalars,
                    max_size=2),
)  # fmt: skip


def _slots(doc: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    if isinstance(doc, dict):
        for k in sorted(doc, key=str):
            yield (*path, k)
            yield from _slots(doc[k], (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield (*path, i)
            yield from _slots(v, (*path, i))


def _get(doc: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        doc = doc[k]
    return doc


@st.composite
def mutated_doc(draw: st.DrawFn, doc: dict[str, Any]) -> dict[str, Any]:
    doc = copy.deepcopy(doc)
    for _ in range(draw(st.integers(1, 3))):
        slots = list(_slots(doc))
        if not slots:
            break
        slot = draw(st.sampled_from(slots))
        parent, key = _get(doc, slot[:-1]), slot[-1]
        op = draw(st.sampled_from(["delete", "replace", "replace", "insert"]))
        if op == "delete":
            del parent[key]
        elif op == "replace":
            parent[key] = draw(bad_values)
        else:
            target = parent[key] if isinstance(parent[key], dict | list) else parent
            if isinstance(target, dict):
                k = draw(st.one_of(st.text(min_size=1, max_size=8),
                                   st.sampled_from(["crowd", "knobs", "duration", "render"])))
                target[k] = draw(bad_values)  # fmt: skip
            else:
                target.insert(draw(st.integers(0, len(target))), draw(bad_values))
    return doc


@st.composite
def suite_file_bytes(draw: st.DrawFn) -> bytes:
    name = draw(st.sampled_from(sorted(BASES)))
    raw, doc = BASES[name]
    if draw(st.booleans()):
        data = yaml.safe_dump(draw(mutated_doc(doc)), allow_unicode=True).encode()
    else:
        data = raw.encode()
    text_op = draw(st.sampled_from(["none", "none", "truncate", "garbage"]))
    if text_op == "truncate":
        data = data[: draw(st.integers(0, len(data)))]
    elif text_op == "garbage":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.binary(min_size=1, max_size=8)) + data[at:]
    return data


@pytest.fixture(scope="module")
def work() -> Iterator[Path]:
    d = Path(tempfile.mkdtemp(prefix="vigil-suite-props-"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def check_suite_file(path: Path, out: Path) -> str:
    """The property for one suite file (see the module docstring); returns the verdict."""
    try:
        suite, p = load_suite(str(path))
    except VigilError as exc:
        assert exc.problem.strip() and "\n" not in exc.message, exc.message
        assert exc.file == str(path), exc.message
        return "rejected"
    assert p == path
    cells = expand(suite)
    assert len({c.cell_id for c in cells}) == len(cells) > 0
    first = cells[0]
    spec = apply_knobs(resolve(first.scenario)[0], first.variant.knobs)  # checked: no error
    try:
        ds, _ = generate(spec, out / "ds", seed=first.seed, duration=2.0, render=False,
                         lasers=False)  # fmt: skip
    except VigilError as exc:
        assert "\n" not in exc.message
        assert not out.exists() or not any(out.iterdir())
        return "generate-error"
    assert (ds / MANIFEST).is_file() and verify_dataset(ds) == []
    return "dataset"


@SETTINGS
@given(data=suite_file_bytes())
def test_mutated_suite_loads_runnable_or_one_clear_error(work, data):
    path = work / "mutant.yaml"
    path.write_bytes(data)
    out = Path(tempfile.mkdtemp(prefix="out-", dir=work))
    try:
        event(check_suite_file(path, out))
    finally:
        shutil.rmtree(out, ignore_errors=True)


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"scenarios": ["pets-s1", "pets-s99"]}, "scenarios[1]", "unknown scenario 'pets-s99'"),
        ({"scenarios": ["pets-s1", "pets-s1"]}, "scenarios", "unique"),
        ({"seeds": [0, -1]}, "seeds[1]", "greater than or equal to 0"),
        ({"duration": float("nan")}, "duration", "finite number"),
        ({"duration": 1e300}, "duration", "less than or equal to"),
        ({"variants": [{"name": "x", "knobs": {"crowd": "many"}}]}, "variants[0].knobs.crowd",
         "must be a finite number"),
        ({"variants": [{"name": "x", "knobs": {"crowd": 2.5}}]}, "variants[0].knobs.crowd",
         "whole number"),
        ({"variants": [{"name": "x", "knobs": {"crowd": 10**9}}]}, "variants[0].knobs.crowd",
         "between 0 and 200"),
        ({"variants": [{"name": "x", "knobs": {"rain": 1}}]}, "variants[0].knobs.rain",
         "unknown knob"),
        ({"variants": [{"name": "x", "knobs": {"n_lasers": 2}}]}, "variants[0].knobs",
         "n_lasers must be between 1 and 0"),
        ({"variants": [{"name": "a__b"}, {"name": "a"}],
          "pipelines": [{"name": "c"}, {"name": "b__c"}]}, "variants", "share the directory"),
        ({"pipelines": [{"name": "p", "config": {"no_such_option": 1}}]},
         "pipelines[0].config.no_such_option", "unknown field"),
    ],
)  # fmt: skip
def test_suite_mistakes_fail_at_load_naming_the_field(work, change, field, words):
    """Closed-form cases of the property: each mistake is caught at load, before any cell."""
    doc = {**copy.deepcopy(BASES["smoke"][1]), **change}
    path = work / f"case-{abs(hash(field))}.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(VigilError) as info:
        load_suite(str(path))
    err = info.value
    assert err.file == str(path) and err.field == field, err.message
    assert words in err.problem, err.message


# ----------------------------------------------------------------------------- the CLI


def _cli(*args: str) -> int:
    from bench import cli

    argv = sys.argv
    sys.argv = ["vigil", *args]
    try:
        cli.main()
    except SystemExit as exc:
        return int(exc.code or 0)
    finally:
        sys.argv = argv
    return 0


@pytest.mark.parametrize(
    "data",
    [
        BASES["smoke"][0].encode()[:150] + b"\xc3\x28 bad utf-8\n",
        BASES["stress"][0].replace("crowd: 4", "crowd: '[/bold]'").encode(),
        BASES["laser"][0].replace("seeds: [3]", "seeds: [3, .nan]").encode(),
        b"name: deep\nscenarios: " + b"[" * 1200 + b"]" * 1200 + b"\n",
    ],
    ids=["garbage", "markup-knob", "nan-seed", "deep"],
)
def test_cli_bench_bad_suite_one_line_in_process(work, capsys, data):
    path = work / "cli-suite.yaml"
    path.write_bytes(data)
    out = work / "cli-bench-out"
    assert _cli("bench", str(path), "--out", str(out)) == 2  # other exceptions fail here
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and str(path) in lines[0], lines
    assert not out.exists()


def test_cli_bench_bad_suite_subprocess_no_traceback(work):
    path = work / "cli-sub-suite.yaml"
    path.write_text(BASES["smoke"][0].replace("scenarios: [pets-s1]", "scenarios: [pets-s99]"))
    out = work / "cli-sub-out"
    r = subprocess.run(
        [sys.executable, "-c", "from bench.cli import main; main()", "bench", str(path),
         "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert str(path) in lines[0] and "scenarios[0]" in lines[0] and "pets-s99" in lines[0]
    assert not out.exists()
