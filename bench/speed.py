"""The testbed's speed benchmark in one command (``make bench-speed``): a table and a JSON file.

Usage::

    .venv/bin/python bench/speed.py [--quick] [--out bench/results/speed.json] [--keep DIR]

Measures, on shortened scenes so that it finishes in a few minutes (durations are in
the output; ``--quick`` shortens them further):

0. **truth-only generation** of the whole pets-s1 (× real time);
1. **render** frames/s of one 720×576 camera on the generator's render path (lit, soft
   shadows, sensor noise), then + JPEG, then + segmentation pass and mask PNG
   (:func:`bench.speed_generate.render_speed`, pets-s7's busiest stretch);
2. **offline generation** of a pets-s1 clip with two render processes (simulate, render,
   masks, box truth, JPEG/PNG to disk; :func:`bench.speed_generate.generation_speed`);
3. **video pipeline** frames/s on that dataset (:func:`bench.speed_video.measure`, HOG
   every 5th frame, reading the JPEGs included);
4. **laser rays/s**: generation of a short ``courtyard`` session with the numpy
   caster and with pybullet ``rayTestBatch`` (:func:`bench.speed_laser.run_generate`), and
   raw ``rayTestBatch`` throughput (:func:`bench.speed_laser.raw_raytest`);
5. **laser pipeline**: ``vigil run`` (tracking + activity modelling, truth upper bound
   included) on the numpy-caster session in a child process
   (:func:`bench.speed_laser_pipeline.measure_cli`): real-time factor, CPU and peak RSS;
   the 30-min vs 3.5-h boundedness of the peak is ``bench/speed_laser_pipeline.py`` on
   two datasets (README "Speed");
6. **end to end** frames/s for one camera, streaming: simulate + render in one process
   (or two render processes), video pipeline in another, then events and scoring
   (:func:`bench.stream.stream_end_to_end`), wall clock including start-up, with the
   stream's background warm-up (first 100 frames, ``--e2e-background``); its tracks are
   compared with an offline run of the same configuration on the dataset of 2 (same
   frames), which is timed too;
7. **scoring external results**: ``vigil score DATASET --tracks cam3=FILE --out`` on a MOT
   results file covering the dataset (:func:`score_speed`; HOTA, CLEAR, Identity for
   persons and luggage through TrackEval), in process and as the command (Python start-up
   included). ``--score-dataset`` picks the dataset (a full rendered pets-s1 has 3,001
   frames; default: the clip of 2), ``--score-tracks`` the file (default: the truth boxes
   jittered, one row per truth box); ``--score-only`` runs this part alone;
8. **export** (``vigil export``): ``mot`` (frames hard-linked, gt.txt), ``coco`` (RLE of
   every instance mask) and ``ground`` of a rendered pets-s1, and ``rosbag2`` of the
   laser session of 4 (:func:`export_speed`). Targets on the full pets-s1 (3,001
   frames): mot ≤ 10 s, coco ≤ 60 s. ``--export-dataset DIR`` measures on that dataset
   instead of the clip of 2; ``--export-only`` runs only this part.
9. **memory** of ``vigil generate`` at two session lengths each (subprocesses;
   :func:`bench.speed_memory.memory_flatness`): ``courtyard --no-render`` for 600 s and
   3600 s, rendered ``pets-s1`` for 20 s and 60 s (``--quick``: half as long); peak RSS
   of the largest process and of the whole process tree (CLI + render workers), and how
   much the long session's peak exceeds the short one's. ``--memory-only`` runs just this;
10. **end to end, four cameras** (:func:`_stream4_part`): the streaming path of 6 with
    pets-s1's four cameras (cam3, cam1, cam2, cam4) rendered by the producer and tracked
    by four pipelines in the consumer, in synchronised four-camera frame sets per second
    (budget ≥ 12.5, half of real time) and the rate the CPU times allow;
    ``--e2e4-only S`` runs just this on the first S s (``--e2e4-workers``,
    ``--e2e4-profile``);
11. **issue 14's budget lines** for both render profiles (``default`` and the opt-in
    ``fast``, :mod:`sim.render_fast`): rows 1 and 10 and the crowd rows of 1 are also
    measured with ``[fast]``; ``--budget-only`` runs only the budget lines
    (:func:`_budget_rows`: render at 5 and 30 people, with masks, four cameras end to
    end; ``--budget-frames``, ``--budget-clip``).

The 1-minute load average is recorded before and after every measurement: the
machine may be shared, and the numbers are only comparable at similar load.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

__all__ = ["main", "run_all"]

#: scene lengths: (default, --quick)
SETTINGS = {
    "render_frames": (150, 50),
    "crowd_frames": (50, 20),
    "camera_clip_s": (30.0, 12.0),
    "laser_session_s": (300.0, 120.0),
    # end-to-end variants: render processes, and ":raw" = frames sent uncompressed
    "e2e": (["1", "2"], ["1"]),
}


def _load() -> float:
    return round(os.getloadavg()[0], 2)


class _Bench:
    """Collects the table rows and the JSON parts, printing progress as it goes."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []
        self.parts: dict[str, Any] = {}

    def part(self, key: str, label: str, fn: Any, *args: Any, **kw: Any) -> Any:
        print(f"[speed] {label} …", file=sys.stderr, flush=True)
        l0, t0 = _load(), time.perf_counter()
        res = fn(*args, **kw)
        meta = {"load_start": l0, "load_end": _load(), "bench_s": time.perf_counter() - t0}
        self.parts[key] = {"result": res, **meta}
        return res, meta

    def row(self, what: str, setting: str, value: float | None, unit: str, meta: dict) -> None:
        self.rows.append(
            {
                "what": what,
                "setting": setting,
                "value": value,
                "unit": unit,
                "load": [meta["load_start"], meta["load_end"]],
            }
        )


