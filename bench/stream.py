"""Streaming end to end on one camera: simulate + render → video pipeline → events → score.

Nothing goes through the disk but the truth. Two sides, in separate processes so that
they use both cores:

* **producer** (the calling process): :func:`sim.generate.generate` with a
  :class:`~sim.camera_job.FrameSink` — it simulates the scenario, renders every
  camera frame on the generator's real render path (lighting, soft shadows, sensor
  noise; no segmentation pass unless ``truth_masks``), JPEG-encodes it exactly as the
  dataset would store it (or sends it raw) and puts it on a bounded queue. It writes
  only the truth (trajectories, events, objects, calibration and box truth from the
  projection) into ``OUT/truth-dataset``. With ``render_workers=2`` the frames render
  in two spawned processes (the generator's :class:`~sim.camera_job.CameraPool`) and
  this process only simulates.
* **consumer** (a spawned process): :class:`pipeline.video.stream.StreamingVideoRun`
  — the video pipeline's own per-frame objects, fed frame by frame; at the end of the
  stream the combination, ground plane and event layer; it writes ``OUT/run``.

Then :func:`bench.score.score_run` scores ``OUT/run`` against the truth dataset.
Frames/s is wall clock over everything from the call to the scores: process start-up
and imports, the renderer's set-up (static scene with shadows), the background
warm-up (see :mod:`pipeline.video.stream`: tracking starts ``n_background`` frames in
and catches up; here 100 frames by default, :data:`STREAM_BACKGROUND_FRAMES`), the
tail after the last frame, events and scoring.

Threads: one llvmpipe raster thread (``LP_NUM_THREADS=1``) and one OpenCV thread
per process, so the two sides do not fight over the two cores.

Box truth without masks is the projection's (see :func:`sim.camera_job.box_truth`):
occlusion by props is seen, occlusion between people is not, so people hidden
behind others count as truth objects (slightly lower MOTA than against exact masks).
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing as mp
import os
import queue as queue_mod
import shutil
import threading
import time
from pathlib import Path
from typing import Any

__all__ = ["STREAM_BACKGROUND_FRAMES", "stream_end_to_end"]

#: the streaming run's background warm-up, frames: the model is learned from the first
#: 100 frames (4 s at 25 fps; the config's 50 samples are every other frame), and
#: tracking starts when frame 99 has arrived, instead of after the 500 frames (20 s)
#: that the offline default spreads its samples over. On the first 30 s of pets-s1 the
#: offline tracks score the same with either (ground MOTA 0.83 / 0.82, image 0.72).
STREAM_BACKGROUND_FRAMES = 100


def _consume(
    frames: Any,
    results: Any,
    cam: dict[str, Any],
    calib: dict[str, Any],
    n_frames: int,
    config: Any,
    run_dir: str,
    dataset: str,
    manifest: dict[str, Any],
    threads: int,
    profile: str | None = None,
) -> None:
    """Consumer process: frames from ``frames`` until None, then the run directory."""
    prof = _profiler(profile)
    ended = False
    try:
        import cv2

        cv2.setNumThreads(threads)
        from pipeline.video.stream import StreamingVideoRun

        run = StreamingVideoRun(cam, calib, n_frames, config)
        results.put(("ready", time.time()))
        pending: dict[int, Any] = {}
        nxt = 0
        first: float | None = None
        clock = time.perf_counter
        while True:
            t0 = clock()
            item = frames.get()
            run.timer.add("wait", clock() - t0)
            if item is None:
                ended = True
                break
            if first is None:
                first = time.time()
            _, f, payload = item
            pending[f] = payload
            while nxt in pending:  # render workers may finish frames out of order
                run.push(nxt, pending.pop(nxt))
                nxt += 1
        for f in sorted(pending):
            run.push(f, pending.pop(f))
        t_end_stream = time.time()
        doc = run.finish(run_dir, dataset, manifest)
        if prof is not None:
            prof.disable()
            prof.dump_stats(profile)
        results.put(
            (
                "done",
                {
                    "first_frame_at": first,
                    "stream_end_at": t_end_stream,
                    "tracking_started_at_frame": doc.get("tracking_started_at_frame"),
                    "background_delay_frames": doc.get("background_delay_frames"),
                    "cpu_s": time.process_time(),
                },
            )
        )
    except BaseException as exc:  # report, and keep taking frames so the producer can finish
        results.put(("error", f"{type(exc).__name__}: {exc}"))
        if not ended:
            with contextlib.suppress(queue_mod.Empty):
                while frames.get(timeout=60.0) is not None:
                    pass
        raise


def _profiler(path: str | None) -> Any:
    if path is None:
        return None
    import cProfile

    prof = cProfile.Profile(time.process_time)  # CPU time: the machine may be shared
    prof.enable()
    return prof


def _watch(consumer: Any, stop: Any) -> None:
    """Set ``stop`` when the consumer process ends (or when asked to stop)."""
    while not stop.is_set() and consumer.is_alive():
        stop.wait(0.5)
    stop.set()


def _cpu_s() -> float:
    """CPU s of this process and of its waited-for children (the render workers)."""
    import resource

    me, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def stream_end_to_end(
    scenario: str,
    out: str | Path,
    seed: int = 0,
    duration: float | None = None,
    render_workers: int = 1,
    encoding: str = "jpeg",
    truth_masks: bool = False,
    config: Any = None,
    background_frames: int | None = STREAM_BACKGROUND_FRAMES,
    consumer_threads: int = 1,
    queue_frames: int = 256,
    profile_dir: str | Path | None = None,
) -> dict[str, Any]:
    """Run the streaming end-to-end path once (module docstring) and time it.

    Args:
        scenario: registered name or spec file (one camera is used: the first).
        out: directory for ``truth-dataset/`` and ``run/`` (replaced if present).
        seed, duration: the scenario's seed and length (s; None = the spec's).
        render_workers: render processes (1 = render in this process).
        encoding: "jpeg" (the dataset's bytes; same tracks as offline) or "raw".
        truth_masks: also render the segmentation pass for exact box truth (slower).
        config: :class:`~pipeline.video.run.VideoPipelineConfig` (None = defaults).
        background_frames: replaces the config's ``n_background`` (the warm-up, see
            :data:`STREAM_BACKGROUND_FRAMES`); None keeps the config's (500 by default:
            then the tracks are those of the default offline run, 20 s later).
        consumer_threads: OpenCV threads of the consumer.
        queue_frames: frames the queue holds before the producer waits.
        profile_dir: write cProfile statistics (CPU time) of the producer (this process)
            and the consumer here (``producer.prof``, ``consumer.prof``; ``python -m pstats``).

    Returns:
        Timing and score summary: ``frames``, ``wall_s``, ``frames_per_s`` (wall clock,
        everything included), ``stream_frames_per_s`` (first to last frame received),
        ``startup_s``, ``tail_s`` (last frame to scores), producer and consumer stage
        times, load averages, and the scores' events / tracking summary.
    """
    import cv2

    from bench.score import score_run
    from pipeline.video.run import VideoPipelineConfig
    from scenarios.registry import resolve
    from sim.camera import PinholeCamera
    from sim.camera_job import FrameSink, frame_count
    from sim.generate import generate

    t_call = time.time()
    load0 = os.getloadavg()
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    dataset, run_dir = out / "truth-dataset", out / "run"
    spec, source = resolve(scenario)
    if not spec.sensors.cameras:
        raise ValueError(f"{scenario} has no camera")
    spec = spec.model_copy(
        update={"sensors": spec.sensors.model_copy(update={"cameras": spec.sensors.cameras[:1]})}
    )
    cam = PinholeCamera.from_spec(spec.sensors.cameras[0])
    d = float(duration if duration is not None else spec.duration)
    n_ticks = int(d * spec.tick_hz + 1e-9) + 1
    n_frames = frame_count(n_ticks, spec.tick_hz, cam.fps)
    cam_entry = {"name": cam.name, "type": "camera", "width": cam.width, "height": cam.height,
                 "fps": cam.fps, "frames": n_frames}  # fmt: skip
    cfg = config or VideoPipelineConfig()
    if background_frames is not None:
        cfg = dataclasses.replace(cfg, n_background=int(background_frames))

    profs = {}
    if profile_dir is not None:
        Path(profile_dir).mkdir(parents=True, exist_ok=True)
        profs = {k: str(Path(profile_dir) / f"{k}.prof") for k in ("producer", "consumer")}
    ctx = mp.get_context("spawn")
    frames_q = ctx.Queue(maxsize=queue_frames)
    results_q = ctx.Queue()
    consumer = ctx.Process(
        target=_consume,
        args=(frames_q, results_q, cam_entry, cam.to_dict(), n_frames, cfg, str(run_dir),
              str(dataset), {"scenario": spec.name, "seed": seed}, consumer_threads,
              profs.get("consumer")),
        daemon=True,
    )  # fmt: skip
    consumer.start()
    threads0 = cv2.getNumThreads()
    cv2.setNumThreads(1)
    stop = ctx.Event()
    sink = FrameSink(frames_q, encoding=encoding, masks=truth_masks, stop=stop)
    watchdog = threading.Thread(target=_watch, args=(consumer, stop), daemon=True)
    watchdog.start()
    prof = _profiler(profs.get("producer"))
    cpu0 = _cpu_s()
    try:
        _, summary = generate(
            spec,
            dataset,
            seed=seed,
            duration=d,
            render=True,
            workers=render_workers,
            lasers=False,
            frame_sink=sink,
            spec_source=str(source),
        )
        t_produced = time.time()
        producer_cpu = _cpu_s() - cpu0
        if prof is not None:
            prof.disable()
            prof.dump_stats(profs["producer"])
        frames_q.put(None)
        status: dict[str, Any] = {}
        while not status:
            try:
                kind, payload = results_q.get(timeout=5.0)
            except queue_mod.Empty:
                if not consumer.is_alive():
                    raise RuntimeError("the consumer process died") from None
                continue
            if kind == "error":
                raise RuntimeError(f"consumer failed: {payload}")
            if kind == "done":
                status = payload
        consumer.join(timeout=60)
        t_run = time.time()
        scores = score_run(run_dir)
    finally:
        stop.set()
        cv2.setNumThreads(threads0)
        if consumer.is_alive():
            consumer.terminate()
            consumer.join()
        frames_q.cancel_join_thread()  # nobody reads what may still be queued: exit anyway
    t_done = time.time()
    import json

    timing = json.loads((run_dir / "timing.json").read_text())
    n = int(timing["frames"])
    wall = t_done - t_call
    first = status.get("first_frame_at") or t_call
    stream_s = max(status["stream_end_at"] - first, 1e-9)
    tr = scores.get("tracking", {})
    ground = tr.get("ground", {})
    image = tr.get("image", {})
    return {
        "scenario": spec.name,
        "seed": seed,
        "duration_s": d,
        "frames": n,
        "resolution": [cam.width, cam.height],
        "render_workers": render_workers,
        "encoding": encoding,
        "truth": "masks" if truth_masks else "projected",
        "wall_s": wall,
        "frames_per_s": n / wall,
        "x_real_time": d / wall,
        "stream_frames_per_s": n / stream_s,
        "startup_s": first - t_call,
        "producer_done_s": t_produced - t_call,
        "tail_s": t_done - status["stream_end_at"],
        "pipeline_finish_s": t_run - status["stream_end_at"],
        "score_s": t_done - t_run,
        "background_delay_frames": status.get("background_delay_frames"),
        "config": dataclasses.asdict(cfg),
        "tracking_started_at_frame": status.get("tracking_started_at_frame"),
        "producer_s": summary["timing"],
        # CPU per frame of each side (less sensitive to other load than wall time) and the
        # frames/s they allow once started: each side on its own core (1 render process),
        # or all the work spread over the cores
        "cpu_ms_per_frame": {
            "producer": 1000 * producer_cpu / n,
            "consumer": 1000 * status["cpu_s"] / n,
        },
        "cpu_bound_frames_per_s": {
            "one_core_each": n / max(producer_cpu, status["cpu_s"]),
            "all_cores": (os.cpu_count() or 1) * n / (producer_cpu + status["cpu_s"]),
        },
        "consumer_stages_s": timing["stages_s"],
        "consumer_ms_per_frame": timing["stages_ms_per_frame"],
        "load_average_start": load0[0],
        "load_average_end": os.getloadavg()[0],
        "cpu_count": os.cpu_count(),
        "scores": {
            "events": scores.get("events"),
            "ground_MOTA": ground.get("MOTA"),
            "ground_IDF1": ground.get("IDF1"),
            "image_MOTA": image.get("MOTA"),
            "image_IDF1": image.get("IDF1"),
        },
        "run_dir": str(run_dir),
        "dataset": str(dataset),
    }
