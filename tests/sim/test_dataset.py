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
    out.mkdir()
    (out / "keep.txt").write_text("x")
    with pytest.raises(VigilError, match="--force"):
        DatasetWriter(out)
    with DatasetWriter(out, force=True) as w:
        w.write_json("a.json", {})
        w.commit({})
    assert not (out / "keep.txt").exists()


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