def _offline_run(dataset: Path, out: Path, n_background: int) -> dict[str, Any]:
    """:func:`pipeline.video.run.run_video` with ``n_background`` (other defaults); its
    timing.json."""
    import dataclasses

    from pipeline.video.run import VideoPipelineConfig, run_video

    run_video(dataset, out, dataclasses.replace(VideoPipelineConfig(), n_background=n_background))
    return json.loads((out / "timing.json").read_text())


def _same_tracks(a: Path, b: Path) -> dict[str, Any]:
    """Do two run directories hold the same tracks? (MOT boxes and ground tracks)"""
    import numpy as np
    import pyarrow.parquet as pq

    ga, gb = (pq.read_table(d / "tracks_ground.parquet").to_pandas() for d in (a, b))
    same_mot = all(
        (a / c / "tracks.txt").read_text() == (b / c / "tracks.txt").read_text()
        for c in (p.name for p in a.iterdir() if (p / "tracks.txt").is_file())
    )
    out: dict[str, Any] = {"mot_identical": same_mot, "ground_identical": ga.equals(gb)}
    if not out["ground_identical"] and len(ga) == len(gb):
        out["ground_max_abs_diff_m"] = float(
            np.abs(ga[["x", "y"]].to_numpy() - gb[["x", "y"]].to_numpy()).max()
        )
    out["rows"] = [len(ga), len(gb)]
    return out


def _top(prof: Path, n: int = 15) -> list[dict[str, Any]]:
    """The ``n`` functions with the most own time in a cProfile file."""
    import pstats

    st = pstats.Stats(str(prof))
    rows = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:n]  # type: ignore[attr-defined]
    total = sum(v[2] for v in st.stats.values()) or 1.0  # type: ignore[attr-defined]
    return [
        {
            "function": f"{Path(f).name}:{line}({name})",
            "calls": nc,
            "tottime_s": tt,
            "share": tt / total,
            "cumtime_s": ct,
        }
        for (f, line, name), (_, nc, tt, ct, _) in rows
    ]


def _truth_tracker(dataset: Path, camera: str, out: Path, seed: int = 0) -> Path:
    """A MOT results file from the visible truth boxes of ``camera`` (every box, jittered
    by σ = 2 px, seeded): as many rows as the truth, for timing the scorer."""
    import numpy as np

    from bench.truth import truth_objects

    t = truth_objects(dataset, camera)
    if np.isnan(t.box).any():
        raise SystemExit(
            f"{dataset}: no truth boxes (generated with --no-render); give a rendered dataset"
        )
    rng = np.random.default_rng(seed)
    box = t.box + rng.normal(0.0, 2.0, t.box.shape)
    box[:, 2:] = np.maximum(box[:, 2:], 1.0)
    lines = [
        f"{f + 1},{i},{b[0]:.3f},{b[1]:.3f},{b[2]:.3f},{b[3]:.3f},1,-1,-1,-1\n"
        for f, i, b in zip(t.frame.tolist(), t.id.tolist(), box.tolist(), strict=True)
    ]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("".join(lines))
    return out


