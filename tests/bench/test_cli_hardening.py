"""Issue 13 regressions at the command line: exit statuses, usage errors, --force, exclusive
creation, unwritable outputs, symlinks and special files, the run↔dataset tie, --ray,
cell ids, worker counts and ``view --rrd``. Each test names the numbered problem."""

from __future__ import annotations

import copy
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from tests.conftest import BASE

VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]


def vigil(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "200"}
    return subprocess.run([*VIGIL, *args], capture_output=True, text=True, timeout=timeout, env=env)


def one_line(r: subprocess.CompletedProcess[str], status: int, needle: str = "") -> str:
    """The single stderr line of a failed command (asserting status and no traceback)."""
    assert r.returncode == status, (r.returncode, r.stderr)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert needle in lines[0], lines[0]
    return lines[0]


def tree(root: Path) -> set[str]:
    return {p.relative_to(root).as_posix() for p in root.rglob("*")}


def tiny_spec(tmp_path: Path, duration: float = 3.0) -> Path:
    spec = copy.deepcopy(BASE)
    spec["duration"] = duration
    p = tmp_path / "tiny.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


@pytest.fixture
def truth_ds(tmp_path: Path) -> Path:
    """A truth-only dataset of the tiny spec (fast)."""
    out = tmp_path / "ds"
    r = vigil("generate", str(tiny_spec(tmp_path)), "--out", str(out), "--no-render")
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture
def clip(tiny_clip: Path, tmp_path: Path) -> Path:
    """A private copy of the session's rendered tiny clip (tests damage it)."""
    dst = tmp_path / "clip"
    shutil.copytree(tiny_clip, dst)
    return dst


# --- 13.1 exit statuses ----------------------------------------------------------------


def test_verify_of_a_damaged_dataset_exits_1(truth_ds):
    (truth_ds / "truth" / "events.json").unlink()
    r = vigil("verify", str(truth_ds))
    assert r.returncode == 1 and "truth/events.json: missing" in r.stdout


def test_sigint_prints_aborted_and_exits_130(tmp_path):
    _interrupt(tmp_path, signal.SIGINT)


def test_sigterm_cleans_the_partial_dataset_and_exits_130(tmp_path):
    """13.13: a partial directory left by SIGTERM was cleaned only by a later run."""
    _interrupt(tmp_path, signal.SIGTERM)


