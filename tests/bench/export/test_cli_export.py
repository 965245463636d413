"""``vigil export`` from the command line: output, --force, and bad input (one line,
status 2, nothing written)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bench.export import export_dataset
from contracts.errors import VigilError

VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]

pytestmark = pytest.mark.render


def run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*VIGIL, *map(str, args)], capture_output=True, text=True, timeout=300)


def _one_line_status_2(r: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in lines[0], lines[0]


def test_export_prints_what_it_wrote_and_force_replaces(tiny_clip, tmp_path):
    out = tmp_path / "mot"
    r = run("export", tiny_clip, "--format", "mot", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "mot export written to" in r.stdout and "hard links" in r.stdout
    assert "luggage (12)" in r.stdout
    r = run("export", tiny_clip, "--format", "ground", "--out", out)
    _one_line_status_2(r, "already exists", "--force")
    r = run("export", tiny_clip, "--format", "ground", "--out", out, "--force")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["export.json", "ground.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mot"]  # no partial left


@pytest.mark.parametrize(
    "case",
    [
        "missing",
        "not_dataset",
        "format",
        "camera",
        "no_lasers",
        "inside",
        "foreign",
        "boxes",
        "dangling",
        "under_file",
    ],
)
def test_bad_input_one_line_status_2_nothing_written(case, tiny_clip, tmp_path):
    out = tmp_path / "out"
    ds, fmt, extra, needles = tiny_clip, "mot", [], []
    if case == "missing":
        ds, needles = tmp_path / "nope", ["not a directory"]
    elif case == "not_dataset":
        (tmp_path / "plain").mkdir()
        ds, needles = tmp_path / "plain", ["no manifest.json"]
    elif case == "format":
        fmt, needles = "kitti", ["--format", "unknown format 'kitti'", "mot, coco, rosbag2"]
    elif case == "camera":
        extra, needles = ["--camera", "cam9"], ["--camera", "unknown camera 'cam9'", "cam"]
    elif case == "no_lasers":
        fmt, needles = "rosbag2", ["manifest.json", "no lasers"]
    elif case == "inside":
        out, needles = tiny_clip / "export", ["--out", "inside"]
    elif case == "foreign":
        out.mkdir()
        (out / "notes.txt").write_text("mine")
        extra, needles = ["--force"], ["not a vigil export"]
    elif case == "dangling":  # contracts.outputs.check_output, as every other --out
        out.symlink_to(tmp_path / "nowhere")
        needles = [str(out), "dangling symbolic link"]
    elif case == "under_file":
        (tmp_path / "f").write_text("")
        out, needles = tmp_path / "f" / "out", ["is not a directory"]
    else:
        fmt, extra, needles = "coco", ["--boxes", "full"], ["--boxes"]
    before = sorted(p.name for p in tmp_path.iterdir())
    _one_line_status_2(run("export", ds, "--format", fmt, "--out", out, *extra), *needles)
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert not (tiny_clip / "export").exists()
    if case == "foreign":
        assert (out / "notes.txt").read_text() == "mine"


def test_damaged_dataset_fails_midway_and_leaves_nothing(tiny_clip, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds)
    (ds / "cam" / "masks" / "000200.png").unlink()
    with pytest.raises(VigilError, match="missing mask file"):
        export_dataset(ds, "coco", tmp_path / "coco")
    (ds / "cam" / "frames" / "000150.jpg").unlink()
    with pytest.raises(VigilError, match="missing frame file"):
        export_dataset(ds, "mot", tmp_path / "mot")
    assert sorted(p.name for p in Path(tmp_path).iterdir()) == ["ds"]


def test_truth_only_dataset_has_no_boxes(tmp_path):
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("pets-s3")
    ds, _ = generate(spec, tmp_path / "s3", duration=2.0, render=False)
    with pytest.raises(VigilError, match="--no-render"):
        export_dataset(ds, "mot", tmp_path / "mot")
    export_dataset(ds, "ground", tmp_path / "ground")  # ground needs no rendering
    assert (tmp_path / "ground" / "ground.csv").is_file()


def test_copies_when_hard_links_fail(tiny_clip, tmp_path, monkeypatch):
    import errno
    import os

    def no_link(src, dst):
        raise OSError(errno.EXDEV, os.strerror(errno.EXDEV))

    monkeypatch.setattr(os, "link", no_link)
    doc = export_dataset(tiny_clip, "mot", tmp_path / "mot")
    fr = doc["frames"]
    assert fr["mode"] == "copies" and fr["copied"] == 301 and fr["linked"] == 0
    assert fr["reason"] == os.strerror(errno.EXDEV)
    (seq,) = doc["sequences"]
    a, b = (
        tiny_clip / "cam" / "frames" / "000007.jpg",
        tmp_path / "mot" / seq / "img1" / "000008.jpg",
    )
    assert not os.path.samefile(a, b) and a.read_bytes() == b.read_bytes()


def test_interrupted_export_leaves_nothing(tiny_clip, tmp_path, monkeypatch):
    from bench.export import _common

    calls = {"n": 0}
    real = _common.FrameLinker.place

    def place(self, src, dst):
        calls["n"] += 1
        if calls["n"] == 50:
            raise KeyboardInterrupt
        real(self, src, dst)

    monkeypatch.setattr(_common.FrameLinker, "place", place)
    with pytest.raises(KeyboardInterrupt):
        export_dataset(tiny_clip, "coco", tmp_path / "coco")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "fmt, damaged", [("mot", "boxes_cam.parquet"), ("coco", "boxes_cam.parquet"),
                     ("ground", "trajectories.parquet")],
)  # fmt: skip
def test_corrupt_truth_table_one_line(fmt, damaged, tiny_clip, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds)
    (ds / "truth" / damaged).write_bytes(b"PAR1 not really parquet")
    r = run("export", ds, "--format", fmt, "--out", tmp_path / "out")
    _one_line_status_2(r, damaged, "corrupt parquet")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds"]


def test_truth_table_linked_out_of_the_dataset_refused(tiny_clip, tmp_path):
    """The export reads truth through contracts.io (schema checked, only regular files
    inside the dataset), as every other reader does."""
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds)
    outside = tmp_path / "elsewhere.parquet"
    (ds / "truth" / "trajectories.parquet").rename(outside)
    (ds / "truth" / "trajectories.parquet").symlink_to(outside)
    r = run("export", ds, "--format", "ground", "--out", tmp_path / "out")
    _one_line_status_2(r, "trajectories.parquet", "refused")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("fmt, rel", [("mot", "frames/000010.jpg"), ("coco", "masks/000010.png")])
def test_frame_or_mask_linked_out_of_the_dataset_refused(fmt, rel, tiny_clip, tmp_path):
    """Frames and masks are placed or read only as regular files inside the dataset
    (contracts.safe_open): a symbolic link out of it is refused, never linked or read."""
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds)
    target = ds / "cam" / rel
    outside = tmp_path / f"elsewhere{target.suffix}"
    target.rename(outside)
    target.symlink_to(outside)
    with pytest.raises(VigilError, match="refused: symbolic link out of the dataset"):
        export_dataset(ds, fmt, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_concurrent_exports_never_both_succeed(tiny_clip, tmp_path, monkeypatch):
    """An export holds contracts.outputs.OutputLock on --out for the whole write, and an
    export that appeared meanwhile is not replaced without --force (issue 13, item 6)."""
    import bench.export as ex
    from contracts.outputs import OutputLock

    out = tmp_path / "out"
    with OutputLock(out):
        r = run("export", tiny_clip, "--format", "ground", "--out", out)
    _one_line_status_2(r, "another vigil process", "writing it")
    real = ex._write

    def other_export_finishes_first(*args, **kw):
        body = real(*args, **kw)
        out.mkdir()  # what another export (without the lock: an older vigil) leaves
        (out / "export.json").write_text("{}")
        (out / "ground.csv").write_text("theirs")
        return body

    monkeypatch.setattr(ex, "_write", other_export_finishes_first)
    with pytest.raises(VigilError, match="already exists; pass --force"):
        export_dataset(tiny_clip, "mot", out)
    assert (out / "ground.csv").read_text() == "theirs"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no partial, no lock left