def score_speed(dataset: Path, tracks: Path | None, work: Path) -> dict[str, Any]:
    """Time scoring a MOT results file against ``dataset``'s first camera: in process
    (:func:`bench.score.score_results`, imports excluded) and as ``vigil score DATASET
    --tracks CAM=FILE --out`` (a fresh interpreter: start-up and imports included)."""
    import subprocess

    from bench.score import ResultFiles, score_results
    from sim.dataset import read_manifest

    cam = next(s for s in read_manifest(dataset)["sensors"] if s.get("type") == "camera")
    tracks = tracks or _truth_tracker(dataset, cam["name"], work / "tracks.txt")
    rows = sum(1 for line in tracks.read_text().splitlines() if line.strip())
    score_results(dataset, ResultFiles({cam["name"]: tracks}))  # warm imports and caches
    t0, c0 = time.perf_counter(), time.process_time()
    doc = score_results(dataset, ResultFiles({cam["name"]: tracks}))
    in_process, in_process_cpu = time.perf_counter() - t0, time.process_time() - c0
    out = work / "scores.json"
    cmd = [sys.executable, "-c", "from bench.cli import main; main()", "score", str(dataset),
           "--tracks", f"{cam['name']}={tracks}", "--out", str(out)]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    command, r1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    command_cpu = (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime)
    image = doc["tracking"]["image"]
    return {
        "dataset": str(dataset),
        "camera": cam["name"],
        "frames": int(cam.get("frames", 0)),
        "tracks": str(tracks),
        "rows": rows,
        "in_process_s": in_process,
        "in_process_cpu_s": in_process_cpu,
        "command_s": command,
        "command_cpu_s": command_cpu,
        "person": {k: image.get(k) for k in ("MOTA", "IDF1", "HOTA")},
    }


def _score_part(b: _Bench, dataset: Path, tracks: Path | None, work: Path) -> None:
    """The scoring rows (:func:`score_speed`)."""
    sc, m = b.part("score", "scoring external results", score_speed, dataset, tracks, work)
    setting = f"{Path(sc['dataset']).name}, {sc['frames']} frames, {sc['rows']} MOT rows"
    b.row("score external MOT results (in process)", setting, sc["in_process_s"], "s", m)
    b.row("  CPU", "", sc["in_process_cpu_s"], "s", m)
    b.row("`vigil score DATASET --tracks … --out` (command)", setting, sc["command_s"], "s", m)
    b.row("  CPU (start-up and imports included); target ≤ 5 s", "", sc["command_cpu_s"], "s", m)


#: export targets on the full pets-s1 (3,001 frames), s
EXPORT_TARGETS_S = {"mot": 10.0, "coco": 60.0}


def export_speed(dataset: Path, fmt: str, work: Path) -> dict[str, Any]:
    """Wall time of ``vigil export dataset --format fmt`` (:func:`bench.export.export_dataset`)
    into a fresh directory under ``work``; frames, rows and the frame placement mode."""
    from bench.export import export_dataset

    out = work / f"export-{fmt}"
    shutil.rmtree(out, ignore_errors=True)
    t0, c0 = time.perf_counter(), time.process_time()
    doc = export_dataset(dataset, fmt, out)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sensors = json.loads((dataset / "manifest.json").read_text()).get("sensors", [])
    frames = sum(int(c.get("frames", 0)) for c in sensors)
    return {
        "format": fmt,
        "dataset": str(dataset),
        "wall_s": wall,
        "cpu_s": cpu,
        "frames": frames,
        "frames_per_s": frames / wall if frames and fmt in ("mot", "coco") else None,
        "target_s": EXPORT_TARGETS_S.get(fmt),
        "export": doc,
    }


