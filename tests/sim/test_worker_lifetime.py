"""Pool workers die with their parent: SIGKILL the parent, the workers are gone in seconds.

A parent process starts a pool the way ``vigil bench`` (``process_pool``) or
``vigil generate --workers 2`` (``spawn_pool``) does, gives it a task that sleeps for
ten minutes, prints its worker pids and waits. The test SIGKILLs the parent (no chance
to clean up) and checks that every worker — busy or idle — is gone within a few seconds.
The same parent without the lifetime guard leaves its workers running: the control case
that shows the test can fail.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux prctl")

ROOT = Path(__file__).resolve().parents[2]

PARENT = textwrap.dedent(
    """
    import json, os, sys, time
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp
    from sim.worker_lifetime import process_pool, spawn_pool


    def hold(seconds):
        time.sleep(seconds)
        return os.getpid()


    def main(kind):
        if kind == "pool":  # sim/camera_job.py: a multiprocessing.Pool
            pool = spawn_pool(2)
            submit = lambda *a: pool.apply_async(hold, a).get
            pids = {p.pid for p in pool._pool}
        else:  # bench/suite.py: a ProcessPoolExecutor; "control": one without the guard
            ex = process_pool(2) if kind == "executor" else ProcessPoolExecutor(
                2, mp_context=mp.get_context("spawn"))
            submit = lambda *a: ex.submit(hold, *a).result
            pids = set()
        seen = set()
        while len(seen) < 2:  # both workers initialised (guard armed) and answering
            seen |= {get() for get in [submit(0.3), submit(0.3)]}
        assert not pids or seen == pids
        submit(600)  # one worker busy for ten minutes, the other idle on the queue
        print(json.dumps(sorted(seen)), flush=True)
        time.sleep(600)


    if __name__ == "__main__":
        main(sys.argv[1])
    """
)


def alive(pid: int) -> bool:
    """Running (a zombie waiting to be reaped counts as gone)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


def start_parent(kind: str, where: Path) -> tuple[subprocess.Popen[str], list[int]]:
    script = where / "parent.py"  # a file, so that spawned workers can import ``hold``
    script.write_text(PARENT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    parent = subprocess.Popen(
        [sys.executable, str(script), kind], stdout=subprocess.PIPE, text=True, env=env
    )
    assert parent.stdout is not None
    line = parent.stdout.readline()  # blocks until the pool is up (or the parent died)
    assert line, f"parent exited early with {parent.wait()}"
    pids = json.loads(line)
    assert len(pids) == 2 and all(alive(p) for p in pids)
    return parent, pids


def wait_gone(pids: list[int], timeout_s: float) -> list[int]:
    deadline = time.monotonic() + timeout_s
    left = [p for p in pids if alive(p)]
    while left and time.monotonic() < deadline:
        time.sleep(0.1)
        left = [p for p in left if alive(p)]
    return left


@pytest.mark.parametrize("kind", ["executor", "pool"])
def test_workers_die_when_the_parent_is_sigkilled(kind, tmp_path):
    parent, pids = start_parent(kind, tmp_path)
    try:
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        assert wait_gone(pids, timeout_s=5.0) == []
    finally:
        for p in pids:  # never leave a sleeper behind, whatever happened
            if alive(p):
                os.kill(p, signal.SIGKILL)


def test_control_unguarded_workers_outlive_a_sigkilled_parent(tmp_path):
    parent, pids = start_parent("control", tmp_path)
    try:
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        time.sleep(1.0)
        assert all(alive(p) for p in pids)  # the orphans the guard prevents
    finally:
        for p in pids:
            if alive(p):
                os.kill(p, signal.SIGKILL)


def test_die_with_parent_in_a_process_whose_parent_is_alive():
    """Arming the signal does not end a process whose parent is the expected one."""
    code = (
        "import os, sys; from sim.worker_lifetime import die_with_parent; "
        "print(die_with_parent(int(sys.argv[1])))"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-c", code, str(os.getpid())], capture_output=True,
                       text=True, env=env, timeout=60)  # fmt: skip
    assert r.returncode == 0 and r.stdout.strip() == "True", r.stderr


def test_orphaned_before_arming_exits_at_once():
    """If the parent already died (the current parent is not the expected pid), exit."""
    code = "import sys; from sim.worker_lifetime import die_with_parent; die_with_parent(1)"
    if os.getpid() == 1:  # pragma: no cover - the child's parent would be pid 1
        pytest.skip("the test runner is pid 1")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-c", code], env=env, timeout=60)
    assert r.returncode == 128 + signal.SIGTERM
