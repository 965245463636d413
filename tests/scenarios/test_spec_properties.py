"""Property: any scenario spec file gives either a dataset or one clear :class:`VigilError`.

Hypothesis starts from the registered specs (``scenarios/specs/*.yaml``, their ``extends``
resolved) and mutates them: deletes keys, replaces values with wrong types, negative,
zero, huge or non-finite numbers, empty or random unicode strings, inserts unknown keys,
scales numbers, and at the text level truncates the YAML or splices in garbage bytes.
Whatever loads must then survive a 2-s truth-only generation (``vigil generate
--no-render --no-lasers --duration 2``): it writes a complete dataset, or raises one
clear error and leaves nothing in the output directory. No other exception type, ever.

``VIGIL_PROPERTY_EXAMPLES=2000`` (and ``VIGIL_PROPERTY_RANDOM=1`` for fresh draws) runs a
longer hunt; the default is a small fixed (derandomised) sample that runs in seconds.
"""

from __future__ import annotations

import contextlib
import copy
import shutil
import signal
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

from contracts.errors import VigilError
from scenarios.registry import SPEC_DIR, registered
from scenarios.spec import _read_yaml, load_spec
from sim.dataset import MANIFEST, verify_dataset
from sim.generate import generate
from tests.conftest import property_settings

SETTINGS = property_settings(40, HealthCheck.data_too_large)
#: one example (load + 2-s generation) must finish within this many seconds
EXAMPLE_TIMEOUT_S = 20.0

#: registered scenario → (raw YAML text, merged mapping)
BASES: dict[str, tuple[str, dict[str, Any]]] = {
    name: (path.read_text(), _read_yaml(path.resolve())) for name, path in registered().items()
}


# ----------------------------------------------------------------------------- strategies

bad_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, -1, -1.0, 1e9, 1e12, 1e30, 1e308, -1e308, 10**40, 0.0, -0.0, 1e-300]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.just(""),
    st.text(max_size=12),
    st.sampled_from(["nan", ".inf", "-.inf", "~", "yes", "0x10", "1e999", "\u202e", "\x00"]),
)
bad_values = st.one_of(
    bad_scalars,
    st.lists(bad_scalars, max_size=4),
    st.dictionaries(st.text(max_size=6), bad_scalars, max_size=2),
)
#: factors applied to an existing number: sign flips, zero, tiny, huge, NaN
factors = st.sampled_from([-1.0, 0.0, 1e-9, 0.5, 2.0, 1e3, 1e6, 1e12, 1e300, float("nan")])


