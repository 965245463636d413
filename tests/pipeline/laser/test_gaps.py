"""Damaged laser recordings: the pipeline skips lost scans, reports them exactly, tracks on.

A 30-s ``lab-pingpong`` session (three lasers, 10 Hz, 301 scans each) is re-chunked into
chunks of 50 scans (the on-disk format allows any chunk size; the simulator writes 600),
so a lost chunk is a 5-s stretch of one laser. Each test damages a copy — a deleted
chunk, a truncated one, one with overwritten bytes, rows dropped or with broken times
inside a chunk — and checks ``run.json`` names each file, scan index range and time
range, and that tracking on the remaining scans still finds the people.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from bench.score_laser import score_laser_run
from contracts.errors import VigilError
from pipeline.laser.run import run_laser
from pipeline.laser.scans import iter_chunks, laser_infos
from sim.dataset import read_npz
from sim.laser import write_npz

CHUNK = 50
CFG = {"activity": False}
LASERS = ("laser1", "laser2", "laser3")
MEMBERS = ("t", "ranges", "true_range", "hit_id")


def rechunk(ds: Path, laser: str, size: int) -> None:
    """Rewrite one laser's scans as chunks of ``size`` scans (same format as sim/laser.py)."""
    root = ds / laser
    meta = json.loads((root / "meta.json").read_text())
    parts: dict[str, list[np.ndarray]] = {k: [] for k in MEMBERS}
    for c in meta["chunks"]:
        z = read_npz(root / c["file"], MEMBERS)
        for k in MEMBERS:
            parts[k].append(z[k])
        (root / c["file"]).unlink()
    arrays = {k: np.concatenate(v) for k, v in parts.items()}
    chunks = []
    for k, a in enumerate(range(0, arrays["t"].size, size)):
        b = min(a + size, arrays["t"].size)
        name = f"scans-{k:04d}.npz"
        write_npz(root / name, {m: v[a:b] for m, v in arrays.items()})
        t = arrays["t"]
        chunks.append({"file": name, "first_scan": a, "n_scans": b - a,
                       "t_first": float(t[a]), "t_last": float(t[b - 1])})  # fmt: skip
    meta["chunks"] = chunks
    (root / "meta.json").write_text(json.dumps(meta, indent=2))


@pytest.fixture(scope="module")
def lab(tmp_path_factory) -> Path:
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("lab-pingpong")
    ds, _ = generate(spec, tmp_path_factory.mktemp("lab") / "lab", seed=0, duration=30.0)
    for las in LASERS:
        rechunk(ds, las, CHUNK)
    return ds


@pytest.fixture(scope="module")
def baseline(lab, tmp_path_factory) -> tuple[dict, dict]:
    run = tmp_path_factory.mktemp("base") / "run"
    doc = run_laser(lab, run, CFG)
    return doc, score_laser_run(run)["tracking"]


def damaged(lab: Path, tmp_path: Path) -> Path:
    ds = tmp_path / "ds"
    shutil.copytree(lab, ds)
    return ds


def gaps_of(doc: dict) -> dict[str, list[dict]]:
    return {las["name"]: las["gaps"] for las in doc["lasers"]}


def test_rechunked_baseline_is_whole(lab, baseline):
    doc, tracking = baseline
    assert [len(json.loads((lab / n / "meta.json").read_text())["chunks"]) for n in LASERS] == [
        7,
        7,
        7,
    ]
    assert doc["n_gaps"] == 0 and all(g == [] for g in gaps_of(doc).values())
    assert doc["steps"] == 301 and doc["n_tracks"] >= 2
    assert tracking["MOTA"] > 0.6


