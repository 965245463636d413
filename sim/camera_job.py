"""Camera frames of a dataset: render, encode, write, and compute box truth — in parallel.

The simulation runs once, in the calling process; every due camera frame's
scene state is handed to a :class:`CameraPool`. With ``workers > 1`` the pool
runs that many spawned processes, each with its own pyrender context (EGL
renderers are per process), writing frames straight into the partial dataset
directory. Sensor noise is keyed by (camera seed, frame index), so the frames
are byte-identical whatever the number of workers. The one per-process state of the
default renderer, its first drawn frame (:meth:`sim.render.CameraRenderer.render`,
``warm``), is made the camera's: until a camera's first drawn frame has come back the
pool renders that camera's frames one at a time, and every later frame is rendered
``warm``, in whichever worker takes it.

With a :class:`FrameSink` the frames go to a queue instead of the disk (the
streaming end-to-end path of ``bench/stream.py``); the box truth is still written.
"""

from __future__ import annotations

import multiprocessing as mp
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from contracts import paths, progress, schemas
from contracts.errors import VigilError
from scenarios.spec import ScenarioSpec
from sim.camera import PinholeCamera
from sim.simulate import Simulation, TickState


def due_frame(t: float, fps: float, tick_hz: float) -> int | None:
    """Index of the camera frame due at simulation time ``t`` (s), or None when no frame
    of a ``fps`` camera falls within half a tick of it."""
    fidx = round(t * fps)
    return fidx if abs(fidx / fps - t) <= 0.5 / tick_hz else None


def frame_count(n_ticks: int, tick_hz: float, fps: float) -> int:
    """Frames a ``fps`` camera records over ``n_ticks`` simulation ticks (the
    :attr:`CameraPool.frames_done` of a full run)."""
    times = np.arange(n_ticks) * (1.0 / tick_hz)  # as Simulation.tick_times(0, n_ticks)
    due = [f for t in times if (f := due_frame(float(t), fps, tick_hz)) is not None]
    return max(due) + 1 if due else 0


def clip_frame_count(n_ticks: int, k0: int, tick_hz: float, fps: float) -> int:
    """Frames a ``fps`` camera records over ticks ``k0 … n_ticks − 1`` (a clip starting at
    tick ``k0``, :mod:`sim.clip`; ``k0 = 0`` is :func:`frame_count`)."""
    return frame_count(n_ticks, tick_hz, fps) - frame_count(k0, tick_hz, fps)


def camera_noise_seeds(sim: Simulation, n: int) -> list[int]:
    """One noise seed per camera, drawn from the simulation's sensor generator."""
    ss = np.random.SeedSequence(int(sim.rng_sensors.integers(2**63)))
    return [int(c.generate_state(1, np.uint64)[0]) for c in ss.spawn(n)]


@dataclass(frozen=True)
class FrameSink:
    """Hand rendered frames to a consumer instead of writing ``frames/`` and ``masks/``.

    Every frame is put on ``queue`` as ``(camera index, frame index, payload)``: with
    ``encoding="jpeg"`` the JPEG bytes the dataset would hold (same quality, so a
    consumer decodes exactly the dataset's frame), with ``"raw"`` the (H, W, 3) uint8
    BGR image (no compression, no JPEG artefacts). With ``masks`` the segmentation
    pass still runs and the box truth is exact; without it (about twice as fast)
    the box truth comes from the projection (:func:`box_truth` without a mask).

    Attributes:
        queue: a multiprocessing queue (bounded, so a slow consumer holds the renderer).
        encoding: "jpeg" or "raw".
        masks: render the segmentation pass for exact visible-box truth.
        stop: optional multiprocessing event; once set (say, by a watchdog that saw the
            consumer die) a waiting ``put`` raises instead of waiting on.
        timeout_s: give up when the consumer has not taken a frame for this long.
    """

    queue: Any
    encoding: str = "jpeg"
    masks: bool = False
    stop: Any = None
    timeout_s: float = 600.0

    def __post_init__(self) -> None:
        if self.encoding not in ("jpeg", "raw"):
            raise ValueError(f"encoding must be 'jpeg' or 'raw', not {self.encoding!r}")

    def put(self, ci: int, fidx: int, rgb: np.ndarray, jpeg_quality: int) -> None:
        """Queue one rendered (H, W, 3) uint8 RGB frame."""
        from sim.render import encode_jpeg

        if self.encoding == "jpeg":
            payload: Any = encode_jpeg(rgb, jpeg_quality)
        else:
            payload = np.ascontiguousarray(rgb[:, :, ::-1])
        import queue as queue_mod

        t_end = time.monotonic() + self.timeout_s
        while True:
            try:
                self.queue.put((ci, fidx, payload), timeout=1.0)
                return
            except queue_mod.Full:
                if (self.stop is not None and self.stop.is_set()) or time.monotonic() > t_end:
                    raise VigilError("the frame consumer stopped taking frames") from None


