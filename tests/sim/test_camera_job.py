"""The render pool's frames do not depend on which worker renders them, or when.

A renderer's first drawn frame uploads its meshes unshaded
(:meth:`sim.render.CameraRenderer.render`): a render worker that started late, whose
first frame was not the camera's first drawn one, wrote that frame unshaded (the last
frame of a 1-s clip differed between 1 and 2 workers under load). Here that timing is
forced: a worker that has rendered nothing takes the frame after the first drawn one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from scenarios.spec import spec_from_dict
from sim.camera_job import CameraPool, FrameRenderer
from sim.render import encode_jpeg
from sim.simulate import Simulation

pytestmark = pytest.mark.render

SEED, DURATION = 0, 0.2  # frames 0-5 of the 160x128 test camera
ENTER_S = 0.08  # the walker appears in frame 2: frames 0-1 draw nothing


class _Job:
    def __init__(self, result: Any):
        self.result = result

    def get(self) -> Any:
        return self.result


class _LateWorkerPool:
    """Stands in for two worker processes: tasks run at once, the cold ones (before
    the camera's first drawn frame) in worker A, the first warm one in worker B, which
    starts only then, and the rest alternating."""

    def __init__(self, spec: Any, root: Path):
        self.spec, self.root = spec, root
        self.workers: list[FrameRenderer] = [FrameRenderer(spec, SEED, DURATION, root)]
        self.warm_tasks = 0

    def apply_async(self, fn: Any, args: tuple[Any, ...]) -> _Job:
        warm = args[-1]
        if warm and len(self.workers) == 1:
            self.workers.append(FrameRenderer(self.spec, SEED, DURATION, self.root))
        w = self.workers[(1 + self.warm_tasks) % 2] if warm else self.workers[0]
        self.warm_tasks += bool(warm)
        return _Job(w(*args))

    def close(self) -> None:
        for w in self.workers:
            w.close()

    def join(self) -> None: ...


def _render(spec: Any, root: Path, late_worker: bool) -> CameraPool:
    pool = CameraPool(spec, SEED, DURATION, root, workers=1)
    if late_worker:
        pool._local.close()  # type: ignore[union-attr]
        pool._local, pool._pool = None, _LateWorkerPool(spec, root)  # type: ignore[assignment]
    for state in Simulation(spec, seed=SEED, duration=DURATION, pose_people=True).ticks():
        pool.submit(state)
    pool.finish()
    return pool


def test_frames_do_not_depend_on_the_worker_that_renders_them(base_spec, tmp_path):
    base_spec["actors"][0]["timeline"][0]["enter"] = {"point": [-2.0, 0.0], "at": ENTER_S}
    spec = spec_from_dict(base_spec)
    one = _render(spec, tmp_path / "one", late_worker=False)
    late = _render(spec, tmp_path / "late", late_worker=True)
    assert late.warm == [True] and late._pool.warm_tasks == 3  # type: ignore[union-attr]
    frames = sorted((tmp_path / "one").rglob("*.jpg"))
    assert len(frames) == 6
    for f in frames:
        assert (tmp_path / "late" / f.relative_to(tmp_path / "one")).read_bytes() == (
            f.read_bytes()
        ), f.name
    assert late.rows == one.rows
    # the cause: a renderer whose first frame is frame 3 draws it unshaded unless warm
    state = [s for s in Simulation(spec, seed=SEED, duration=DURATION, pose_people=True).ticks()][3]
    fresh = FrameRenderer(spec, SEED, DURATION, tmp_path)
    try:
        cold = fresh.renderers[0].render(state, 3)
    finally:
        fresh.close()
    assert cold.drawn
    q = spec.sensors.cameras[0].jpeg_quality
    assert encode_jpeg(cold.rgb, q) != (tmp_path / "one" / "cam/frames/000003.jpg").read_bytes()