def _export_rows(b: _Bench, dataset: Path, work: Path, laser: Path | None) -> None:
    """The ``export`` section: mot, coco, ground of ``dataset``; rosbag2 of ``laser``."""
    for fmt in ("mot", "coco", "ground"):
        e, m = b.part(f"export_{fmt}", f"export {fmt}", export_speed, dataset, fmt, work)
        extra = f", frames as {e['export']['frames']['mode']}" if fmt != "ground" else ""
        target = f"; target ≤ {e['target_s']:.0f} s on 3,001 frames" if e["target_s"] else ""
        setting = f"{dataset.name}, {e['frames']} frames{extra}{target}"
        b.row(f"vigil export --format {fmt}", setting, e["wall_s"], "s", m)
        b.row("  CPU time (this process)", "", e["cpu_s"], "s", m)
    if laser is not None:
        e, m = b.part("export_rosbag2", "export rosbag2", export_speed, laser, "rosbag2", work)
        n = sum(t["messages"] for t in e["export"]["topics"].values())
        b.row("vigil export --format rosbag2", f"{laser.name}, {n} messages", e["wall_s"], "s", m)


def _generation_parts(b: _Bench, cfg: dict[str, Any], ds: Path) -> None:
    """Truth-only generation, rendering, and offline generation of pets-s1 into ``ds``
    (its first ``camera_clip_s`` s)."""
    from bench import speed_generate

    t, m = b.part("truth_only", "truth-only generation", speed_generate.truth_only_speed)
    b.row(
        "truth-only generation (--no-render)",
        f"pets-s1, all {t['duration_s']:.0f} s",
        t["x_real_time"],
        "× real time",
        m,
    )
    r, m = b.part("render", "render", speed_generate.render_speed, cfg["render_frames"])
    setting = (
        f"{r['scenario']} from {r['start_s']:.0f} s, {r['frames']} frames, "
        f"{r['resolution'][0]}×{r['resolution'][1]}, {r['people_in_view']:.1f} people"
    )
    b.row("render: lit + shadows + noise", setting, r["render_lit_noise_fps"], "frames/s", m)
    b.row("  CPU per frame", "", r["cpu_ms_per_frame"]["mask0_jpeg0"], "ms", m)
    b.row("render + JPEG", setting, r["render_plus_jpeg_fps"], "frames/s", m)
    b.row(
        "render + JPEG + segmentation + mask PNG",
        setting,
        r["render_jpeg_masks_fps"],
        "frames/s",
        m,
    )

    _crowd_rows(b, cfg)
    _crowd_rows(b, cfg, "fast")

    clip = cfg["camera_clip_s"]
    g, m = b.part(
        "generate", "offline generation", speed_generate.generation_speed, "pets-s1", clip, 2, ds
    )
    b.row(
        "offline generation to disk (2 render processes)",
        f"pets-s1 first {clip:.0f} s, {g['frames']} frames",
        g["frames_per_s"],
        "frames/s",
        m,
    )


def _crowd_rows(b: _Bench, cfg: dict[str, Any], profile: str = "default") -> None:
    """Budget lines 1–2 of issue 14 (:mod:`bench.speed_look`): cam3 with about 28 people
    in view, the varied look and the plain one, with and without exact masks, in render
    profile ``profile`` (:mod:`sim.render_fast`; rows say ``[fast]`` for it)."""
    from bench import speed_look

    tag = "" if profile == "default" else f" [{profile}]"
    key = "" if profile == "default" else f"_{profile}"
    for look in ("varied", "plain"):
        r, _m = b.part(
            f"crowd_{look}{key}", f"crowd render ({look}){tag}", speed_look.measure, 160,
            cfg["crowd_frames"], look, profile=profile,
        )  # fmt: skip
        setting = f"{r['scenario']}, {r['people_in_view']:.1f} people in view, {r['frames']} frames"
        for mode, what in (
            ("render", "crowd render"),
            ("render_masks", "crowd render + masks + box truth"),
        ):
            meta = {"load_start": r[mode]["load_before"], "load_end": r[mode]["load_after"]}
            b.row(f"{what} ({look}){tag}", setting, r[mode]["frames_per_s"], "frames/s", meta)
            b.row("  CPU per frame", "", r[mode]["cpu_ms_per_frame"], "ms", meta)