class FrameRenderer:
    """Renders the frames of the cameras of one simulation (one per process); they are
    written into ``root`` or, with a ``sink``, handed to it. ``cameras``: indices into
    ``spec.sensors.cameras`` of the cameras rendered (None: all); camera ``ci`` of
    :meth:`__call__` is the ``ci``-th of them."""

    def __init__(
        self,
        spec: ScenarioSpec,
        seed: int,
        duration: float | None,
        root: Path,
        sink: FrameSink | None = None,
        cameras: list[int] | None = None,
        render_profile: str = "default",
    ):
        from sim.render_fast import make_renderer

        self.sim = Simulation(spec, seed=seed, duration=duration, pose_people=True)
        self.root = Path(root)
        self.sink = sink
        every = spec.sensors.cameras
        pick = list(range(len(every))) if cameras is None else list(cameras)
        self.specs = [every[i] for i in pick]
        self.cams = [PinholeCamera.from_spec(c) for c in self.specs]
        # seeds of every camera of the spec, by its place there: a camera renders the same
        # bytes whichever cameras are selected with it
        every_seed = camera_noise_seeds(self.sim, len(every))
        seeds = [every_seed[i] for i in pick]
        self.renderers = [
            make_renderer(render_profile, cam, self.sim, noise_sigma=cs.noise_sigma, noise_seed=ns)
            for cam, cs, ns in zip(self.cams, self.specs, seeds, strict=True)
        ]

    def __call__(
        self, ci: int, fidx: int, state: TickState, warm: bool = False
    ) -> tuple[int, dict[str, list[Any]], float, float, bool]:
        """Render, write (or hand over) and box frame ``fidx`` of camera ``ci``; ``warm``:
        an earlier frame of the camera was drawn (:meth:`sim.render.CameraRenderer.render`).

        Returns:
            (ci, box truth rows, render s, encode and write s, whether the frame drew
            anything: :attr:`sim.render.RenderedFrame.drawn`).
        """
        from sim.render import encode_jpeg, encode_png

        cam, r = self.cams[ci], self.renderers[ci]
        with_mask = self.sink is None or self.sink.masks
        ta = time.perf_counter()
        fr = r.render(state, fidx, with_mask=with_mask, warm=warm)
        tb = time.perf_counter()
        if self.sink is not None:
            self.sink.put(ci, fidx, fr.rgb, self.specs[ci].jpeg_quality)
        else:
            frame = self.root / paths.frame(cam.name, fidx)
            mask = self.root / paths.mask(cam.name, fidx)
            frame.parent.mkdir(parents=True, exist_ok=True)
            mask.parent.mkdir(parents=True, exist_ok=True)
            jpeg = encode_jpeg(fr.rgb, self.specs[ci].jpeg_quality)
            frame.write_bytes(jpeg)
            mask.write_bytes(encode_png(fr.mask))
        rows: dict[str, list[Any]] = {k: [] for k in schemas.BOX_FIELDS}
        box_truth(cam, r, state, fidx, fr.mask if with_mask else None, rows)
        return ci, rows, tb - ta, time.perf_counter() - tb, fr.drawn

    def close(self) -> None:
        for r in self.renderers:
            r.close()