def _slots(doc: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Every (container path + key) of a nested mapping/list document."""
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
    """``doc`` with 1–3 structural mutations."""
    doc = copy.deepcopy(doc)
    for _ in range(draw(st.integers(1, 3))):
        slots = list(_slots(doc))
        if not slots:
            break
        slot = draw(st.sampled_from(slots))
        parent, key = _get(doc, slot[:-1]), slot[-1]
        op = draw(st.sampled_from(["delete", "replace", "scale", "scale", "insert"]))
        if op == "delete":
            del parent[key]
        elif op == "replace":
            parent[key] = draw(bad_values)
        elif op == "scale":
            v = parent[key]
            if isinstance(v, bool) or not isinstance(v, int | float):
                parent[key] = draw(bad_values)
            else:
                f = draw(factors)
                parent[key] = type(v)(v * f) if isinstance(v, int) and f == f else v * f
        else:
            target = parent[key] if isinstance(parent[key], dict | list) else parent
            if isinstance(target, dict):
                target[draw(st.text(min_size=1, max_size=8))] = draw(bad_values)
            else:
                target.insert(draw(st.integers(0, len(target))), draw(bad_values))
    return doc


@st.composite
def spec_file_bytes(draw: st.DrawFn) -> tuple[str, bytes, int]:
    """(base scenario, bytes of a mutated spec file, seed to generate it with)."""
    name = draw(st.sampled_from(sorted(BASES)))
    raw, merged = BASES[name]
    mode = draw(st.sampled_from(["doc", "doc", "doc", "text"]))
    if mode == "doc":
        data = yaml.safe_dump(draw(mutated_doc(merged)), allow_unicode=True).encode()
    else:
        data = raw.encode()  # keeps ``extends:``; the test dir has a copy of the bases
    text_op = draw(st.sampled_from(["none", "none", "truncate", "garbage"]))
    if text_op == "truncate":
        data = data[: draw(st.integers(0, len(data)))]
    elif text_op == "garbage":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.binary(min_size=1, max_size=8)) + data[at:]
    # seed 0 is every registered spec's canonical seed; others apply the jitter
    return name, data, draw(st.sampled_from([0, 0, 1, 3]))


# ----------------------------------------------------------------------------- helpers


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Fail (not hang) if the block runs longer than ``seconds`` (main thread, POSIX)."""

    def _raise(signum: int, frame: Any) -> None:
        raise TimeoutError(f"example took longer than {seconds} s")

    old = signal.signal(signal.SIGALRM, _raise)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@pytest.fixture(scope="module")
def spec_dir() -> Iterator[Path]:
    """A scratch copy of ``scenarios/specs`` (so ``extends: _concourse.yaml`` resolves)."""
    d = Path(tempfile.mkdtemp(prefix="vigil-spec-props-"))
    for p in SPEC_DIR.glob("_*.yaml"):
        shutil.copy(p, d / p.name)
    yield d
    shutil.rmtree(d, ignore_errors=True)


def assert_clear(err: VigilError, file: Path | None = None) -> None:
    """One line that names the file (when given) and states a problem."""
    assert err.problem.strip(), err
    assert "\n" not in err.message, err.message
    if file is not None:
        assert err.file == str(file.resolve()), err.message
        assert err.message.startswith(f"{file.resolve()}: ")


def check_spec_file(path: Path, out: Path, seed: int = 0) -> str:
    """Load ``path`` and generate 2 s truth-only into ``out/ds``; the property's verdict."""
    try:
        spec = load_spec(path)
    except VigilError as exc:
        assert_clear(exc, path)
        assert not out.exists() or not any(out.iterdir())
        return "rejected"
    try:
        ds, _ = generate(spec, out / "ds", seed=seed, duration=2.0, render=False, lasers=False)
    except VigilError as exc:
        assert_clear(exc)
        leftovers = sorted(p.name for p in out.iterdir()) if out.exists() else []
        assert leftovers == [], f"half-written output after {exc.message!r}: {leftovers}"
        return "generate-error"
    assert (ds / MANIFEST).is_file()
    assert verify_dataset(ds) == []
    assert sorted(p.name for p in out.iterdir()) == ["ds"]  # no partial directory left
    return "dataset"


# ----------------------------------------------------------------------------- properties


@SETTINGS
@given(case=spec_file_bytes())
def test_mutated_spec_gives_a_dataset_or_one_clear_error(spec_dir, case):
    _name, data, seed = case
    path = spec_dir / "mutant.yaml"
    path.write_bytes(data)
    out = Path(tempfile.mkdtemp(prefix="out-", dir=spec_dir))
    try:
        with time_limit(EXAMPLE_TIMEOUT_S):
            event(check_spec_file(path, out, seed))
    finally:
        shutil.rmtree(out, ignore_errors=True)


@pytest.mark.parametrize("name", ["corridor", "pets-s1"])
def test_unmutated_bases_generate(spec_dir, name):
    """The property's starting points are valid (so mutations explore near-valid specs)."""
    path = spec_dir / f"{name}.yaml"
    path.write_text(BASES[name][0])
    out = spec_dir / f"out-{name}"
    assert check_spec_file(path, out) == "dataset"
    shutil.rmtree(out)


# ----------------------------------------------------------------------------- the CLI

_MUTANTS: dict[str, bytes] = {
    # invalid UTF-8 in the middle of the file
    "garbage": BASES["corridor"][0].encode()[:300] + b"\xff\xfe\x00\x9c" + b"rest: 1\n",
    # cut in the middle of a flow mapping
    "truncated": BASES["pets-s1"][0].encode()[: BASES["pets-s1"][0].index("walk: {to:") + 14],
    # a non-finite number where a float is expected
    "nan": BASES["corridor"][0].replace("tick_hz: 20", "tick_hz: .nan").encode(),
    # nesting deep enough to exhaust PyYAML's recursion
    "deep": b"name: x\nactors: " + b"[" * 1200 + b"]" * 1200 + b"\n",
}


def _cli_generate(spec: Path, out: Path) -> tuple[int, str]:
    """``vigil generate SPEC --out OUT --no-render --no-lasers --duration 2`` in-process."""
    from bench import cli

    argv = sys.argv
    sys.argv = ["vigil", "generate", str(spec), "--out", str(out), "--no-render",
                "--no-lasers", "--duration", "2"]  # fmt: skip
    try:
        cli.main()
    except SystemExit as exc:
        return int(exc.code or 0), ""
    finally:
        sys.argv = argv
    return 0, ""


@pytest.mark.parametrize("kind", sorted(_MUTANTS))
def test_cli_bad_spec_one_line_in_process(spec_dir, capsys, kind):
    spec = spec_dir / f"cli-{kind}.yaml"
    spec.write_bytes(_MUTANTS[kind])
    out = spec_dir / f"cli-out-{kind}"
    code, _ = _cli_generate(spec, out)  # any other exception fails the test here
    err = capsys.readouterr().err
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and str(spec) in lines[0]
    assert not out.exists()


def test_cli_bad_spec_subprocess_no_traceback(spec_dir):
    """The real console entry point, in its own process: exit 2, one line, no traceback."""
    spec = spec_dir / "cli-sub-garbage.yaml"
    spec.write_bytes(_MUTANTS["garbage"])
    out = spec_dir / "cli-sub-out"
    r = subprocess.run(
        [sys.executable, "-c", "from bench.cli import main; main()", "generate", str(spec),
         "--out", str(out), "--no-render", "--no-lasers", "--duration", "2"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and str(spec) in lines[0], r.stderr
    assert not out.exists()
