"""contracts.safe_open: only regular files inside the dataset are opened."""

from __future__ import annotations

import os

import pytest

from contracts.errors import VigilError
from contracts.safe_open import dataset_file, file_problem, read_dataset_bytes


@pytest.fixture
def ds(tmp_path):
    root = tmp_path / "ds"
    (root / "cam" / "frames").mkdir(parents=True)
    (root / "cam" / "frames" / "000000.jpg").write_bytes(b"jpeg")
    (root / "inside.json").write_text("{}")
    return root


def test_regular_file_and_inside_link_are_read(ds):
    os.symlink(ds / "inside.json", ds / "alias.json")
    assert read_dataset_bytes(ds / "cam" / "frames" / "000000.jpg", ds) == b"jpeg"
    assert read_dataset_bytes(ds / "alias.json", ds) == b"{}"
    assert file_problem(ds, "inside.json") is None


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda p, ds: os.symlink("/etc/passwd", p), "symbolic link out of the dataset"),
        (lambda p, ds: os.symlink("/dev/zero", p), "out of the dataset"),
        (lambda p, ds: os.mkfifo(p), "not a regular file (a FIFO)"),
        (lambda p, ds: p.mkdir(), "(a directory)"),
        (lambda p, ds: os.symlink(p, p), "dangling symbolic link"),  # a loop resolves nowhere
    ],
)
def test_special_files_and_links_out_are_refused_without_opening(ds, make, needle):
    p = ds / "bad.json"
    make(p, ds)
    with pytest.raises(VigilError, match="refused") as e:
        read_dataset_bytes(p, ds)  # a FIFO would block forever if it were opened
    assert needle in str(e.value) and "bad.json" in str(e.value)


def test_a_linked_directory_out_of_the_dataset_is_refused(ds, tmp_path):
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "000000.jpg").write_bytes(b"secret")
    os.symlink(tmp_path / "elsewhere", ds / "cam2")
    with pytest.raises(VigilError, match="out of the dataset"):
        dataset_file(ds / "cam2" / "000000.jpg", ds)


def test_dotdot_and_absolute_entries_are_unsafe(ds):
    assert file_problem(ds, "../../../../etc/passwd") == "unsafe path (absolute or '..')"
    assert file_problem(ds, "/etc/passwd") == "unsafe path (absolute or '..')"
    assert file_problem(ds, "cam/../inside.json") == "unsafe path (absolute or '..')"
    with pytest.raises(VigilError, match="unsafe path"):
        dataset_file(ds / ".." / ".." / "etc" / "passwd", ds)
    with pytest.raises(VigilError, match="missing file"):
        dataset_file(ds / "nope.json", ds)


def test_without_a_root_devices_are_still_refused(tmp_path):
    with pytest.raises(VigilError, match="character device"):
        read_dataset_bytes("/dev/zero")
