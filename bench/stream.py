"""Streaming end to end on one or more cameras: simulate + render → video pipeline → events → score.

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
    cams: list[dict[str, Any]],
    calibs: list[dict[str, Any]],
    n_frames: int,
    config: Any,
    run_dir: str,
    dataset: str,
    manifest: dict[str, Any],
    threads: int,
    profile: str | None = None,
) -> None:
    """Consumer process: frames from ``frames`` until None (``(camera index, frame,
    payload)``, one :class:`~pipeline.video.stream.StreamingVideoRun` per camera), then
    the run directory."""
    prof = _profiler(profile)
    ended = False
    try:
        import cv2

        cv2.setNumThreads(threads)
        from pipeline.video.stream import StreamingVideoRun, finish_streams

        runs = [
            StreamingVideoRun(c, k, n_frames, config) for c, k in zip(cams, calibs, strict=True)
        ]
        results.put(("ready", time.time()))
        pending: list[dict[int, Any]] = [{} for _ in runs]
        nxt = [0 for _ in runs]
        first: float | None = None
        clock = time.perf_counter
        while True:
            t0 = clock()
            item = frames.get()
            runs[0].timer.add("wait", clock() - t0)
            if item is None:
                ended = True
                break
            if first is None:
                first = time.time()
            ci, f, payload = item
            pending[ci][f] = payload
            while nxt[ci] in pending[ci]:  # render workers may finish frames out of order
                runs[ci].push(nxt[ci], pending[ci].pop(nxt[ci]))
                nxt[ci] += 1
        for ci, run in enumerate(runs):
            for f in sorted(pending[ci]):
                run.push(f, pending[ci].pop(f))
        t_end_stream = time.time()
        doc = finish_streams(runs, run_dir, dataset, manifest)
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


def _stream_config(config: Any, background_frames: int | None) -> Any:
    """The consumer's :class:`~pipeline.video.run.VideoPipelineConfig` (``config`` or the
    defaults) with ``n_background`` replaced by ``background_frames`` unless None."""
    from pipeline.video.run import VideoPipelineConfig

    cfg = config or VideoPipelineConfig()
    if background_frames is not None:
        cfg = dataclasses.replace(cfg, n_background=int(background_frames))
    return cfg


def _frame_sink(frames_q: Any, consumer: Any, stop: Any, encoding: str, masks: bool) -> Any:
    """The producer's :class:`~sim.camera_job.FrameSink` onto ``frames_q``; starts the
    watchdog that sets ``stop`` when the consumer dies."""
    from sim.camera_job import FrameSink

    sink = FrameSink(frames_q, encoding=encoding, masks=masks, stop=stop)
    watchdog = threading.Thread(target=_watch, args=(consumer, stop), daemon=True)
    watchdog.start()
    return sink


def _finish_consumer(
    frames_q: Any, results_q: Any, consumer: Any, run_dir: Path
) -> tuple[dict[str, Any], float, dict[str, Any]]:
    """Tell the consumer the stream ended, wait for its status, score its run.

    Returns:
        ``(consumer status, time the run was complete (s since the epoch), scores)``.
    """
    from bench.score import score_run

    frames_q.put(None)
    status = _wait_for_consumer(results_q, consumer)
    consumer.join(timeout=60)
    t_run = time.time()
    scores = score_run(run_dir)
    return status, t_run, scores


def _start_consumer(ctx: Any, args: tuple[Any, ...]) -> Any:
    """Start the consumer process (:func:`_consume` with ``args``) in context ``ctx``."""
    consumer = ctx.Process(target=_consume, args=args, daemon=True)
    consumer.start()
    return consumer


def _shut_down(stop: Any, threads0: int, consumer: Any, frames_q: Any) -> None:
    """Stop the watchdog, restore OpenCV's thread count ``threads0``, end the consumer if
    still alive, and let the process exit with frames still queued."""
    import cv2

    stop.set()
    cv2.setNumThreads(threads0)
    if consumer.is_alive():
        consumer.terminate()
        consumer.join()
    frames_q.cancel_join_thread()  # nobody reads what may still be queued: exit anyway


def _fresh_dir(out: str | Path) -> Path:
    """``out`` as an empty directory (replaced if present)."""
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    return out


def _stop_profiler(prof: Any, profs: dict[str, str]) -> None:
    """Stop the producer's profiler (if any) and write its statistics."""
    if prof is not None:
        prof.disable()
        prof.dump_stats(profs["producer"])


def _camera_setup(
    scenario: str, duration: float | None, cameras: list[str] | None
) -> tuple[Any, Any, list[Any], float, int, list[dict[str, Any]]]:
    """Resolve ``scenario`` and pick the streamed cameras (``cameras``; None: the first).

    Returns:
        ``(spec, spec source, PinholeCameras, duration s, frames per camera, manifest
        sensor entries of the cameras)``.

    Raises:
        ValueError: the scenario has no camera, or none of that name.
    """
    from scenarios.registry import resolve
    from sim.camera import PinholeCamera
    from sim.camera_job import frame_count

    spec, source = resolve(scenario)
    if not spec.sensors.cameras:
        raise ValueError(f"{scenario} has no camera")
    names = cameras or [spec.sensors.cameras[0].name]
    by_name = {c.name: c for c in spec.sensors.cameras}
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"{scenario} has no camera {missing[0]!r}")
    # in the spec's order (the order of the frame sink's camera indices)
    cams = [PinholeCamera.from_spec(c) for c in spec.sensors.cameras if c.name in names]
    d = float(duration if duration is not None else spec.duration)
    n_ticks = int(d * spec.tick_hz + 1e-9) + 1
    n_frames = frame_count(n_ticks, spec.tick_hz, cams[0].fps)
    entries = [{"name": cam.name, "type": "camera", "width": cam.width, "height": cam.height,
                "fps": cam.fps, "frames": n_frames} for cam in cams]  # fmt: skip
    return spec, source, cams, d, n_frames, entries


