"""Property: every ``vigil`` command, given hostile input, ends in success or in one error
line with the right exit status — never a traceback, a hang or a write outside ``--out``.

Hypothesis mutates, starting from a tiny rendered dataset, its oracle run and a tiny suite:

* manifests and the dataset's JSON files (``events.json``, ``calibration.json``,
  ``spec.json``, ``objects.json``, ``run.json``): a key deleted, a value replaced by a wrong
  type / NaN / huge number / odd string, the text truncated or spliced with garbage bytes;
* ``--config`` overrides and suite files (same mutations);
* paths: ``--out`` / ``--rrd`` / ``DATASET`` replaced by a file, a FIFO, a dangling or
  looping symbolic link, ``x/../..``, a read-only place, an over-long name, a non-vigil
  directory, …; dataset files replaced by links to ``/dev/zero`` / ``/etc/passwd`` or FIFOs.

Each command runs as a real subprocess (timeout = a hang) in a sandbox directory whose
every file is snapshotted before and after: only the path given as ``--out`` / ``--rrd``
may change. The checks (:func:`check_outcome`): exit status 0, 1 or 2; no ``Traceback``
and no ``internal error``; status 2 = exactly one ``error:`` line on stderr (``note:``
lines aside); status 1 = at most one such line.

The default example count is small (3 per property: about 15 s of CPU, 94 s wall at load
17 on the shared 2-core machine); ``VIGIL_PROPERTY_EXAMPLES=200`` (and
``VIGIL_PROPERTY_RANDOM=1``) hunt longer.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given
from hypothesis import strategies as st

from tests.conftest import BASE, property_settings

SETTINGS = property_settings(3, HealthCheck.function_scoped_fixture)
VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]
TIMEOUT_S = 120
TINY_CFG = {"n_background": 100, "bridge_size": [3, 5], "min_blob_area": 15, "detect_every": 0}

bad_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, -1, 1e308, 10**40, 0.5, "NaN", "Infinity", "", "[/x]", "\x00"]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.sampled_from(["../../../../etc/passwd", "/etc/passwd", "/dev/zero", "cam", "camera"]),
)
bad_values = st.one_of(
    bad_scalars,
    st.lists(bad_scalars, max_size=3),
    st.dictionaries(st.sampled_from(["name", "type", "files", "frames", "K"]), bad_scalars,
                    max_size=2),
)  # fmt: skip


# --- the sandbox ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A 3-s rendered tiny clip, its oracle run and a tiny spec (made once)."""
    root = tmp_path_factory.mktemp("hostile-base")
    spec = copy.deepcopy(BASE)
    spec["duration"] = 3.0
    spec_path = root / "tiny.yaml"
    spec_path.write_text(yaml.safe_dump(spec))
    ds, run = root / "ds", root / "run"
    for args in (
        ["generate", str(spec_path), "--out", str(ds), "--workers", "1"],
        ["run", str(ds), "--out", str(run), "--from-truth"],
    ):
        r = subprocess.run([*VIGIL, *args], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
    return {"spec": spec_path, "ds": ds, "run": run}


def sandbox(base: dict[str, Path], tmp: Path) -> dict[str, Path]:
    """Fresh copies under ``tmp`` (the run's ``run.json`` points at the copied dataset)."""
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    ds, run = tmp / "ds", tmp / "run"
    shutil.copytree(base["ds"], ds, symlinks=True)
    shutil.copytree(base["run"], run, symlinks=True)
    doc = json.loads((run / "run.json").read_text())
    doc["dataset"] = str(ds)
    (run / "run.json").write_text(json.dumps(doc))
    shutil.copy(base["spec"], tmp / "tiny.yaml")
    (tmp / "cfg.json").write_text(json.dumps(TINY_CFG))
    (tmp / "work").mkdir()
    return {"root": tmp, "ds": ds, "run": run, "spec": tmp / "tiny.yaml", "cfg": tmp / "cfg.json"}


def snapshot(root: Path) -> dict[str, tuple[str, int, int]]:
    """Every path under ``root`` (not following links) → (kind, size, mtime_ns)."""
    out: dict[str, tuple[str, int, int]] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st_ = p.lstat()
            kind = "l" if p.is_symlink() else "d" if p.is_dir() else "f"
            out[p.relative_to(root).as_posix()] = (
                kind,
                st_.st_size if kind == "f" else 0,
                st_.st_mtime_ns if kind == "f" else 0,
            )
    return out


def run_vigil(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "200"}
    try:
        return subprocess.run(
            [*VIGIL, *args], capture_output=True, text=True, timeout=TIMEOUT_S, cwd=cwd, env=env
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"hang (> {TIMEOUT_S} s): vigil {' '.join(args)}")


def check_outcome(r: subprocess.CompletedProcess[str], args: list[str]) -> None:
    """Success, or one error line with status 1 or 2; never a traceback."""
    what = f"vigil {' '.join(args)}\nrc={r.returncode}\n{r.stderr[-3000:]}"
    assert r.returncode in (0, 1, 2), what
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, what
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("note:")]
    if r.returncode == 2:
        assert len(lines) == 1 and lines[0].startswith("error:"), what
    elif r.returncode == 1:
        assert len(lines) <= 1, what