def _budget_rows(b: _Bench, work: Path, frames: int, clip: float, bg: int) -> None:
    """Issue 14's three budget lines, for both render profiles (``--budget-only``):

    1. render 720×576, ≥ 25 frames/s per camera in one process: pets-s7's busiest
       stretch (about 5 people) and the 30-person crowd (:func:`_crowd_rows`);
    2. generation with exact masks, ≥ 20 camera-frames/s per process: the same with the
       segmentation (id) pass, the mask PNG (and, for the crowd, the box truth);
    3. end to end, streaming, four cameras, ≥ 12.5 frames/s (:func:`_stream4_part`).

    Every row carries the 1-minute load average before and after, and a CPU-ms row
    (robust under load)."""
    from bench import speed_generate

    for profile in ("default", "fast"):
        tag = "" if profile == "default" else f" [{profile}]"
        r, _m = b.part(
            f"render_5p_{profile}", f"render, 5 people{tag}", speed_generate.render_speed,
            frames, profile=profile,
        )  # fmt: skip
        setting = f"{r['scenario']} from {r['start_s']:.0f} s, {r['people_in_view']:.1f} people"
        for key, fps, what in (
            ("mask0_jpeg0", "render_lit_noise_fps", "budget 1 (≥ 25): render"),
            ("mask1_jpeg1", "render_jpeg_masks_fps", "budget 2 (≥ 20): render + JPEG + masks"),
        ):
            lo = r["load"][key]
            meta = {"load_start": lo[0], "load_end": lo[1]}
            b.row(f"{what}{tag}", setting, r[fps], "frames/s", meta)
            b.row("  CPU per frame", "", r["cpu_ms_per_frame"][key], "ms", meta)
        _crowd_rows(b, {"crowd_frames": frames}, profile)
    for profile in ("default", "fast"):
        _stream4_part(b, work, clip, bg, 1, profile)


def _video_part(b: _Bench, ds: Path, work: Path) -> None:
    """The offline video pipeline on dataset ``ds`` (HOG every 5th frame)."""
    from bench import speed_video

    v, m = b.part(
        "video_pipeline", "video pipeline", speed_video.measure, ds, None, [5], work / "video"
    )
    vr = v["runs"][0]
    b.row(
        "video pipeline on the dataset (offline)",
        f"pets-s1 {vr['frames']} frames, HOG every 5th",
        vr["frames_per_s"],
        "frames/s",
        m,
    )


def _laser_parts(b: _Bench, cfg: dict[str, Any], work: Path) -> None:
    """Laser generation with both casters, raw rayTestBatch, and the laser pipeline on
    the courtyard session of ``laser_session_s`` s."""
    from bench import speed_laser, speed_laser_pipeline

    session = cfg["laser_session_s"]
    for caster in ("analytic", "pybullet"):
        lz, m = b.part(
            f"laser_{caster}",
            f"laser generation ({caster})",
            speed_laser.run_generate,
            "courtyard",
            session,
            caster,
            work / f"courtyard-{caster}",
        )
        name = "numpy caster (sim/laser_cast.py)" if caster == "analytic" else "pybullet caster"
        b.row(
            f"laser rays/s, {name}",
            f"courtyard {session:.0f} s, casting time only",
            lz["rays_per_s"] / 1e6,
            "M rays/s",
            m,
        )
        b.row(
            f"laser generation, {name}",
            f"courtyard {session:.0f} s, whole run",
            lz["x_real_time"],
            "× real time",
            m,
        )
    raw, m = b.part(
        "raytest_raw", "raw rayTestBatch", speed_laser.raw_raytest, "courtyard", session
    )
    for threads in (1, 2):
        b.row(
            f"raw rayTestBatch, numThreads={threads}",
            f"courtyard, {raw['people']:.0f} people, 16,383 rays a call",
            raw[f"rays_per_s_16383_threads{threads}"] / 1e6,
            "M rays/s",
            m,
        )

    lp, m = b.part(
        "laser_pipeline",
        "laser pipeline",
        speed_laser_pipeline.measure_cli,
        work / "courtyard-analytic",
        work / "laser-run",
    )
    b.row(
        "laser pipeline (vigil run: tracking + activity)",
        f"courtyard {lp['session_s']:.0f} s, {lp['wall_s']:.1f} s wall, {lp['cpu_s']:.1f} s CPU",
        lp["x_real_time"],
        "× real time",
        m,
    )
    b.row(
        "laser pipeline peak RSS (largest process)",
        f"courtyard {lp['session_s']:.0f} s; process tree {lp['peak_tree_rss_mb']:.0f} MB",
        lp["peak_rss_mb"],
        "MB",
        m,
    )