def box_truth(
    cam: PinholeCamera,
    renderer: Any,
    state: TickState,
    frame: int,
    mask: np.ndarray | None,
    rows: dict[str, list[Any]],
) -> None:
    """Append the box truth of every object in view: full-extent box (projection of the
    whole body, clipped to the image), visible box and pixel count from the instance
    mask, silhouette pixel count (unoccluded projection) and the visible fraction.

    Without a mask (frames streamed without the segmentation pass) the visible pixels
    are the silhouette pixels not behind the static scene (the renderer's static depth
    against the object's centre depth, 0.3 m of slack for the body's own depth) and the
    visible box is their bounding box: occlusion by props is seen, occlusion by other
    people and bags is not."""
    import cv2

    W, H = cam.width, cam.height
    counts = np.bincount(mask.ravel(), minlength=1) if mask is not None else None
    boxes = _mask_boxes(mask) if mask is not None else {}
    # camera jitter moves the image and its mask: the boxes move with them
    dx, dy = renderer.image_shift(frame) if hasattr(renderer, "image_shift") else (0, 0)
    bg_depth = renderer.bg_depth
    if mask is None and (dx or dy):  # the static depth as the shifted image sees it
        from sim.look import shift_image

        bg_depth = shift_image(bg_depth, dx, dy, fill_edge=True)
    # people the renderer knows to be out of view (their body box projects outside the
    # image by a margin) would be skipped below: skip them before the work
    off = renderer._off_view(state)[0] if not (dx or dy) and hasattr(renderer, "_off_view") else ()
    objs: list[tuple[int, str, list[np.ndarray]]] = []
    for p in state.persons:
        if p.poses is None or p.id in off:
            continue
        verts = [
            v @ p.poses[k][:3, :3].T + p.poses[k][:3, 3]
            for k, v in enumerate(renderer.part_vertices[p.id])
        ]
        for lg in state.luggage:
            if lg.carried_by == p.id:
                verts.append(renderer.luggage_vertices[lg.id] @ lg.pose[:3, :3].T + lg.pose[:3, 3])
        objs.append((p.id, p.kind, verts))
    for lg in state.luggage:
        if lg.carried_by is None:
            verts = [renderer.luggage_vertices[lg.id] @ lg.pose[:3, :3].T + lg.pose[:3, 3]]
            objs.append((lg.id, "luggage", verts))
    for oid, kind, parts in objs:
        uv_all, front_all = cam.project(np.concatenate(parts))  # one projection per object
        ends = np.cumsum([len(P) for P in parts]).tolist()
        starts = [0, *ends[:-1]]
        whole = np.logical_and.reduceat(front_all, starts)  # every vertex of the part in front
        projected = [uv_all[a:b] for a, b, ok in zip(starts, ends, whole, strict=True) if ok]
        if not projected:
            continue
        uv = np.concatenate(projected)
        if dx or dy:
            uv = uv + np.array([dx, dy])
            projected = [q + np.array([dx, dy]) for q in projected]
        x0, y0 = np.clip(uv.min(0), 0, [W, H])
        x1, y1 = np.clip(uv.max(0), 0, [W, H])
        if x1 <= x0 or y1 <= y0:
            continue  # entirely outside the image
        # rasterise the unoccluded silhouette in the object's window only
        ix0, iy0 = int(x0), int(y0)
        ix1, iy1 = min(W, int(np.ceil(x1)) + 1), min(H, int(np.ceil(y1)) + 1)
        sil = np.zeros((iy1 - iy0, ix1 - ix0), np.uint8)
        for q in projected:
            hull = cv2.convexHull((q - [ix0, iy0]).astype(np.float32)).astype(np.int32)
            cv2.fillConvexPoly(sil, hull, 1)
        n_sil = int(sil.sum())
        if mask is None or counts is None:
            z = float(cam.world_to_camera(np.concatenate(parts).mean(0, keepdims=True))[0, 2])
            n_vis, vb = _visible_projected(sil, bg_depth, (ix0, iy0, ix1, iy1), z)
        else:
            n_vis, vb = _visible_masked(counts, boxes, oid)
        values = (
            frame,
            oid,
            kind,
            float(x0),
            float(y0),
            float(x1),
            float(y1),
            *vb,
            n_vis,
            n_sil,
            min(1.0, n_vis / n_sil) if n_sil else 0.0,
        )
        for k, v in zip(schemas.BOX_FIELDS, values, strict=True):
            rows[k].append(v)


def _mask_boxes(mask: np.ndarray) -> dict[int, tuple[int, int, int, int]]:
    """Box (x0, y0, x1, y1), px (ends exclusive), of every non-zero id of the (H, W)
    instance ``mask``, from one pass over its pixels."""
    ys, xs = np.nonzero(mask)
    if not len(ys):
        return {}
    ids = mask[ys, xs]
    order = np.argsort(ids, kind="stable")
    ids, ys, xs = ids[order], ys[order], xs[order]
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    bounds = [np.minimum.reduceat(xs, starts), np.minimum.reduceat(ys, starts),
              np.maximum.reduceat(xs, starts) + 1, np.maximum.reduceat(ys, starts) + 1]  # fmt: skip
    return {
        int(i): (int(a), int(b), int(c), int(d))
        for i, a, b, c, d in zip(ids[starts], *bounds, strict=True)
    }


