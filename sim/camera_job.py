"""Camera frames of a dataset: render, encode, write, and compute box truth — in parallel.

The simulation runs once, in the calling process; every due camera frame's
scene state is handed to a :class:`CameraPool`. With ``workers > 1`` the pool
runs that many spawned processes, each with its own pyrender context (EGL
renderers are per process), writing frames straight into the partial dataset
directory. Sensor noise is keyed by (camera seed, frame index), so the frames
are byte-identical whatever the number of workers.
"""

from __future__ import annotations

import multiprocessing as mp
import time
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np

from scenarios.spec import ScenarioSpec
from sim.camera import PinholeCamera
from sim.simulate import Simulation, TickState

BOX_FIELDS = (
    "frame", "id", "type", "full_x0", "full_y0", "full_x1", "full_y1", "vis_x0", "vis_y0",
    "vis_x1", "vis_y1", "visible_px", "silhouette_px", "visible_fraction",
)  # fmt: skip


def camera_noise_seeds(sim: Simulation, n: int) -> list[int]:
    """One noise seed per camera, drawn from the simulation's sensor generator."""
    ss = np.random.SeedSequence(int(sim.rng_sensors.integers(2**63)))
    return [int(c.generate_state(1, np.uint64)[0]) for c in ss.spawn(n)]


class FrameRenderer:
    """Renders the frames of every camera of one simulation (one per process)."""

    def __init__(self, spec: ScenarioSpec, seed: int, duration: float | None, root: Path):
        from sim.render import CameraRenderer

        self.sim = Simulation(spec, seed=seed, duration=duration, pose_people=True)
        self.root = Path(root)
        self.specs = spec.sensors.cameras
        self.cams = [PinholeCamera.from_spec(c) for c in self.specs]
        seeds = camera_noise_seeds(self.sim, len(self.cams))
        self.renderers = [
            CameraRenderer(cam, self.sim, noise_sigma=cs.noise_sigma, noise_seed=ns)
            for cam, cs, ns in zip(self.cams, self.specs, seeds, strict=True)
        ]

    def __call__(
        self, ci: int, fidx: int, state: TickState
    ) -> tuple[int, dict[str, list[Any]], float, float]:
        from sim.render import encode_jpeg, encode_png

        cam, r = self.cams[ci], self.renderers[ci]
        ta = time.perf_counter()
        fr = r.render(state, fidx)
        tb = time.perf_counter()
        frames = self.root / cam.name / "frames"
        masks = self.root / cam.name / "masks"
        frames.mkdir(parents=True, exist_ok=True)
        masks.mkdir(parents=True, exist_ok=True)
        (frames / f"{fidx:06d}.jpg").write_bytes(encode_jpeg(fr.rgb, self.specs[ci].jpeg_quality))
        (masks / f"{fidx:06d}.png").write_bytes(encode_png(fr.mask))
        rows: dict[str, list[Any]] = {k: [] for k in BOX_FIELDS}
        box_truth(cam, r, state, fidx, fr.mask, rows)
        return ci, rows, tb - ta, time.perf_counter() - tb

    def close(self) -> None:
        for r in self.renderers:
            r.close()