def _stream_part(
    b: _Bench,
    variant: str,
    work: Path,
    clip: float,
    bg: int,
    offline_run: Path,
    profile: bool,
) -> None:
    """One end-to-end streaming run, ``variant`` = ``"<render workers>[:<encoding>]"``,
    on pets-s1's first ``clip`` s with ``bg`` warm-up frames; compared with the tracks of
    ``offline_run``."""
    from bench.stream import stream_end_to_end

    w_s, _, enc = variant.partition(":")
    w, enc = int(w_s), enc or "jpeg"
    key = f"e2e-w{w}-{enc}"
    e, m = b.part(
        key.replace("-", "_"),
        f"end to end, {w} render process(es), {enc} frames",
        stream_end_to_end,
        "pets-s1",
        work / key,
        duration=clip,
        render_workers=w,
        encoding=enc,
        background_frames=bg,
        profile_dir=work / f"{key}-profile" if profile else None,
    )
    if profile:
        e["profile_top"] = {
            k: _top(work / f"{key}-profile" / f"{k}.prof") for k in ("producer", "consumer")
        }
    e["same_tracks_as_offline"] = _same_tracks(offline_run, Path(e["run_dir"]))
    b.row(
        f"end to end, streaming ({enc}): sim + render ({w} process{'es' if w > 1 else ''}) "
        "→ video pipeline → events → score",
        f"pets-s1 first {clip:.0f} s, {e['frames']} frames, wall clock incl. "
        f"{e['startup_s']:.1f} s start-up",
        e["frames_per_s"],
        "frames/s",
        m,
    )
    b.row("  same, first to last frame received", "", e["stream_frames_per_s"], "frames/s", m)
    cpu = e["cpu_ms_per_frame"]
    b.row(
        "  CPU per frame: producer (sim + render + JPEG + box truth)",
        f"{w} render process{'es' if w > 1 else ''}",
        cpu["producer"],
        "ms",
        m,
    )
    b.row(
        "  CPU per frame: consumer (decode + video pipeline + events)",
        "",
        cpu["consumer"],
        "ms",
        m,
    )
    bound = e["cpu_bound_frames_per_s"]["one_core_each" if w == 1 else "all_cores"]
    b.row(
        "  frames/s the CPU times allow once running",
        "each side on its own core" if w == 1 else "work spread over all cores",
        bound,
        "frames/s",
        m,
    )


#: the PETS concourse's four cameras, in the spec's order (cam3 first)
FOUR_CAMERAS = ["cam3", "cam1", "cam2", "cam4"]


def _stream4_part(
    b: _Bench, work: Path, clip: float, bg: int, workers: int, profile: str = "default"
) -> None:
    """Part 10: end to end, streaming, the four PETS cameras (budget: ≥ 12.5 frames/s,
    i.e. synchronised four-camera frame sets per second, half of real time). One
    producer (simulation; rendering in ``workers`` processes, 1 = in the producer, with
    render profile ``profile``), one consumer tracking the four cameras; events from
    cam3."""
    from bench.stream import stream_end_to_end

    tag = "" if profile == "default" else f" [{profile}]"
    key = f"e2e4-w{workers}" + ("" if profile == "default" else f"-{profile}")
    e, m = b.part(
        key.replace("-", "_"),
        f"end to end, four cameras, {workers} render process(es){tag}",
        stream_end_to_end,
        "pets-s1",
        work / key,
        duration=clip,
        render_workers=workers,
        background_frames=bg,
        cameras=FOUR_CAMERAS,
        render_profile=profile,
    )
    plural = "es" if workers > 1 else ""
    b.row(
        f"end to end, streaming, four cameras: sim + render ({workers} process{plural}) "
        f"→ 4 × video pipeline → events → score{tag}",
        f"pets-s1 first {clip:.0f} s, {e['ticks']} × 4 frames, wall clock incl. "
        f"{e['startup_s']:.1f} s start-up",
        e["ticks_per_s"],
        "frames/s (4-camera sets)",
        m,
    )
    cpu = e["cpu_ms_per_frame"]
    b.row("  CPU per camera frame: producer", "", cpu["producer"], "ms", m)
    b.row("  CPU per camera frame: consumer", "", cpu["consumer"], "ms", m)
    bound = e["cpu_bound_frames_per_s"]
    for k, label in (("one_core_each", "each side on its own core"),
                     ("all_cores", "work spread over all cores")):  # fmt: skip
        b.row("  4-camera sets/s the CPU times allow", label, bound[k] / 4, "frames/s", m)