def _visible_masked(
    counts: np.ndarray, boxes: dict[int, tuple[int, int, int, int]], oid: int
) -> tuple[int, tuple[int, int, int, int]]:
    """Visible pixel count and box (x0, y0, x1, y1), px, of object ``oid`` of an instance
    mask (``counts``: its bincount; ``boxes``: :func:`_mask_boxes`)."""
    n_vis = int(counts[oid]) if oid < len(counts) else 0
    if not n_vis:
        return 0, (0, 0, 0, 0)
    return n_vis, boxes[oid]


def _visible_projected(
    sil: np.ndarray, bg_depth: np.ndarray, win: tuple[int, int, int, int], z: float
) -> tuple[int, tuple[int, int, int, int]]:
    """Visible pixel count and box, px, without a mask: the silhouette pixels (``sil``,
    the window ``win`` = (x0, y0, x1, y1) of the image) not behind the static scene
    (static depth ``bg_depth`` (H, W), m, against the object's centre depth ``z`` − 0.3 m)."""
    ix0, iy0, ix1, iy1 = win
    bg = bg_depth[iy0:iy1, ix0:ix1]
    ys, xs = np.nonzero(sil.astype(bool) & ((bg <= 0) | (bg > z - 0.3)))
    if not ys.size:
        return 0, (0, 0, 0, 0)
    ys, xs = ys + iy0, xs + ix0
    return int(ys.size), (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)


# ------------------------------------------------------------------------------ workers

_WORKER: FrameRenderer | None = None


def _init_worker(
    spec_data: dict[str, Any],
    seed: int,
    duration: float | None,
    root: str,
    sink: FrameSink | None = None,
    cameras: list[int] | None = None,
    render_profile: str = "default",
) -> None:
    global _WORKER
    spec = ScenarioSpec.model_validate(spec_data)
    _WORKER = FrameRenderer(spec, seed, duration, Path(root), sink, cameras, render_profile)
    # release the EGL context before interpreter teardown (PyOpenGL complains otherwise)
    mp.util.Finalize(None, _WORKER.close, exitpriority=10)


def _work(
    ci: int, fidx: int, state: TickState, warm: bool
) -> tuple[int, dict[str, list[Any]], float, float, bool]:
    assert _WORKER is not None
    return _WORKER(ci, fidx, state, warm)