def box_truth(
    cam: PinholeCamera,
    renderer: Any,
    state: TickState,
    frame: int,
    mask: np.ndarray,
    rows: dict[str, list[Any]],
) -> None:
    """Append the box truth of every object in view: full-extent box (projection of the
    whole body, clipped to the image), visible box and pixel count from the instance
    mask, silhouette pixel count (unoccluded projection) and the visible fraction."""
    import cv2

    W, H = cam.width, cam.height
    counts = np.bincount(mask.ravel(), minlength=1)
    objs: list[tuple[int, str, list[np.ndarray]]] = []
    for p in state.persons:
        if p.poses is None:
            continue
        verts = [
            v @ p.poses[k][:3, :3].T + p.poses[k][:3, 3]
            for k, v in enumerate(renderer.part_vertices[p.id])
        ]
        for lg in state.luggage:
            if lg.carried_by == p.id:
                verts.append(renderer.luggage_vertices[lg.id] @ lg.pose[:3, :3].T + lg.pose[:3, 3])
        objs.append((p.id, "person", verts))
    for lg in state.luggage:
        if lg.carried_by is None:
            verts = [renderer.luggage_vertices[lg.id] @ lg.pose[:3, :3].T + lg.pose[:3, 3]]
            objs.append((lg.id, "luggage", verts))
    for oid, kind, parts in objs:
        projected = []
        for P in parts:
            uv, front = cam.project(P)
            if front.all():
                projected.append(uv)
        if not projected:
            continue
        uv = np.concatenate(projected)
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
        n_vis = int(counts[oid]) if oid < len(counts) else 0
        if n_vis:
            ys, xs = np.nonzero(mask == oid)
            vb = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
        else:
            vb = (0, 0, 0, 0)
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
        for k, v in zip(BOX_FIELDS, values, strict=True):
            rows[k].append(v)


# ------------------------------------------------------------------------------ workers

_WORKER: FrameRenderer | None = None


def _init_worker(spec_data: dict[str, Any], seed: int, duration: float | None, root: str) -> None:
    global _WORKER
    spec = ScenarioSpec.model_validate(spec_data)
    _WORKER = FrameRenderer(spec, seed, duration, Path(root))
    # release the EGL context before interpreter teardown (PyOpenGL complains otherwise)
    mp.util.Finalize(None, _WORKER.close, exitpriority=10)


def _work(ci: int, fidx: int, state: TickState) -> tuple[int, dict[str, list[Any]], float, float]:
    assert _WORKER is not None
    return _WORKER(ci, fidx, state)


class CameraPool:
    """Render every due camera frame of a simulation, in-process or in worker processes.

    Args:
        spec, seed, duration: the simulation being run (workers rebuild its geometry).
        root: the partial dataset directory frames are written into.
        workers: processes; 1 renders in the calling process.
    """

    MAX_IN_FLIGHT = 48

    def __init__(
        self, spec: ScenarioSpec, seed: int, duration: float | None, root: Path, workers: int = 1
    ):
        self.spec = spec
        self.cams = [PinholeCamera.from_spec(c) for c in spec.sensors.cameras]
        self.rows: list[dict[str, list[Any]]] = [{k: [] for k in BOX_FIELDS} for _ in self.cams]
        self.frames_done = [0] * len(self.cams)
        self.timing = {"render_s": 0.0, "encode_s": 0.0}
        self.workers = max(1, int(workers))
        self._pending: deque[Any] = deque()
        if self.workers == 1:
            self._local: FrameRenderer | None = FrameRenderer(spec, seed, duration, root)
            self._pool = None
        else:
            self._local = None
            ctx = mp.get_context("spawn")
            self._pool = ctx.Pool(
                self.workers,
                initializer=_init_worker,
                initargs=(spec.model_dump(mode="json"), seed, duration, str(root)),
            )

    def submit(self, state: TickState) -> None:
        """Queue the frames of every camera that are due at this tick."""
        for ci, cam in enumerate(self.cams):
            fidx = round(state.t * cam.fps)
            due = abs(fidx / cam.fps - state.t) <= 0.5 / self.spec.tick_hz
            if not due or fidx < self.frames_done[ci]:
                continue
            self.frames_done[ci] = fidx + 1
            if self._local is not None:
                self._collect(self._local(ci, fidx, state))
            else:
                assert self._pool is not None
                self._pending.append(self._pool.apply_async(_work, (ci, fidx, state)))
                while len(self._pending) > self.MAX_IN_FLIGHT:
                    self._collect(self._pending.popleft().get())

    def _collect(self, result: tuple[int, dict[str, list[Any]], float, float]) -> None:
        ci, rows, t_render, t_encode = result
        for k, v in rows.items():
            self.rows[ci][k].extend(v)
        self.timing["render_s"] += t_render
        self.timing["encode_s"] += t_encode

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
