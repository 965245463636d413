"""contracts.outputs: output paths checked before any work; exclusive creation."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from contracts.errors import VigilError
from contracts.outputs import OutputLock, check_output, clean_stale_siblings


def test_fresh_and_empty_targets_pass_and_nothing_is_left(tmp_path):
    assert check_output(tmp_path / "a" / "b", "dataset") == tmp_path / "a" / "b"
    (tmp_path / "empty").mkdir()
    assert check_output(tmp_path / "empty", "run") == tmp_path / "empty"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty"]  # probe removed


@pytest.mark.parametrize(
    ("target", "needle"),
    [
        ("x/../..", "ends in '.' or '..'"),
        ("", "ends in '.' or '..'"),
        ("/proc/vigil-x/out", "cannot write in /proc"),
    ],
)
def test_unusable_paths(target, needle):
    with pytest.raises(VigilError) as e:
        check_output(target, "dataset")
    assert needle in str(e.value)


def test_inside_a_file_dangling_link_and_kinds(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(VigilError, match="is not a directory"):
        check_output(f / "out", "dataset")
    os.symlink(tmp_path / "nowhere", tmp_path / "dangling")
    with pytest.raises(VigilError, match="dangling symbolic link"):
        check_output(tmp_path / "dangling", "run")
    with pytest.raises(VigilError, match="not a directory"):
        check_output(f, "dataset", force=True)
    with pytest.raises(VigilError, match="is a directory"):
        check_output(tmp_path, "file")
    with pytest.raises(VigilError, match="not a file vigil wrote"):
        check_output(f, "file")
    assert check_output(f, "file", accept_file=lambda p: True) == f


def test_force_only_over_a_vigil_directory_of_the_kind(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    (d / "manifest.json").write_text("{}")
    with pytest.raises(VigilError, match="use --force"):
        check_output(d, "dataset")
    assert check_output(d, "dataset", force=True) == d
    with pytest.raises(VigilError, match="not a vigil run"):
        check_output(d, "run", force=True)
    with pytest.raises(VigilError, match="not a vigil bench"):
        check_output(d, "bench")
    (d / "bench.json").write_text("{}")
    assert check_output(d, "bench") == d  # resumed


def test_lock_is_exclusive_across_processes_and_removed(tmp_path):
    target = tmp_path / "ds"
    code = (
        "import sys; from contracts.outputs import OutputLock; from contracts.errors import "
        "VigilError\ntry:\n OutputLock(sys.argv[1])\nexcept VigilError as e:\n print(e.problem)"
    )
    with OutputLock(target):
        r = subprocess.run([sys.executable, "-c", code, str(target)], capture_output=True,
                           text=True, timeout=60)  # fmt: skip
        assert f"pid {os.getpid()}" in r.stdout and "is writing it" in r.stdout
    assert list(tmp_path.iterdir()) == []
    with OutputLock(target):  # free again
        pass


def test_stale_siblings_of_dead_processes_are_removed(tmp_path):
    target = tmp_path / "ds"
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    dead = tmp_path / f".ds.partial-{p.pid}"
    dead.mkdir()
    live = tmp_path / f".ds.partial-{os.getpid()}"
    live.mkdir()
    clean_stale_siblings(target)
    assert not dead.exists() and live.exists()