class CameraPool:
    """Render every due camera frame of a simulation, in-process or in worker processes.

    Args:
        spec, seed, duration: the simulation being run (workers rebuild its geometry).
        root: the partial dataset directory frames are written into.
        workers: processes; 1 renders in the calling process.
        sink: hand the frames to this consumer instead of writing them.
        box_files: one :class:`sim.truth_stream.ChunkedParquet` per camera that the box
            truth rows stream into (then :attr:`rows` stays empty); None keeps every row
            in :attr:`rows`.
        cameras: indices into ``spec.sensors.cameras`` of the cameras rendered (None: all).

    With workers, a camera's frames up to its first drawn one are rendered one at a time
    (each waits for the one before; they draw nothing, so they are cheap), and the rest
    ``warm`` (:meth:`sim.render.CameraRenderer.render`): the drawn frame that uploads
    the meshes is then the camera's first, as in one process, whichever worker takes a
    frame and whenever it starts.
    """

    MAX_IN_FLIGHT = 48

    def __init__(
        self,
        spec: ScenarioSpec,
        seed: int,
        duration: float | None,
        root: Path,
        workers: int = 1,
        sink: FrameSink | None = None,
        box_files: list[Any] | None = None,
        cameras: list[int] | None = None,
        render_profile: str = "default",
    ):
        self.spec = spec
        every = spec.sensors.cameras
        pick = list(range(len(every))) if cameras is None else list(cameras)
        self.cams = [PinholeCamera.from_spec(every[i]) for i in pick]
        self.box_files = box_files
        self.rows: list[dict[str, list[Any]]] = [
            {k: [] for k in schemas.BOX_FIELDS} for _ in self.cams
        ]
        self.frames_done = [0] * len(self.cams)
        #: per camera: a frame of it has drawn something (its later frames render warm)
        self.warm = [False] * len(self.cams)
        self.timing = {"render_s": 0.0, "encode_s": 0.0}
        self.workers = max(1, int(workers))
        #: one :class:`contracts.progress.Task` per camera, advanced as frames come back
        self.counters: list[Any] = []
        self._pending: deque[Any] = deque()
        if self.workers == 1:
            self._local: FrameRenderer | None = FrameRenderer(
                spec, seed, duration, root, sink, cameras, render_profile
            )
            self._pool = None
        else:
            self._local = None
            from sim.worker_lifetime import spawn_pool

            # spawned renderers that end with this process (a SIGKILLed generate leaves
            # no orphans rendering into its partial directory)
            self._pool = spawn_pool(
                self.workers,
                _init_worker,
                (
                    spec.model_dump(mode="json"),
                    seed,
                    duration,
                    str(root),
                    sink,
                    cameras,
                    render_profile,
                ),
            )

    def submit(self, state: TickState) -> None:
        """Queue the frames of every camera that are due at this tick."""
        for ci, cam in enumerate(self.cams):
            fidx = due_frame(state.t, cam.fps, self.spec.tick_hz)
            if fidx is None or fidx < self.frames_done[ci]:
                continue
            self.frames_done[ci] = fidx + 1
            if self._local is not None:  # one process: its own history is the camera's
                self._collect(self._local(ci, fidx, state))
                continue
            assert self._pool is not None
            job = self._pool.apply_async(_work, (ci, fidx, state, self.warm[ci]))
            if not self.warm[ci]:
                # the camera's first drawn frame may be this one: it must be drawn by a
                # worker that drew none of this camera's frames, and every later frame
                # must know it was drawn, so wait for it (the camera's earlier frames are
                # all back, so its box rows stay in frame order; other cameras' frames
                # stay queued, their rows go to their own files)
                self._collect(job.get())
                continue
            self._pending.append(job)
            while len(self._pending) > self.MAX_IN_FLIGHT:
                self._collect(self._pending.popleft().get())

    def _collect(self, result: tuple[int, dict[str, list[Any]], float, float, bool]) -> None:
        ci, rows, t_render, t_encode, drawn = result
        self.warm[ci] = self.warm[ci] or drawn
        target = self.box_files[ci].cols if self.box_files is not None else self.rows[ci]
        for k, v in rows.items():
            target[k].extend(v)
        if self.box_files is not None:
            self.box_files[ci].rows_added()
        self.timing["render_s"] += t_render
        self.timing["encode_s"] += t_encode
        if self.counters:
            self.counters[ci].advance(1)

    def finish(self) -> None:
        """Wait for every queued frame and release the renderers."""
        while self._pending:
            self._collect(self._pending.popleft().get())
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
        if self._local is not None:
            self._local.close()

    def abort(self) -> None:
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()


# ------------------------------------------------------------------------------ sensor