def run_all(
    quick: bool,
    work: Path,
    profile: bool = False,
    e2e: list[str] | None = None,
    e2e_background: int | None = None,
    score_dataset: Path | None = None,
    score_tracks: Path | None = None,
    export_dataset: Path | None = None,
) -> dict[str, Any]:
    """Run every measurement (module docstring) with scratch data under ``work``; with
    ``profile`` the end-to-end runs are profiled (cProfile, both processes)."""
    from bench.stream import STREAM_BACKGROUND_FRAMES

    q = 1 if quick else 0
    cfg = {k: v[q] for k, v in SETTINGS.items()}
    if e2e:
        cfg["e2e"] = e2e
    b = _Bench()

    clip = cfg["camera_clip_s"]
    ds = work / "pets-s1"
    _generation_parts(b, cfg, ds)
    _video_part(b, ds, work)

    _laser_parts(b, cfg, work)

    _score_part(b, score_dataset or ds, score_tracks, work / "score")
    _export_rows(b, export_dataset or ds, work, work / "courtyard-analytic")

    # the offline run the streamed tracks must equal: same frames, same configuration
    bg = e2e_background or STREAM_BACKGROUND_FRAMES
    offline_run = work / f"offline-bg{bg}"
    ref, m = b.part(
        "video_pipeline_stream_config",
        "video pipeline with the stream's warm-up",
        _offline_run,
        ds,
        offline_run,
        bg,
    )
    b.row(
        "video pipeline on the dataset, the stream's configuration",
        f"background from the first {bg} frames",
        ref["frames_per_s"],
        "frames/s",
        m,
    )
    for variant in cfg["e2e"]:
        _stream_part(b, variant, work, clip, bg, offline_run, profile)
    _stream4_part(b, work, clip, bg, 1)
    _stream4_part(b, work, clip, bg, 1, "fast")
    _memory_rows(b, work, quick)
    return _report(b, cfg, quick)


def _memory_rows(b: _Bench, work: Path, quick: bool) -> None:
    """Part 9: peak memory of generation at two durations per scene (module docstring)."""
    from bench import speed_memory

    mem, m = b.part("memory", "memory of generation", speed_memory.memory_flatness, work, quick)
    for scenario, res in mem.items():
        for run in res["runs"]:
            flags = "" if run["render"] else " --no-render"
            load = {"load_start": run["load"][0], "load_end": run["load"][1]}
            b.row(
                f"peak RSS, generate {scenario}{flags}",
                f"{run['duration_s']:.0f} s; largest process {run['peak_rss_mb']:.0f} MB",
                run["peak_tree_rss_mb"],
                "MB (process tree)",
                load,
            )
        b.row(
            f"  {scenario}: long session's peak over the short one's",
            f"largest process {100 * res['growth_peak_rss']:+.1f} %",
            100 * res["growth_peak_tree_rss"],
            "% (process tree)",
            m,
        )


def _report(b: _Bench, cfg: dict[str, Any], quick: bool) -> dict[str, Any]:
    """The JSON document of a run: settings, machine, table rows and every part."""
    return {
        "settings": cfg,
        "quick": quick,
        "machine": {
            "cpu_count": os.cpu_count(),
            "platform": platform.platform(),
            "python": platform.python_version(),
            "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS"),
        },
        "rows": b.rows,
        "parts": b.parts,
    }


