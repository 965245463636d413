"""Atomic dataset writing, manifests and verification."""

from __future__ import annotations

import json

import pytest

from contracts.errors import VigilError
from sim.dataset import MANIFEST, DatasetWriter, read_manifest, verify_dataset


def test_commit_writes_manifest_last_with_hashes(tmp_path):
    out = tmp_path / "ds"
    with DatasetWriter(out) as w:
        w.write_json("truth/a.json", {"x": 1})
        w.write_bytes("cam/frames/000000.jpg", b"abc")
        assert not out.exists()  # nothing visible until commit
        w.commit({"scenario": "t"})
    doc = json.loads((out / MANIFEST).read_text())
    assert doc["files"]["cam/frames/000000.jpg"] == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    )
    assert verify_dataset(out) == []
    assert not list(tmp_path.glob(".ds.partial-*"))


def test_failure_leaves_nothing(tmp_path):
    out = tmp_path / "ds"
    with pytest.raises(RuntimeError), DatasetWriter(out) as w:
        w.write_json("truth/a.json", {})
        raise RuntimeError("killed")
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_refuses_to_overwrite_without_force(tmp_path):
    out = tmp_path / "ds"
    with DatasetWriter(out) as w:
        w.write_json("old.json", {})
        w.commit({})
    with pytest.raises(VigilError, match="--force"):
        DatasetWriter(out)
    with DatasetWriter(out, force=True) as w:
        w.write_json("a.json", {})
        w.commit({})
    assert not (out / "old.json").exists() and (out / "a.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds"]  # no lock, partial or .old


def test_force_refuses_a_directory_that_is_not_a_dataset(tmp_path):
    """Issue 13.5: --force over a folder of documents removed them silently."""
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "thesis.tex").write_text("years of work")
    with pytest.raises(VigilError, match="not a vigil dataset"):
        DatasetWriter(docs, force=True)
    assert (docs / "thesis.tex").read_text() == "years of work"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["docs"]


def test_force_refuses_a_file_and_leaves_nothing(tmp_path):
    """Issue 13.5: over a file, --force left ``.NAME.old-PID`` behind."""
    f = tmp_path / "notes.txt"
    f.write_text("x")
    with pytest.raises(VigilError, match="not a directory"):
        DatasetWriter(f, force=True)
    assert f.read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_second_writer_fails_while_the_first_holds_the_lock(tmp_path):
    """Issue 13.6: two writers of one target never both succeed."""
    out = tmp_path / "ds"
    with DatasetWriter(out) as w:
        with pytest.raises(VigilError, match="is writing it right now"):
            DatasetWriter(out)
        w.commit({})
    assert (out / MANIFEST).is_file()


def test_commit_never_replaces_a_directory_that_appeared(tmp_path):
    """Without a lock (another machine on NFS), the no-replace rename still refuses."""
    from contracts.outputs import rename_noreplace

    src, dst = tmp_path / "a", tmp_path / "b"
    src.mkdir()
    dst.mkdir()  # empty: a plain rename(2) would silently replace it
    with pytest.raises(VigilError, match="appeared"):
        rename_noreplace(src, dst)
    assert src.is_dir() and dst.is_dir()


def test_verify_reports_changed_missing_and_extra(tmp_path):
    out = tmp_path / "ds"
    with DatasetWriter(out) as w:
        w.write_bytes("a.bin", b"1")
        w.write_bytes("b.bin", b"2")
        w.commit({})
    (out / "a.bin").write_bytes(b"changed")
    (out / "b.bin").unlink()
    (out / "c.bin").write_bytes(b"new")
    assert verify_dataset(out) == [
        "a.bin: changed (sha256 mismatch)",
        "b.bin: missing",
        "c.bin: not in the manifest",
    ]


def test_incomplete_directory_is_not_a_dataset(tmp_path):
    (tmp_path / "half").mkdir()
    with pytest.raises(VigilError, match=r"no manifest\.json"):
        read_manifest(tmp_path / "half")