def _default_signals() -> None:
    """In the child before exec: SIGINT and SIGTERM at their default dispositions. A test
    run started in the background by a non-interactive shell (``make test &``, some CI
    runners) inherits SIGINT *ignored*, and then Python, rightly, installs no Ctrl-C
    handler: the test would measure the runner, not vigil."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _interrupt(tmp_path: Path, sig: int) -> None:
    out = tmp_path / "ds"
    p = subprocess.Popen(
        [*VIGIL, "generate", "pets-s1", "--out", str(out), "--workers", "1", "--camera", "cam3"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_signals,
    )
    deadline = time.time() + 120
    while not list(tmp_path.glob(".ds.partial-*")) and time.time() < deadline:
        time.sleep(0.1)  # wait until the writer is at work
    time.sleep(0.5)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "aborted" in err and "Traceback" not in err
    assert sorted(x.name for x in tmp_path.iterdir()) == []  # no partial, no lock


# --- 13.2 usage errors -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["generate", "pets-s1"], "Missing option '--out'"),
        (["generate", "pets-s1", "--out", "x", "--seed", "abc"], "'--seed'"),
        (["frobnicate"], "No such command 'frobnicate'"),
        (["run"], "Missing argument"),
    ],
)
def test_usage_errors_are_one_line_with_the_usage_hint(args, needle, tmp_path):
    line = one_line(vigil(*args), 2, needle)
    assert "usage: vigil" in line and "-h` for help" in line
    assert not (tmp_path / "x").exists()


def test_bare_vigil_prints_help_and_exits_2():
    r = vigil()
    assert "generate" in r.stdout  # the command list
    one_line(r, 2, "no command given")


def test_bare_vigil_json_keeps_stdout_empty():
    r = vigil("--json")
    assert r.returncode == 2 and r.stdout == ""
    assert "generate" in r.stderr and r.stderr.rstrip().splitlines()[-1].startswith(
        "error: no command"
    )


def test_help_alias_and_version():
    for flag in ("-h", "--help"):
        r = vigil(flag)
        assert r.returncode == 0 and "generate" in r.stdout
    assert vigil("generate", "-h").returncode == 0
    r = vigil("--version")
    from importlib import metadata

    assert r.returncode == 0 and r.stdout.strip() == f"vigil {metadata.version('vigil')}"


# --- 13.5 --force, 13.6 exclusive creation, 13.7 unwritable --out -----------------------


def test_force_over_documents_and_files_is_refused(tmp_path):
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "thesis.tex").write_text("keep")
    spec = str(tiny_spec(tmp_path))
    one_line(
        vigil("generate", spec, "--out", str(docs), "--force", "--no-render"),
        2,
        "not a vigil dataset",
    )
    assert (docs / "thesis.tex").read_text() == "keep"
    f = tmp_path / "notes.txt"
    f.write_text("x")
    one_line(
        vigil("generate", spec, "--out", str(f), "--force", "--no-render"), 2, "not a directory"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["docs", "notes.txt", "tiny.yaml"]


def test_force_replaces_a_dataset_and_run_force_refuses_documents(truth_ds, tmp_path):
    spec = str(tiny_spec(tmp_path))
    r = vigil("generate", spec, "--out", str(truth_ds), "--force", "--no-render", "--seed", "3")
    assert r.returncode == 0, r.stderr
    assert json.loads((truth_ds / "manifest.json").read_text())["seed"] == 3
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "a.txt").write_text("keep")
    one_line(vigil("run", str(truth_ds), "--out", str(docs), "--force"), 2, "not a vigil run")


@pytest.mark.render
def test_two_concurrent_generates_never_both_succeed(tmp_path):
    out = tmp_path / "ds"
    cmd = [*VIGIL, "generate", "pets-s1", "--duration", "6", "--workers", "1", "--camera", "cam3",
           "--out", str(out)]  # fmt: skip
    a = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    b = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ra, rb = a.wait(timeout=300), b.wait(timeout=300)
    errs = a.stderr.read() + b.stderr.read()  # type: ignore[union-attr]
    assert sorted([ra, rb]) == [0, 2], errs
    assert "is writing it right now" in errs or "already exists" in errs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds"]


@pytest.mark.parametrize("case", ["inside_file", "dangling", "dotdot", "readonly"])
def test_unwritable_out_fails_before_any_work(tmp_path, case):
    f = tmp_path / "file"
    f.write_text("x")
    target = {
        "inside_file": str(f / "ds"),
        "dangling": str(tmp_path / "link"),
        "dotdot": "x/../..",
        "readonly": "/proc/vigil-test/ds",
    }[case]
    if case == "dangling":
        os.symlink(tmp_path / "nowhere", tmp_path / "link")
    before = tree(tmp_path)
    t0 = time.perf_counter()
    for args in (
        ["generate", "pets-s1", "--out", target],
        ["run", str(tmp_path), "--out", target],
        ["bench", "smoke", "--out", target],
    ):
        one_line(vigil(*args), 2)
    assert time.perf_counter() - t0 < 60  # nothing was simulated
    assert tree(tmp_path) == before


# --- 13.9 symlinks and special files --------------------------------------------------


def _frame(ds: Path, i: int = 0) -> Path:
    cam = next(p for p in ds.iterdir() if (p / "frames").is_dir())
    return cam / "frames" / f"{i:06d}.jpg"


@pytest.mark.render
def test_frames_linked_out_or_special_are_refused_everywhere(clip, tmp_path):
    f0, f1, f2 = _frame(clip, 0), _frame(clip, 1), _frame(clip, 2)
    for f in (f0, f1, f2):
        f.unlink()
    os.symlink("/etc/passwd", f0)
    os.symlink("/dev/zero", f1)
    os.mkfifo(f2)
    r = vigil("verify", str(clip), timeout=60)
    assert r.returncode == 1
    assert "symbolic link out of the dataset" in r.stdout and "a FIFO" in r.stdout
    rrd = tmp_path / "x.rrd"
    one_line(vigil("view", str(clip), "--rrd", str(rrd), timeout=60), 2, "refused")
    assert not rrd.exists()
    run = tmp_path / "run"
    r = vigil("run", str(clip), "--out", str(run), "--config", _tiny_cfg(tmp_path), timeout=300)
    assert r.returncode == 0, r.stderr  # 3 of 300 frames skipped: below the threshold
    gaps = json.loads((run / "run.json").read_text())["cameras"][0]["gaps"]
    assert [g["frame"] for g in gaps] == [0, 1, 2]
    assert "refused" in gaps[0]["problem"] and "FIFO" in gaps[2]["problem"]


def test_manifest_entries_with_dotdot_are_reported_not_read(truth_ds):
    m = truth_ds / "manifest.json"
    doc = json.loads(m.read_text())
    doc["files"]["../../../../etc/passwd"] = "0" * 64
    m.write_text(json.dumps(doc))
    r = vigil("verify", str(truth_ds))
    assert r.returncode == 1 and "../../../../etc/passwd: unsafe path" in r.stdout


def test_a_calibration_linked_out_of_the_dataset_is_refused(truth_ds, tmp_path):
    cal = next(truth_ds.glob("*/calibration.json"))
    outside = tmp_path / "elsewhere.json"
    outside.write_text(cal.read_text())
    cal.unlink()
    os.symlink(outside, cal)
    r = vigil("verify", str(truth_ds))
    assert r.returncode == 1 and "symbolic link out of the dataset" in r.stdout


# --- 13.10 run ↔ dataset ---------------------------------------------------------------


def _tiny_cfg(tmp_path: Path) -> str:
    p = tmp_path / "tiny.json"
    p.write_text(
        json.dumps(
            {"n_background": 100, "bridge_size": [3, 5], "min_blob_area": 15, "detect_every": 0}
        )
    )
    return str(p)


@pytest.mark.render
def test_score_refuses_a_dataset_regenerated_after_the_run(clip, tmp_path):
    run = tmp_path / "run"
    r = vigil("run", str(clip), "--out", str(run), "--from-truth")
    assert r.returncode == 0, r.stderr
    doc = json.loads((run / "run.json").read_text())
    import hashlib

    assert (
        doc["dataset_manifest_sha256"]
        == hashlib.sha256((clip / "manifest.json").read_bytes()).hexdigest()
    )
    m = json.loads((clip / "manifest.json").read_text())
    m["seed"] = 7  # as if regenerated with another seed
    (clip / "manifest.json").write_text(json.dumps(m))
    one_line(vigil("score", str(run)), 2, "changed since this run")
    assert not (run / "scores.json").exists()


@pytest.mark.render
def test_run_with_too_many_unreadable_frames_exits_1(clip, tmp_path):
    frames = sorted(_frame(clip).parent.glob("*.jpg"))
    for f in frames[100 : 100 + len(frames) // 10]:  # 10 % > the 5 % threshold
        f.unlink()
    run = tmp_path / "run"
    line = one_line(
        vigil("run", str(clip), "--out", str(run), "--config", _tiny_cfg(tmp_path)),
        1,
        "frames of camera 'cam' unreadable",
    )
    assert "more than 5%" in line and (run / "run.json").is_file()


# --- 13.11 --ray, 13.12 cell ids, 13.13 workers ------------------------------------------


@pytest.mark.parametrize(
    "address", ["foo", "host:99999", "127.0.0.1:1", "no-such-host.invalid:6379"]
)
def test_bad_ray_address_one_line_fast_no_out_dir(tmp_path, address):
    out = tmp_path / "bench"
    t0 = time.perf_counter()
    one_line(vigil("bench", "smoke", "--out", str(out), "--ray", address), 2, "--ray")
    assert time.perf_counter() - t0 < 20
    assert not out.exists()


def test_cell_ids_of_absolute_spec_paths_stay_inside_out(tmp_path):
    from bench.suite import Cell, PipelineSpec, Variant, safe_name

    spec = str(tiny_spec(tmp_path))
    cell = Cell(spec, 0, Variant(name="default"), PipelineSpec(name="p"), 1.0, False)
    assert "/" not in cell.cell_id and cell.cell_id.startswith("tiny-")
    assert safe_name("/a/tiny.yaml") != safe_name("/b/tiny.yaml")
    assert safe_name("pets-s1") == "pets-s1" and safe_name("..") != ".."


@pytest.mark.render
def test_bench_with_a_failing_cell_exits_1_and_writes_only_inside_out(tmp_path):
    """13.1 + 13.12: `.ci/run` fails on a broken cell; an absolute spec path writes inside."""
    spec = tiny_spec(tmp_path, duration=4.0)
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        yaml.safe_dump(
            {
                "name": "broken",
                "scenarios": [str(spec)],
                "pipelines": [{"name": "bad", "config": {"ground_camera": "no-such-camera"}}],
            }
        )
    )
    out = tmp_path / "bench"
    before = tree(tmp_path)
    r = vigil("bench", str(suite), "--out", str(out))
    assert r.returncode == 1, r.stderr
    assert "0 cells done, 1 failed" in r.stdout and "no camera named" in r.stdout
    assert {p for p in tree(tmp_path) - before if not p.startswith("bench")} == set()


def test_worker_counts_checked_and_capped(tmp_path):
    one_line(
        vigil("generate", "pets-s1", "--out", str(tmp_path / "d"), "--workers", "0"),
        2,
        "--workers: must be at least 1",
    )
    from bench.cli import _workers

    assert _workers(1000) == len(os.sched_getaffinity(0))
    assert _workers(1000, force=True) == 1000


# --- 13.13 view --rrd -------------------------------------------------------------------


def test_view_rrd_targets_checked_before_work(truth_ds, tmp_path):
    doc = tmp_path / "report.pdf"
    doc.write_bytes(b"%PDF-1.7 precious")
    one_line(vigil("view", str(truth_ds), "--rrd", str(doc)), 2, "not a file vigil wrote")
    assert doc.read_bytes() == b"%PDF-1.7 precious"
    one_line(vigil("view", str(truth_ds), "--rrd", str(tmp_path)), 2, "is a directory")
    one_line(
        vigil("view", str(truth_ds), "--rrd", str(tmp_path / "no" / "x.rrd")), 2, "does not exist"
    )
    one_line(vigil("view", str(truth_ds), "--rrd", "/proc/x.rrd"), 2, "cannot write")
    one_line(
        vigil("view", str(truth_ds), "--rrd", str(tmp_path / "x.rrd"), "--max-frames", "-1"),
        2,
        "--max-frames",
    )
    rrd = tmp_path / "ok.rrd"
    assert vigil("view", str(truth_ds), "--rrd", str(rrd)).returncode == 0
    assert rrd.read_bytes()[:4] == b"RRF2"
    assert vigil("view", str(truth_ds), "--rrd", str(rrd)).returncode == 0  # a recording: ok


def test_config_that_is_a_fifo_or_a_device_is_refused_not_read(truth_ds, tmp_path):
    """13.9: special files given as inputs never block or exhaust memory."""
    fifo = tmp_path / "cfg.json"
    os.mkfifo(fifo)
    for cfg in (str(fifo), "/dev/zero"):
        r = vigil("run", str(truth_ds), "--out", str(tmp_path / "r"), "--config", cfg, timeout=60)
        one_line(r, 2, "not a regular file")
    assert not (tmp_path / "r").exists()


@pytest.mark.render
def test_score_refuses_truth_linked_out_of_the_dataset(clip, tmp_path):
    """13.9: a truth file swapped for a link to another dataset's truth is not scored."""
    run = tmp_path / "run"
    assert vigil("run", str(clip), "--out", str(run), "--from-truth").returncode == 0
    traj = clip / "truth" / "trajectories.parquet"
    elsewhere = tmp_path / "other.parquet"
    shutil.move(traj, elsewhere)
    os.symlink(elsewhere, traj)
    one_line(vigil("score", str(run)), 2, "symbolic link out of the dataset")


def test_an_error_escaping_after_a_stop_request_is_the_stop(monkeypatch) -> None:
    """SIGTERM landing inside a ctypes call (a GL upload) surfaces as ``ArgumentError``
    wrapping the handler's exception: still "aborted" and 130, not an internal error."""
    import ctypes

    from bench import cli
    from contracts import interrupt

    monkeypatch.delenv("VIGIL_DEBUG", raising=False)
    wrapped = ctypes.ArgumentError("argument 3: _Terminated: ")
    assert cli._exit_status(wrapped) == 1  # no stop requested: a bug, one line, status 1
    interrupt.request(signal.SIGTERM)
    try:
        assert cli._exit_status(wrapped) == 130
    finally:
        interrupt.clear()