def test_missing_truncated_corrupt_chunks_and_missing_scans_are_reported(
    lab, baseline, tmp_path
):
    base_doc, base_tracking = baseline
    ds = damaged(lab, tmp_path)
    # laser1: chunk 2 (scans 100-149, 10.0-14.9 s) deleted
    (ds / "laser1" / "scans-0002.npz").unlink()
    # laser2: chunk 3 (scans 150-199) truncated to half its bytes
    p = ds / "laser2" / "scans-0003.npz"
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    # laser3: chunk 4 (scans 200-249) with 64 bytes overwritten in the middle
    p = ds / "laser3" / "scans-0004.npz"
    data = bytearray(p.read_bytes())
    data[len(data) // 2 : len(data) // 2 + 64] = bytes(range(64))
    p.write_bytes(bytes(data))
    # laser3: chunk 5 (scans 250-299) loses rows 10-14 and has NaN times in rows 15-19
    p = ds / "laser3" / "scans-0005.npz"
    z = read_npz(p, MEMBERS)
    keep = np.r_[0:10, 15:50]
    z = {k: v[keep] for k, v in z.items()}
    z["t"][10:15] = np.nan
    write_npz(p, z)

    doc = run_laser(ds, tmp_path / "run", CFG)

    g = gaps_of(doc)
    assert g["laser1"] == [{"file": "scans-0002.npz", "scans": [100, 149], "n_scans": 50,
                            "t": [10.0, 14.9], "problem": "missing file"}]  # fmt: skip
    assert [(x["file"], x["scans"], x["t"]) for x in g["laser2"]] == [
        ("scans-0003.npz", [150, 199], [15.0, 19.9])
    ]
    assert g["laser2"][0]["problem"].startswith("corrupt")
    assert [(x["file"], x["scans"], x["n_scans"], x["t"]) for x in g["laser3"]] == [
        ("scans-0004.npz", [200, 249], 50, [20.0, 24.9]),
        ("scans-0005.npz", [260, 269], 10, [26.0, 26.9]),
    ]
    assert g["laser3"][0]["problem"].startswith("corrupt")
    assert g["laser3"][1]["problem"] == "missing scans (chunk holds 40 of 50)"
    assert doc["n_gaps"] == 160
    assert [las["scans_read"] for las in doc["lasers"]] == [251, 251, 241]
    assert all(las["used"] for las in doc["lasers"])
    # the other lasers scan at the same instants: the merged timeline is unchanged
    assert doc["steps"] == base_doc["steps"] == 301
    # ... and the tracker still follows the people, also inside the damaged stretches
    tracks = pq.read_table(tmp_path / "run" / "tracks_ground.parquet").to_pandas()
    for t0, t1 in ((10.0, 14.9), (15.0, 19.9), (20.0, 24.9)):
        inside = tracks[(tracks.t >= t0 - 1e-6) & (tracks.t <= t1 + 1e-6)]
        assert inside.observed.any(), (t0, t1)
    tracking = score_laser_run(tmp_path / "run")["tracking"]
    assert tracking["MOTA"] > base_tracking["MOTA"] - 0.1
    assert tracking["MOTA"] > 0.5


def test_a_stretch_lost_by_every_laser_is_a_hole_in_the_timeline(lab, baseline, tmp_path):
    base_doc, _ = baseline
    ds = damaged(lab, tmp_path)
    for las in LASERS:
        (ds / las / "scans-0002.npz").unlink()
    doc = run_laser(ds, tmp_path / "run", CFG)
    for las in LASERS:
        assert [(x["scans"], x["t"]) for x in gaps_of(doc)[las]] == [([100, 149], [10.0, 14.9])]
    assert doc["n_gaps"] == 150
    assert doc["steps"] == base_doc["steps"] - 50
    t = pq.read_table(tmp_path / "run" / "tracks_ground.parquet").column("t").to_numpy()
    assert not ((t > 9.95) & (t < 14.95)).any()  # no step inside the hole
    assert (t > 15.0).any()  # tracking goes on after it


def test_a_laser_without_any_readable_scan_is_left_out(lab, tmp_path):
    ds = damaged(lab, tmp_path)
    for p in (ds / "laser2").glob("scans-*.npz"):
        p.write_bytes(b"not an npz")
    doc = run_laser(ds, tmp_path / "run", CFG)
    las = {x["name"]: x for x in doc["lasers"]}
    assert las["laser2"]["used"] is False and las["laser2"]["scans_read"] == 0
    assert "no readable scan" in las["laser2"]["gaps"][0]["problem"]
    assert las["laser1"]["used"] and las["laser3"]["used"]
    assert doc["n_gaps"] == 301 and doc["steps"] == 301 and doc["n_tracks"] >= 1


def test_no_readable_scan_at_all_is_one_clear_error(lab, tmp_path):
    ds = damaged(lab, tmp_path)
    for p in ds.glob("laser*/scans-*.npz"):
        p.unlink()
    with pytest.raises(VigilError, match="no laser has a single readable scan"):
        run_laser(ds, tmp_path / "run", CFG)


def test_strict_reading_names_the_bad_chunk(lab, tmp_path):
    """Without a gap list, :func:`iter_chunks` raises one clear error for a lost chunk."""
    ds = damaged(lab, tmp_path)
    (ds / "laser1" / "scans-0001.npz").write_bytes(b"PK\x03\x04 truncated")
    info = laser_infos(ds)[0]
    with pytest.raises(VigilError) as err:
        for _ in iter_chunks(info):
            pass
    assert err.value.file == str(ds / "laser1" / "scans-0001.npz")
    assert "corrupt" in err.value.problem
