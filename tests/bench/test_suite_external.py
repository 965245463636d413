"""Users' methods in suites (bench/external.py): the example SORT tracker beside the
built-in pipeline, failing commands, caching, and bad suite entries.

One short rendered pets-s1 clip (8 s: the owner walks in from about frame 105) is
generated once for the module and shared by every bench directory (``datasets/``
symlinked), because rendering is the slow part.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from bench.report import write_report
from bench.suite import Suite, expand, load_suite, run_suite
from contracts.errors import VigilError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]
CLIP = {"scenarios": ["pets-s1"], "seeds": [0], "duration": 8, "cameras": ["cam3"]}
SORT_CMD = "{python} -m sort_tracker {dataset} {out}"

pytestmark = pytest.mark.render


def _write_suite(where: Path, pipelines: list[dict], name: str = "ext") -> Path:
    """A suite file in ``where`` (the directory its external methods run in)."""
    p = where / f"{name}.yaml"
    p.write_text(yaml.safe_dump({"name": name, **CLIP, "pipelines": pipelines}))
    return p


@pytest.fixture(scope="module")
def datasets(tmp_path_factory) -> Path:
    """``datasets/`` of a bench directory holding the 8-s clip (generated once)."""
    base = tmp_path_factory.mktemp("shared")
    suite = Suite.model_validate({"name": "gen", **CLIP})
    from bench.suite import code_version, prepare_dataset

    prepare_dataset(expand(suite)[0], str(base), code_version())
    return base / "datasets"


def _bench_dir(tmp_path: Path, datasets: Path) -> Path:
    out = tmp_path / "bench"
    out.mkdir()
    (out / "datasets").symlink_to(datasets, target_is_directory=True)
    return out


@pytest.fixture
def example_dir(tmp_path) -> Path:
    """A copy of examples/sort_tracker next to the suite file (the user's project)."""
    d = tmp_path / "project"
    shutil.copytree(
        EXAMPLES / "sort_tracker", d / "sort_tracker", ignore=shutil.ignore_patterns("__pycache__")
    )
    return d


def _tracking_table(md: str) -> dict[str, list[str]]:
    """pipeline name → cells of its row in report.md's Tracking table."""
    part = md.split("## Tracking", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in part.splitlines() if ln.startswith("|")]
    header = [c.strip() for c in rows[0].strip("|").split("|")]
    out = {}
    for ln in rows[2:]:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        out[cells[header.index("pipeline")]] = cells
    out["__header__"] = header
    return out


def test_example_tracker_beside_builtin_in_report(tmp_path, datasets, example_dir):
    """Built-in pipeline, the example as a command and as an entry point: all three in
    one Tracking table with numbers; the two example forms score identically."""
    p = _write_suite(
        example_dir,
        [
            {"name": "vigil"},
            {"name": "sort", "command": SORT_CMD},
            {"name": "sort-entry", "module": "sort_tracker:run"},
        ],
    )
    suite, _ = load_suite(str(p))
    out = _bench_dir(tmp_path, datasets)
    res = run_suite(suite, out)
    assert res.failures == []
    by = {r["pipeline"]: r for r in res.records}
    assert set(by) == {"vigil", "sort", "sort-entry"}
    cmd_cell = out / "cells" / by["sort"]["cell"]
    assert (cmd_cell / "out" / "cam3" / "tracks.txt").is_file()
    assert (cmd_cell / "out" / "ground.csv").is_file()
    assert "cam3: 201 frames" in (cmd_cell / "method.log").read_text()
    s, e = by["sort"]["scores"], by["sort-entry"]["scores"]
    assert s["tracking"]["image"]["MOTA"] == e["tracking"]["image"]["MOTA"]
    assert s["tracking"]["image"]["MOTA"] > 0.5  # one person walking in, unoccluded
    assert s["tracking"]["ground"]["IDF1"] > 0.5
    assert "events" not in s  # the example writes no events.json
    assert s["timing"]["frames"] == 201 and s["timing"]["frames_per_s"] > 0
    md_path, _ = write_report(out)
    md = md_path.read_text()
    table = _tracking_table(md)
    col = table["__header__"].index("image MOTA")
    for name in ("vigil", "sort", "sort-entry"):
        assert table[name][col] not in ("—", "None"), (name, table[name])
    assert float(table["sort"][col]) == pytest.approx(s["tracking"]["image"]["MOTA"], abs=5e-4)
    # Table 1: the example has no events; its event columns are blank, not "None"
    t1 = md.split("## Left-luggage events", 1)[1].split("\n## ", 1)[0]
    sort_row = next(ln for ln in t1.splitlines() if "| sort |" in ln)
    assert "None" not in sort_row and "—" in sort_row


def test_cells_are_cached_and_a_changed_command_reruns(tmp_path, datasets, example_dir):
    p = _write_suite(example_dir, [{"name": "sort", "command": SORT_CMD}])
    out = _bench_dir(tmp_path, datasets)
    first = run_suite(load_suite(str(p))[0], out).records[0]
    log = out / "cells" / first["cell"] / "method.log"
    stamp = log.stat().st_mtime_ns
    again = run_suite(load_suite(str(p))[0], out).records[0]
    assert again["cached"] and again["cell"] == first["cell"]
    assert log.stat().st_mtime_ns == stamp  # not run again
    # the same program spelled differently is a different command: a new cell
    p = _write_suite(
        example_dir, [{"name": "sort", "command": SORT_CMD.replace("{out}", "'{out}'")}]
    )
    changed = run_suite(load_suite(str(p))[0], out).records[0]
    assert not changed["cached"] and changed["cell"] != first["cell"]
    assert changed["scores"]["MOTA"] == first["scores"]["MOTA"]


def test_failing_methods_fail_their_cells_and_bench_exits_1(tmp_path, datasets):
    boom = "{python} -c \"import sys; print('tracker blew up'); sys.exit(3)\" {dataset} {out}"
    silent = "{python} -c pass {dataset} {out}"
    slow = "{python} -c 'import time; time.sleep(60)' {dataset} {out}"
    garbage = (
        "{python} -c \"import pathlib, sys; p = pathlib.Path(sys.argv[2], 'cam3'); p.mkdir(); "
        "(p / 'tracks.txt').write_text('1,1,nan,0,10,10\\n')\" {dataset} {out}"
    )
    p = _write_suite(
        tmp_path,
        [
            {"name": "boom", "command": boom},
            {"name": "silent", "command": silent},
            {"name": "slow", "command": slow, "timeout": 1},
            {"name": "garbage", "command": garbage},
        ],
    )
    out = _bench_dir(tmp_path, datasets)
    r = subprocess.run(
        [*VIGIL, "bench", str(p), "--out", str(out)], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 1, r.stdout + r.stderr
    doc = json.loads((out / "results.json").read_text())
    assert doc["cells"] == []
    errors = {f["cell"].split("__")[-1].rsplit("-", 1)[0]: f["error"] for f in doc["failures"]}
    assert "exited with status 3" in errors["boom"] and "tracker blew up" in errors["boom"]
    assert "wrote no result file" in errors["silent"]
    assert "timed out after 1 s" in errors["slow"]
    assert "cam3/tracks.txt: line 1" in errors["garbage"]  # the scorer's one-line reason
    assert "failed:" in r.stdout and "tracker blew up" in r.stdout
    md = (out / "report.md").read_text()
    assert "## Failures" in md and "tracker blew up" in md
    # nothing half-done counts as done: no scores.json in the failed cells
    assert not list((out / "cells").glob("*/scores.json"))


def test_method_dies_with_timeout_group(tmp_path, datasets):
    """A timed-out command's own children are killed too (its process group)."""
    marker = tmp_path / "child-alive"
    child = f"import time; time.sleep(3); open({str(marker)!r}, 'w')"
    (tmp_path / "fork.py").write_text(
        "import subprocess, sys, time\n"
        f"subprocess.Popen([sys.executable, '-c', {child!r}])\n"
        "time.sleep(60)\n"
    )
    cmd = "{python} fork.py {dataset} {out}"
    p = _write_suite(tmp_path, [{"name": "fork", "command": cmd, "timeout": 1}])
    res = run_suite(load_suite(str(p))[0], _bench_dir(tmp_path, datasets))
    assert "timed out after 1 s" in res.failures[0]["error"]
    time.sleep(4)
    assert not marker.exists()


BAD = [
    (
        {"name": "x", "command": SORT_CMD, "module": "m:run"},
        "pipelines[0].module",
        "either command or module",
    ),
    (
        {"name": "x", "command": "{python} t.py {data} {out}"},
        "pipelines[0].command",
        "unknown placeholder {data}",
    ),
    (
        {"name": "x", "command": "{python} t.py {0} {dataset} {out}"},
        "pipelines[0].command",
        "unknown placeholder {0}",
    ),
    (
        {"name": "x", "command": "{python} t.py {dataset}"},
        "pipelines[0].command",
        "must contain {out}",
    ),
    (
        {"name": "x", "command": "{python} 't.py {dataset} {out}"},
        "pipelines[0].command",
        "cannot be split",
    ),
    (
        {"name": "x", "command": "no-such-program-xyz {dataset} {out}"},
        "pipelines[0].command",
        "not found",
    ),
    (
        {"name": "x", "module": "no_such_module_xyz:run"},
        "pipelines[0].module",
        "cannot import 'no_such_module_xyz'",
    ),
    ({"name": "x", "module": "mymethod:nope"}, "pipelines[0].module", "has no function 'nope'"),
    ({"name": "x", "module": "mymethod"}, "pipelines[0].module", "package.module:function"),
    (
        {"name": "x", "module": "mymethod:run", "config": {"a": 1}},
        "pipelines[0].config",
        "not allowed with module",
    ),
    ({"name": "x", "command": SORT_CMD, "timeout": 0}, "pipelines[0].timeout", ""),
]


@pytest.mark.parametrize(("entry", "field", "problem"), BAD)
def test_bad_external_entries_name_file_and_field(tmp_path, entry, field, problem):
    (tmp_path / "mymethod.py").write_text("def run(dataset, out):\n    pass\n")
    p = _write_suite(tmp_path, [{"name": "default"}, entry])
    field = field.replace("[0]", "[1]")
    with pytest.raises(VigilError) as info:
        load_suite(str(p))
    assert info.value.file == str(p) and info.value.field == field, info.value.message
    assert problem in info.value.problem


def test_bad_entry_via_cli_one_line_status_2(tmp_path):
    p = _write_suite(tmp_path, [{"name": "x", "command": "{python} t.py {dataset} {outdir}"}])
    out = tmp_path / "never"
    r = subprocess.run(
        [*VIGIL, "bench", str(p), "--out", str(out)], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert str(p) in lines[0] and "pipelines[0].command" in lines[0] and "{outdir}" in lines[0]
    assert not out.exists()


def test_example_suite_is_valid():
    suite, _ = load_suite(str(EXAMPLES / "sort_suite.yaml"))
    assert suite.base_dir == EXAMPLES
    names = [c.pipeline.name for c in expand(suite)]
    assert names == ["vigil", "sort"]


def test_method_argv_fills_placeholders_per_word(tmp_path):
    """Placeholders are filled in after splitting, so a path with spaces stays one word."""
    from bench.external import fingerprint, method_argv
    from bench.suite import PipelineSpec

    ds = tmp_path / "my data"
    ds.mkdir()
    (ds / "manifest.json").write_text(
        json.dumps({"sensors": [{"type": "laser", "name": "l1"}, {"type": "camera", "name": "c7"}]})
    )
    cmd = "{python} 'my tracker.py' --data={dataset} {out} --cam {camera} -s{seed} {{x}}"
    pl = PipelineSpec(name="m", command=cmd)
    argv = method_argv(pl, ds, tmp_path / "o", 4)
    assert argv == [
        sys.executable, "my tracker.py", f"--data={ds}", str(tmp_path / "o"),
        "--cam", "c7", "-s4", "{x}",
    ]  # fmt: skip
    entry = PipelineSpec(name="m", module="pkg.mod:fn")
    argv = method_argv(entry, ds, tmp_path / "o", 4)
    assert argv[0] == sys.executable and argv[-4:] == [
        "pkg.mod",
        "fn",
        str(ds),
        str(tmp_path / "o"),
    ]
    assert fingerprint(pl) != fingerprint(PipelineSpec(name="m", command=cmd + " "))
    assert fingerprint(pl) == fingerprint(PipelineSpec(name="other", command=cmd, timeout=5))


def _alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie nobody reaped counts as dead)."""
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "\nState:\tZ" not in state


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG")
def test_method_dies_when_the_bench_is_killed(tmp_path):
    """SIGKILL of the process running a method ends the method too."""
    import os
    import signal

    pid_file = tmp_path / "child.pid"
    child = f"import os, time; open({str(pid_file)!r}, 'w').write(str(os.getpid())); time.sleep(60)"
    parent = (
        "import sys; from pathlib import Path; from bench.external import run_method; "
        f"run_method([sys.executable, '-c', {child!r}], Path({str(tmp_path)!r}), "
        f"Path({str(tmp_path / 'm.log')!r}), 120, 'm')"
    )
    proc = subprocess.Popen([sys.executable, "-c", parent])
    deadline = time.monotonic() + 60
    while not pid_file.is_file() or not pid_file.read_text():
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.1)
    pid = int(pid_file.read_text())
    assert _alive(pid)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(pid)