def run_checked(args: list[str], box: dict[str, Path], outs: tuple[Path, ...] = ()) -> None:
    """Run ``vigil args`` in the sandbox; check the outcome and that only ``outs`` changed."""
    root = box["root"]
    before = snapshot(root)
    r = run_vigil(args, root / "work")
    check_outcome(r, args)
    after = snapshot(root)
    allowed = [o.relative_to(root).as_posix() for o in outs if root in o.parents]

    def ok(rel: str) -> bool:
        return any(rel == a or rel.startswith(a + "/") for a in allowed)

    changed = {k for k in before.keys() | after.keys() if before.get(k) != after.get(k)}
    assert {k for k in changed if not ok(k)} == set(), (args, r.stderr)


# --- mutations ----------------------------------------------------------------------------


def _slots(doc: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    if isinstance(doc, dict):
        for k in sorted(doc, key=str):
            yield (*path, k)
            yield from _slots(doc[k], (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:4]):
            yield (*path, i)
            yield from _slots(v, (*path, i))


@st.composite
def mutated_text(draw: st.DrawFn, text: str, as_yaml: bool = False) -> bytes:
    """``text`` (JSON or YAML) with one structural or byte-level mutation."""
    doc = yaml.safe_load(text) if as_yaml else json.loads(text)
    how = draw(st.sampled_from(["delete", "replace", "replace", "truncate", "garbage", "root"]))
    if how in ("truncate", "garbage"):
        raw = text.encode()
        cut = draw(st.integers(0, len(raw)))
        if how == "truncate":
            return raw[:cut]
        return raw[:cut] + draw(st.binary(min_size=1, max_size=8)) + raw[cut:]
    if how == "root":
        doc = draw(bad_values)
    else:
        slots = list(_slots(doc))
        if slots:
            path = draw(st.sampled_from(slots))
            parent = doc
            for k in path[:-1]:
                parent = parent[k]
            if how == "delete":
                del parent[path[-1]]
            else:
                parent[path[-1]] = draw(bad_values)
    if as_yaml:
        return yaml.safe_dump(doc, allow_unicode=True).encode()
    return json.dumps(doc, allow_nan=True).encode()


DATASET_FILES = ["manifest.json", "truth/events.json", "cam/calibration.json", "spec.json",
                 "truth/objects.json"]  # fmt: skip
COMMANDS = ["verify", "truth", "run", "run-config", "score", "view"]


def command(name: str, box: dict[str, Path]) -> tuple[list[str], tuple[Path, ...]]:
    """(argv, outputs it may write) of a command on the sandbox's dataset / run."""
    root, ds, run = box["root"], box["ds"], box["run"]
    if name == "verify":
        return ["verify", str(ds)], ()
    if name == "truth":
        return ["truth", str(ds)], ()
    if name == "run":
        return ["run", str(ds), "--out", str(root / "newrun"), "--from-truth"], (root / "newrun",)
    if name == "run-config":
        args = ["run", str(ds), "--out", str(root / "newrun"), "--config", str(box["cfg"])]
        return args, (root / "newrun",)
    if name == "score":
        return ["score", str(run)], (run / "scores.json",)
    return ["view", str(run), "--rrd", str(root / "x.rrd")], (root / "x.rrd",)


# --- properties ---------------------------------------------------------------------------


@SETTINGS
@given(data=st.data())
def test_mutated_dataset_files(base, tmp_path, data):
    box = sandbox(base, tmp_path / "box")
    rel = data.draw(st.sampled_from(DATASET_FILES), label="file")
    target = box["ds"] / rel
    target.write_bytes(data.draw(mutated_text(target.read_text()), label="content"))
    name = data.draw(st.sampled_from([c for c in COMMANDS if c != "run-config"]), label="cmd")
    args, outs = command(name, box)
    run_checked(args, box, outs)


@SETTINGS
@given(data=st.data())
def test_mutated_run_json_and_config(base, tmp_path, data):
    box = sandbox(base, tmp_path / "box")
    if data.draw(st.booleans(), label="run.json"):
        p = box["run"] / "run.json"
        p.write_bytes(data.draw(mutated_text(p.read_text()), label="run.json content"))
        args, outs = command(data.draw(st.sampled_from(["score", "view"]), label="cmd"), box)
    else:
        box["cfg"].write_bytes(data.draw(mutated_text(box["cfg"].read_text()), label="config"))
        args, outs = command("run-config", box)
        args += ["--from-truth"]  # the overrides are validated; the oracle run is quick
    run_checked(args, box, outs)


@SETTINGS
@given(data=st.data())
def test_mutated_suites(base, tmp_path, data):
    box = sandbox(base, tmp_path / "box")
    suite = {"name": "hostile", "scenarios": [str(box["spec"])], "duration": 1.0,
             "render": False, "pipelines": [{"name": "oracle", "from_truth": True}]}  # fmt: skip
    p = box["root"] / "suite.yaml"
    p.write_bytes(data.draw(mutated_text(yaml.safe_dump(suite), as_yaml=True), label="suite"))
    out = box["root"] / "bench"
    run_checked(["bench", str(p), "--out", str(out)], box, (out,))


HOSTILE_TARGETS = ["file", "in_file", "dangling", "loop", "dotdot", "readonly", "long", "fifo",
                   "docs", "dataset", "empty", "dash", "newline"]  # fmt: skip


def hostile_path(kind: str, box: dict[str, Path]) -> Path | str:
    """A path of ``kind`` prepared inside the sandbox (or outside it, read-only)."""
    root = box["root"]
    p = root / f"t-{kind}"
    if kind == "file":
        p.write_text("x")
    elif kind == "in_file":
        (root / "afile").write_text("x")
        p = root / "afile" / "out"
    elif kind == "dangling":
        os.symlink(root / "nowhere", p)
    elif kind == "loop":
        os.symlink(p, p)
    elif kind == "dotdot":
        return "x/../.."
    elif kind == "readonly":
        return "/proc/vigil-hostile/out"
    elif kind == "long":
        p = root / ("n" * 300)
    elif kind == "fifo":
        os.mkfifo(p)
    elif kind == "docs":
        p.mkdir()
        (p / "thesis.tex").write_text("keep")
    elif kind == "dataset":
        return box["ds"]
    elif kind == "empty":
        return ""
    elif kind == "dash":
        p = root / "-"
    elif kind == "newline":
        p = root / "a\nb"
    return p


@SETTINGS
@given(data=st.data())
def test_hostile_output_paths(base, tmp_path, data):
    box = sandbox(base, tmp_path / "box")
    kind = data.draw(st.sampled_from(HOSTILE_TARGETS), label="target")
    target = hostile_path(kind, box)
    force = data.draw(st.booleans(), label="force")
    name = data.draw(st.sampled_from(["generate", "run", "bench", "view"]), label="cmd")
    spec, ds = str(box["spec"]), str(box["ds"])
    args = {
        "generate": ["generate", spec, "--out", str(target), "--no-render", "--duration", "1"],
        "run": ["run", ds, "--out", str(target), "--from-truth"],
        "bench": ["bench", str(box["root"] / "nosuch.yaml"), "--out", str(target)],
        "view": ["view", ds, "--rrd", str(target)],
    }[name]
    if force and name in ("generate", "run"):
        args.append("--force")
    outs = (Path(target),) if kind in ("dash", "newline", "long", "file") or name != "view" else ()
    if kind == "docs" or (kind == "dataset" and name != "generate"):
        outs = ()  # never touched: not a vigil directory of the command's kind
    run_checked(args, box, tuple(o for o in outs if str(o)))


HOSTILE_FILES = ["passwd", "zero", "fifo", "outside", "dir", "loop"]


def plant(kind: str, at: Path, box: dict[str, Path]) -> None:
    """Replace dataset file ``at`` by something no reader may open."""
    if at.is_dir() and not at.is_symlink():
        shutil.rmtree(at)
    else:
        at.unlink()
    if kind == "passwd":
        os.symlink("/etc/passwd", at)
    elif kind == "zero":
        os.symlink("/dev/zero", at)
    elif kind == "fifo":
        os.mkfifo(at)
    elif kind == "outside":
        elsewhere = box["root"] / "outside"
        elsewhere.write_text("{}")
        os.symlink(elsewhere, at)
    elif kind == "dir":
        at.mkdir()
    else:
        os.symlink(at, at)


@SETTINGS
@given(data=st.data())
def test_special_files_in_the_dataset(base, tmp_path, data):
    box = sandbox(base, tmp_path / "box")
    frames = sorted((box["ds"] / "cam" / "frames").glob("*.jpg"))
    rel = data.draw(st.sampled_from([*DATASET_FILES, "frame", "frames-dir",
                                     "truth/trajectories.parquet"]), label="file")  # fmt: skip
    at = {"frame": frames[0], "frames-dir": box["ds"] / "cam" / "frames"}.get(rel, box["ds"] / rel)
    kind = data.draw(st.sampled_from(HOSTILE_FILES), label="kind")
    plant(kind, Path(at), box)
    name = data.draw(st.sampled_from(["verify", "truth", "run-config", "view"]), label="cmd")
    args, outs = command(name, box)
    run_checked(args, box, outs)
    rrd = box["root"] / "x.rrd"
    if rrd.exists():
        data_ = rrd.read_bytes()
        assert b"root:x:0:0" not in data_  # /etc/passwd never embedded in a recording


@SETTINGS
@given(data=st.data())
def test_mutated_parquet_and_mot_files(base, tmp_path, data):
    """Truncated / spliced parquet and MOT files for the commands whose readers check them
    here (``verify``, ``view``); ``score``'s parquet readers are covered by their owners."""
    box = sandbox(base, tmp_path / "box")
    target = data.draw(
        st.sampled_from(
            [
                box["ds"] / "truth" / "trajectories.parquet",
                box["ds"] / "truth" / "boxes_cam.parquet",
                box["run"] / "tracks_ground.parquet",
                box["run"] / "cam" / "tracks.txt",
            ]
        ),
        label="file",
    )
    raw = target.read_bytes()
    cut = data.draw(st.integers(0, len(raw)), label="cut")
    junk = data.draw(st.binary(max_size=16), label="junk")
    target.write_bytes(raw[:cut] + junk + (raw[cut:] if data.draw(st.booleans()) else b""))
    name = data.draw(st.sampled_from(["verify", "view"]), label="cmd")
    args, outs = command(name, box)
    run_checked(args, box, outs)