def _one_camera_setup(
    scenario: str, duration: float | None
) -> tuple[Any, Any, Any, float, int, dict[str, Any]]:
    """Resolve ``scenario`` and keep its first camera only (the spec is cut to it: used by
    :mod:`bench.heldout`, whose datasets then hold cam3 alone).

    Returns:
        ``(spec, spec source, PinholeCamera, duration s, camera frames, manifest sensor
        entry of the camera)``.

    Raises:
        ValueError: the scenario has no camera.
    """
    from scenarios.registry import resolve
    from sim.camera import PinholeCamera
    from sim.camera_job import frame_count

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
    return spec, source, cam, d, n_frames, cam_entry


def _profile_paths(profile_dir: str | Path | None) -> dict[str, str]:
    """``{"producer": …, "consumer": …}`` cProfile output paths in ``profile_dir``
    (created), or ``{}`` without one."""
    profs = {}
    if profile_dir is not None:
        Path(profile_dir).mkdir(parents=True, exist_ok=True)
        profs = {k: str(Path(profile_dir) / f"{k}.prof") for k in ("producer", "consumer")}
    return profs


def _wait_for_consumer(results_q: Any, consumer: Any) -> dict[str, Any]:
    """The consumer's final status (its ``"done"`` payload).

    Raises:
        RuntimeError: the consumer died or reported an error.
    """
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
    return status


def _stream_summary(
    spec: Any,
    seed: int,
    d: float,
    cams: list[Any],
    render_workers: int,
    encoding: str,
    truth_masks: bool,
    cfg: Any,
    summary: dict[str, Any],
    status: dict[str, Any],
    scores: dict[str, Any],
    run_dir: Path,
    dataset: Path,
    load0: tuple[float, float, float],
    producer_cpu: float,
    times: dict[str, float],
) -> dict[str, Any]:
    """The summary returned by :func:`stream_end_to_end` (see there); ``times`` holds the
    wall-clock instants (s since the epoch) ``call``, ``produced``, ``run``, ``done``."""
    import json

    t_call, t_produced = times["call"], times["produced"]
    t_run, t_done = times["run"], times["done"]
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
        "cameras": [c.name for c in cams],
        "ticks": n // len(cams),
        "ticks_per_s": n / len(cams) / wall,
        "resolution": [cams[0].width, cams[0].height],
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
    cameras: list[str] | None = None,
    render_profile: str = "default",
) -> dict[str, Any]:
    """Run the streaming end-to-end path once (module docstring) and time it.

    Args:
        scenario: registered name or spec file.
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
        cameras: the cameras streamed, by name (None: the spec's first, cam3 in PETS
            scenes). All of them are rendered and tracked, each by its own
            :class:`~pipeline.video.stream.StreamingVideoRun` in the one consumer process;
            events (and scores) are those of the config's ground camera (the first), or
            fused with ``config.fusion.enabled``.
        render_profile: the producer's camera renderer (:data:`sim.render_fast.PROFILES`).

    Returns:
        Timing and score summary: ``frames`` (camera frames, summed over the cameras),
        ``ticks`` and ``ticks_per_s`` (synchronised frame sets), ``wall_s``,
        ``frames_per_s`` (wall clock, everything included), ``stream_frames_per_s``
        (first to last frame received), ``startup_s``, ``tail_s`` (last frame to
        scores), producer and consumer stage times, load averages, and the scores'
        events / tracking summary.
    """
    import cv2

    from sim.generate import generate

    t_call = time.time()
    load0 = os.getloadavg()
    out = _fresh_dir(out)
    dataset, run_dir = out / "truth-dataset", out / "run"
    spec, source, cams, d, n_frames, cam_entries = _camera_setup(scenario, duration, cameras)
    cfg = _stream_config(config, background_frames)

    profs = _profile_paths(profile_dir)
    ctx = mp.get_context("spawn")
    frames_q = ctx.Queue(maxsize=queue_frames)
    results_q = ctx.Queue()
    consumer = _start_consumer(
        ctx, (frames_q, results_q, cam_entries, [c.to_dict() for c in cams], n_frames, cfg,
              str(run_dir),
              str(dataset), {"scenario": spec.name, "seed": seed}, consumer_threads,
              profs.get("consumer")),
    )  # fmt: skip
    threads0 = cv2.getNumThreads()
    cv2.setNumThreads(1)
    stop = ctx.Event()
    sink = _frame_sink(frames_q, consumer, stop, encoding, truth_masks)
    prof = _profiler(profs.get("producer"))
    cpu0 = _cpu_s()
    try:
        _, summary = generate(spec, dataset, seed=seed, duration=d, render=True,
                              workers=render_workers, lasers=False, frame_sink=sink,
                              spec_source=str(source),
                              cameras=[c.name for c in cams],
                              render_profile=render_profile)  # fmt: skip
        t_produced = time.time()
        producer_cpu = _cpu_s() - cpu0
        _stop_profiler(prof, profs)
        status, t_run, scores = _finish_consumer(frames_q, results_q, consumer, run_dir)
    finally:
        _shut_down(stop, threads0, consumer, frames_q)
    t_done = time.time()
    return _stream_summary(
        spec, seed, d, cams, render_workers, encoding, truth_masks, cfg, summary, status,
        scores, run_dir, dataset, load0, producer_cpu,
        {"call": t_call, "produced": t_produced, "run": t_run, "done": t_done},
    )  # fmt: skip