def _print_table(report: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(
        title=f"vigil speed ({report['machine']['cpu_count']} cores; load = 1-min average "
        "before → after)"
    )
    for col, kw in (
        ("measurement", {}),
        ("setting", {}),
        ("result", {"justify": "right"}),
        ("unit", {}),
        ("load", {"justify": "right"}),
    ):
        t.add_column(col, **kw)
    for r in report["rows"]:
        v = r["value"]
        val = "—" if v is None else (f"{v:.3f}" if v < 1 else f"{v:.1f}")
        t.add_row(
            r["what"], r["setting"], val, r["unit"], f"{r['load'][0]:.1f} → {r['load'][1]:.1f}"
        )
    Console(width=None if sys.stdout.isatty() else 170).print(t)
    for key, part in report["parts"].items():
        same = part["result"].get("same_tracks_as_offline") if key.startswith("e2e") else None
        if same is not None:
            print(
                f"{key}: streamed tracks identical to the offline run: "
                f"MOT {same['mot_identical']}, ground {same['ground_identical']}"
            )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorter scenes (a third of the time)")
    ap.add_argument("--out", type=Path, default=Path("bench/results/speed.json"))
    ap.add_argument("--keep", type=Path, help="keep the scratch datasets and runs here")
    ap.add_argument(
        "--profile", action="store_true", help="profile the end-to-end runs (JSON: profile_top)"
    )
    ap.add_argument(
        "--e2e-background",
        type=int,
        metavar="N",
        help="background warm-up of the end-to-end runs, frames (default 100, "
        "bench.stream.STREAM_BACKGROUND_FRAMES; 500 = the offline default)",
    )
    ap.add_argument(
        "--e2e",
        nargs="+",
        metavar="WORKERS[:raw]",
        help="end-to-end variants (default: 1 2; --quick: 1): render processes, ':raw' sends "
        "frames uncompressed instead of as the dataset's JPEG",
    )
    ap.add_argument("--score-dataset", type=Path, help="dataset for the scoring part")
    ap.add_argument("--score-tracks", type=Path, help="MOT results file for the scoring part")
    ap.add_argument("--score-only", action="store_true", help="run the scoring part alone")
    ap.add_argument(
        "--export-dataset",
        type=Path,
        metavar="DIR",
        help="rendered dataset for the export rows (e.g. a full pets-s1; default: the clip)",
    )
    ap.add_argument("--export-only", action="store_true", help="only the export rows")
    ap.add_argument(
        "--memory-only", action="store_true", help="only part 9, the memory of generation"
    )
    ap.add_argument(
        "--e2e4-only",
        type=float,
        metavar="S",
        help="only part 10: end to end, streaming, four cameras, on pets-s1's first S s",
    )
    ap.add_argument(
        "--e2e4-workers", type=int, default=1, help="render processes of part 10 (default 1)"
    )
    ap.add_argument(
        "--e2e4-profile",
        choices=["default", "fast"],
        default="default",
        help="render profile of part 10 with --e2e4-only (default: default)",
    )
    ap.add_argument(
        "--budget-only",
        action="store_true",
        help="only issue 14's three budget lines, both render profiles (render at 5 and 30 "
        "people, with masks, four cameras end to end on pets-s1's first --budget-clip s)",
    )
    ap.add_argument("--budget-frames", type=int, default=50, help="frames per render row")
    ap.add_argument("--budget-clip", type=float, default=12.0, help="seconds of the e2e rows")
    args = ap.parse_args(argv)
    if args.score_only and args.score_dataset is None:
        ap.error("--score-only needs --score-dataset")
    if args.export_only and args.export_dataset is None:
        ap.error("--export-only needs --export-dataset DIR")
    work = args.keep or Path(tempfile.mkdtemp(prefix="vigil-speed-"))
    work.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    try:
        if args.e2e4_only:
            from bench.stream import STREAM_BACKGROUND_FRAMES

            b = _Bench()
            bg = args.e2e_background or STREAM_BACKGROUND_FRAMES
            _stream4_part(b, work, args.e2e4_only, bg, args.e2e4_workers, args.e2e4_profile)
            cfg4 = {"e2e4_s": args.e2e4_only, "workers": args.e2e4_workers,
                    "render_profile": args.e2e4_profile}  # fmt: skip
            report = _report(b, cfg4, False)
        elif args.budget_only:
            from bench.stream import STREAM_BACKGROUND_FRAMES

            b = _Bench()
            bg = args.e2e_background or STREAM_BACKGROUND_FRAMES
            _budget_rows(b, work, args.budget_frames, args.budget_clip, bg)
            cfgb = {"budget_frames": args.budget_frames, "budget_clip_s": args.budget_clip}
            report = _report(b, cfgb, False)
        elif args.memory_only or args.score_only or args.export_only:
            b = _Bench()
            if args.score_only:
                _score_part(b, args.score_dataset, args.score_tracks, work / "score")
            if args.export_only:
                _export_rows(b, args.export_dataset, work, None)
            if args.memory_only:
                _memory_rows(b, work, args.quick)
            cfg = {
                "score_dataset": str(args.score_dataset),
                "export_dataset": str(args.export_dataset),
            }
            report = _report(b, cfg, args.quick)
        else:
            report = run_all(
                args.quick, work, args.profile, args.e2e, args.e2e_background,
                score_dataset=args.score_dataset, score_tracks=args.score_tracks,
                export_dataset=args.export_dataset,
            )  # fmt: skip
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)
    report["started"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t0))
    report["total_s"] = time.time() - t0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2, default=str) + "\n")
    _print_table(report)
    print(f"total {report['total_s']:.0f} s; JSON: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