class CameraSensor:
    """The cameras of a scene as one :class:`sim.sensors.Sensor`.

    Only the cameras named in ``ctx.cameras`` (None: every camera of the spec), in the
    spec's order. Rendered (``render``): people posed at every tick, every due frame rendered by a
    :class:`CameraPool`, the box truth streamed to ``truth/boxes_<cam>.parquet``
    (:data:`contracts.schemas.BOXES`). Not rendered: needs nothing, writes only the
    calibrations (manifest ``frames`` 0).

    Args:
        spec: the scenario spec (``sensors.cameras``, non-empty).
        ctx: a :class:`sim.sensors.GenerateContext` (seed, duration, render, workers,
            frame_sink).
    """

    def __init__(self, spec: ScenarioSpec, ctx: Any):
        self.spec = spec
        self.ctx = ctx
        #: indices into ``spec.sensors.cameras`` of the cameras written (``ctx.cameras``)
        self.picked = camera_indices(spec, getattr(ctx, "cameras", None))
        self.cams = [PinholeCamera.from_spec(spec.sensors.cameras[i]) for i in self.picked]
        self.render = bool(ctx.render)
        #: camera render profile (:mod:`sim.render_fast`); in the manifest when not "default"
        self.profile = str(getattr(ctx, "render_profile", "default"))
        self.pool: CameraPool | None = None
        self.box_files: list[Any] = []
        self.frames_done = [0 for _ in self.cams]
        self.render_timing: dict[str, float] = {}

    def needs(self) -> Any:
        from sim.sensors import SensorNeeds

        return SensorNeeds(pose=self.render)

    def start(self, sim: Simulation, writer: Any) -> None:
        """Start the renderers and open the box truth files (rendered only)."""
        if not self.render:
            return
        from sim.truth_stream import WRITE_TABLE_ROWS, ChunkedParquet

        # the layout of one pq.write_table of every row (as before streaming)
        self.box_files = [
            ChunkedParquet(writer.path(paths.boxes(c.name)), schemas.BOXES, WRITE_TABLE_ROWS, True)
            for c in self.cams
        ]
        self.pool = CameraPool(
            self.spec,
            self.ctx.seed,
            self.ctx.duration,
            writer.tmp,
            workers=self.ctx.workers,
            sink=self.ctx.frame_sink,
            box_files=self.box_files,
            cameras=self.picked,
            render_profile=self.profile,
        )
        # progress: the parent counts each camera's frames as the renderers return them
        # (a clip renders only the frames from its first tick k0 on: sim.clip.ClipNeeds)
        n_ticks, hz = sim.n_ticks, self.spec.tick_hz
        k0 = int(getattr(sim.needs, "k0", 0))
        self.pool.counters = [
            progress.task(f"render {c.name}", clip_frame_count(n_ticks, k0, hz, c.fps), "frame")
            for c in self.cams
        ]

    def on_tick(self, state: TickState) -> None:
        if self.pool is not None:
            self.pool.submit(state)

    def finish(self, writer: Any) -> list[dict[str, Any]]:
        """Wait for the renderers, close the box files, write the calibrations; the
        manifest entries of the cameras."""
        if self.pool is not None:
            self.pool.finish()
            for c in self.pool.counters:
                c.close()
            self.render_timing = dict(self.pool.timing)
            self.frames_done = list(self.pool.frames_done)
            self.pool = None
        sink = self.ctx.frame_sink
        entries = []
        for i, cam in enumerate(self.cams):
            writer.write_json(paths.calibration(cam.name), cam.to_dict())
            if self.render:
                self.box_files[i].close()
            entries.append(
                {
                    "name": cam.name,
                    "type": "camera",
                    "width": cam.width,
                    "height": cam.height,
                    "fps": cam.fps,
                    "frames": self.frames_done[i] if self.render else 0,
                    "calibration": paths.calibration(cam.name),
                    **(
                        {"streamed": True, "box_truth": "mask" if sink.masks else "projected"}
                        if sink is not None and self.render
                        else {}
                    ),
                    **(
                        {"render_profile": self.profile}
                        if self.render and self.profile != "default"
                        else {}
                    ),
                }
            )
        return entries

    def abort(self) -> None:
        if self.pool is not None:
            self.pool.abort()
            for c in self.pool.counters:
                c.close(ok=False)

    def timing(self) -> dict[str, float]:
        """Seconds rendering and encoding (``render_s``, ``encode_s``)."""
        return dict(self.render_timing)

    def summary(self) -> dict[str, Any]:
        """Frames rendered per camera (``frames``)."""
        return {"frames": list(self.frames_done)}


def camera_indices(spec: ScenarioSpec, names: Sequence[str] | None) -> list[int]:
    """Indices into ``spec.sensors.cameras`` of the cameras ``names`` (None: all), in the
    spec's order.

    Raises:
        VigilError: a name the spec has no camera of (field ``cameras``), or none given.
    """
    every = [c.name for c in spec.sensors.cameras]
    if names is None:
        return list(range(len(every)))
    for name in names:
        if name not in every:
            raise VigilError(
                f"no camera named {name!r} in {spec.name} (cameras: {', '.join(every) or 'none'})",
                field="cameras",
            )
    if not names:
        raise VigilError("no camera selected", field="cameras")
    return [i for i, n in enumerate(every) if n in set(names)]


def camera_sensors(spec: ScenarioSpec, ctx: Any) -> list[CameraSensor]:
    """The cameras of ``spec`` (those of ``ctx.cameras``) as one sensor (none without
    cameras)."""
    return [CameraSensor(spec, ctx)] if spec.sensors.cameras else []
