"""Hostile sizes at the command line (issue 13.3, 13.4): one line, status 2, nothing written,
little CPU and memory. Each command runs in a subprocess whose resource usage is read with
:func:`os.wait4` (CPU seconds rather than wall time: the machine may be loaded)."""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import pytest

#: the CLI, writing its own peak RSS (VmHWM, kB) to $HWM_FILE at exit: the ru_maxrss of a
#: child counts the pages it shared with this (large) pytest process before its exec
VIGIL = [
    sys.executable,
    "-c",
    "import atexit, os\n"
    "def _hwm():\n"
    "    with open('/proc/self/status') as f:\n"
    "        kb = next(ln for ln in f if ln.startswith('VmHWM')).split()[1]\n"
    "    with open(os.environ['HWM_FILE'], 'w') as f:\n"
    "        f.write(kb)\n"
    "atexit.register(_hwm)\n"
    "from bench.cli import main\n"
    "main()",
]
ROOT = Path(__file__).resolve().parents[2]


def bomb(key: str) -> str:
    """A 9-level billion laughs (10⁹ strings once expanded) under ``key``."""
    lines = ["description: billion laughs"] if key != "description" else []
    lines.append('a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]')
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    lines.append(f"{key}: *a8")
    return "\n".join(lines) + "\n"


def run_measured(*args: str, timeout: float = 120.0) -> tuple[int, str, float, float]:
    """(exit status, stderr, CPU seconds, peak RSS MB) of ``vigil ARGS`` (CPU from
    :func:`os.wait4`, the peak from the process's own ``VmHWM``)."""
    hwm = Path(tempfile.mkstemp(prefix="vigil-hwm-")[1])
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HWM_FILE": str(hwm)}
    proc = subprocess.Popen(
        [*VIGIL, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, text=True
    )
    killer = threading.Timer(timeout, proc.kill)
    killer.start()
    try:
        assert proc.stderr is not None
        err = proc.stderr.read()  # until the process closes it (it exits)
        _, status, usage = os.wait4(proc.pid, 0)  # reaped here, with its own usage
    finally:
        killer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    peak_kb = int(hwm.read_text() or 0)
    hwm.unlink()
    return proc.returncode, err, usage.ru_utime + usage.ru_stime, peak_kb / 1024


@functools.cache
def baseline_cpu_s() -> float:
    """CPU seconds of the cheapest refusal (``vigil generate`` on a one-line bad spec): the
    interpreter start and the CLI's imports, which every measured command pays first. The
    limits below are margins over it, so a slower machine or a heavier import does not fail
    them, while an expansion of the bomb (minutes) or a 1e12-frame plan still does."""
    with tempfile.TemporaryDirectory(prefix="vigil-baseline-") as d:
        spec = Path(d) / "bad.yaml"
        spec.write_text("name: 5\n")
        rc, _, cpu_s, _ = run_measured("generate", str(spec), "--out", str(Path(d) / "out"))
    assert rc == 2
    return cpu_s


def one_error_line(err: str) -> str:
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize(
    ("command", "key"),
    [("generate", "name"), ("bench", "name")],  # the first field: its error quoted the input
    ids=["as-a-spec", "as-a-suite"],
)
def test_alias_bomb(tmp_path: Path, command: str, key: str) -> None:
    p = tmp_path / "bomb.yaml"
    p.write_text(bomb(key))
    assert p.stat().st_size < 600
    out = tmp_path / "out"
    rc, err, cpu_s, rss_mb = run_measured(command, str(p), "--out", str(out))
    line = one_error_line(err)
    assert rc == 2 and str(p) in line and "aliases are expanded" in line
    assert cpu_s < baseline_cpu_s() + 0.5 and rss_mb < 100, (cpu_s, baseline_cpu_s(), rss_mb)
    assert not out.exists()


@pytest.mark.parametrize("duration", ["1e7", "1e12", "1e300", "inf", "nan"])
def test_duration_out_of_range(tmp_path: Path, duration: str) -> None:
    out = tmp_path / "out"
    rc, err, cpu_s, rss_mb = run_measured(
        "generate", "pets-s1", "--out", str(out), "--no-render", "--duration", duration
    )
    line = one_error_line(err)
    assert rc == 2 and "--duration" in line
    assert cpu_s < baseline_cpu_s() + 1.0 and rss_mb < 150, (cpu_s, baseline_cpu_s(), rss_mb)
    assert not out.exists()


def test_duration_over_the_tick_budget(tmp_path: Path) -> None:
    # within the 1e6-s range, but 500,000 s at 25 Hz is 12.5 million ticks
    rc, err, _, rss_mb = run_measured(
        "generate", "pets-s1", "--out", str(tmp_path / "o"), "--no-render", "--duration", "5e5"
    )
    line = one_error_line(err)
    assert rc == 2 and "--duration: 500000 s at tick_hz 25 is 12,500,001 ticks" in line
    assert rss_mb < 150


def test_rendered_frames_over_the_budget(tmp_path: Path) -> None:
    # 50,000 s of one 25 fps camera: 1.25 million frames; fine without rendering
    rc, err, _, _ = run_measured(
        "generate", "pets-s1", "--out", str(tmp_path / "o"), "--duration", "5e4"
    )
    assert rc == 2 and "sensors.cameras" in one_error_line(err)


def test_suite_duration_over_the_budget(tmp_path: Path) -> None:
    p = tmp_path / "long.yaml"
    p.write_text("name: long\nscenarios: [pets-s1]\nduration: 900000\nrender: false\n")
    rc, err, _, _ = run_measured("bench", str(p), "--out", str(tmp_path / "b"))
    line = one_error_line(err)
    assert rc == 2 and f"{p}: duration: pets-s1: 900000 s at tick_hz 25" in line
    assert not (tmp_path / "b").exists()
