"""Rendering speed with a crowd in view (issue 14, budget lines 1 and 2).

``.venv/bin/python bench/speed_look.py [--people N] [--frames F] [--look plain|varied]
[--json FILE]`` renders pets-busy with its ``concourse`` population raised to ``N``
(160 gives about 28 people in cam3's view over the first two seconds, when the initial
crowd is still spread over the hall) for ``F`` frames from t = 0, one camera (cam3,
720×576) in this process, and reports:

* ``render`` — lit + shadows + noise (the streaming path; budget ≥ 25 frames/s);
* ``render_masks`` — plus the segmentation pass, the mask PNG and the box truth (what
  generation with exact masks does per camera frame; budget ≥ 20 frames/s);
* for each, frames/s of wall time and CPU ms per frame of the whole process (the
  llvmpipe raster thread included; robust under load), the 1-minute load average before
  and after, and a per-stage split of the main thread's CPU time.

``--look plain`` renders the same crowd with the plain look and no dressing, drift,
sunlight or jitter; ``--reflection`` also times one extra per-frame pass from the
camera mirrored in the floor (the cost of a planar floor reflection).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any, ClassVar

import numpy as np


def _load() -> float:
    return os.getloadavg()[0]


def busy_spec(people: int, look: str) -> Any:
    """pets-busy with ``people`` generated passengers; ``look`` ``plain`` strips the
    varied look, the dressing, the drift, the sunlight and the jitter."""
    from scenarios.registry import resolve
    from scenarios.spec import spec_from_dict, spec_to_dict

    spec, _ = resolve("pets-busy")
    d = spec_to_dict(spec)
    d["population"] = [{"kind": "concourse", "people": int(people)}]
    if look == "plain":
        base, _ = resolve("pets-s7")
        d["environment"] = spec_to_dict(base)["environment"]
        d["appearance"] = {"style": "plain"}
        d["scene"] = {}
        d["lighting"] = spec_to_dict(base)["lighting"]
    return spec_from_dict(d)


class _Stages:
    """Main-thread CPU seconds per renderer stage (wrapped bound methods)."""

    NAMES: ClassVar[dict[str, str]] = {
        "_pose_scene": "skinning + CPU lighting",
        "_dynamic_windows": "windows",
        "_shadow_mask": "planar shadows",
        "_read_windows": "GL pass wait + read-back",
        "_in_front_raw": "depth composite",
        "_behind_glass": "glass",
        "_upload_transforms": "transform upload (fast)",
        "_read_shadow": "shadow read-back + blur (fast)",
        "_read_people": "GL wait + read-back + composite (fast)",
        "_finish": "distortion, drift, jitter, noise",
    }

    def __init__(self, r: Any):
        self.cpu: dict[str, float] = dict.fromkeys(self.NAMES, 0.0)
        for name in self.NAMES:
            if hasattr(r, name):
                setattr(r, name, self._wrap(name, getattr(r, name)))
        if hasattr(r, "_read_windows"):  # installed on pyrender's renderer at set-up
            r.renderer._renderer._read_main_framebuffer = r._read_windows

    def _wrap(self, name: str, fn: Any) -> Any:
        def timed(*a: Any, **kw: Any) -> Any:
            c0 = time.thread_time()
            try:
                return fn(*a, **kw)
            finally:
                self.cpu[name] += time.thread_time() - c0

        return timed


def measure(
    people: int = 160,
    frames: int = 50,
    look: str = "varied",
    reflection: bool = False,
    profile: str = "default",
) -> dict[str, Any]:
    """See the module docstring; returns one dict per mode with rates, CPU and load.
    ``profile`` is the render profile (:data:`sim.render_fast.PROFILES`)."""
    from contracts import schemas
    from sim.camera import PinholeCamera
    from sim.camera_job import box_truth
    from sim.render import encode_png
    from sim.render_fast import make_renderer
    from sim.simulate import Simulation

    spec = busy_spec(people, look)
    sim = Simulation(spec, seed=0, duration=frames / spec.tick_hz + 1.0)
    cs = spec.sensors.cameras[0]
    cam = PinholeCamera.from_spec(cs)
    r = make_renderer(profile, cam, sim, noise_sigma=cs.noise_sigma)
    states = [s for s in sim.ticks() if s.tick < frames]
    in_view = []
    for s in states:
        xy = np.array([[p.x, p.y, 1.0] for p in s.persons]) if s.persons else np.zeros((0, 3))
        uv, f = cam.project(xy) if len(xy) else (np.zeros((0, 2)), np.zeros(0, bool))
        ok = (
            f & (uv[:, 0] >= 0) & (uv[:, 0] < cam.width) & (uv[:, 1] >= 0) & (uv[:, 1] < cam.height)
        )
        in_view.append(int(ok.sum()))
    for s in states[:3]:
        r.render(s, s.tick, with_mask=True)
    out: dict[str, Any] = {
        "scenario": f"pets-busy, concourse people {people}, look {look}",
        "render_profile": profile,
        "camera": cs.name,
        "resolution": [cam.width, cam.height],
        "frames": len(states),
        "people_present": float(np.mean([len(s.persons) for s in states])),
        "people_in_view": float(np.mean(in_view)),
        "people_in_view_max": int(max(in_view)),
        "lp_num_threads": os.environ.get("LP_NUM_THREADS"),
    }
    for mode in ("render", "render_masks"):
        st = _Stages(r)
        masks = mode == "render_masks"
        rows = {k: [] for k in schemas.BOX_FIELDS}
        load0 = _load()
        t0, c0, m0 = time.perf_counter(), time.process_time(), time.thread_time()
        for s in states:
            fr = r.render(s, s.tick, with_mask=masks)
            if masks:
                encode_png(fr.mask)
                box_truth(cam, r, s, s.tick, fr.mask, rows)
        wall = time.perf_counter() - t0
        n = len(states)
        out[mode] = {
            "frames_per_s": n / wall,
            "cpu_ms_per_frame": 1000 * (time.process_time() - c0) / n,
            "main_thread_cpu_ms_per_frame": 1000 * (time.thread_time() - m0) / n,
            "stages_main_cpu_ms": {
                _Stages.NAMES[k]: round(1000 * v / n, 2) for k, v in st.cpu.items()
            },
            "load_before": load0,
            "load_after": _load(),
        }
    if reflection:
        out["reflection_pass"] = _reflection_cost(r, states)
    r.close()
    return out


def _reflection_cost(r: Any, states: list[Any]) -> dict[str, float]:
    """CPU ms per frame of one extra per-frame pass from the camera mirrored in the
    floor (z → −z): what a planar floor reflection would add at the least (the pass
    alone, full read-back, no blending)."""
    pr = r.pyrender
    M = np.diag([1.0, 1.0, -1.0, 1.0])
    node = next(iter(r.scene.camera_nodes))
    pose = r.scene.get_pose(node)
    c0, t0 = time.process_time(), time.perf_counter()
    for s in states:
        r._pose_scene(s)
        for sk in (*r.person_meshes.values(), *r.luggage_meshes.values()):
            sk.upload()
        r.scene.set_pose(node, M @ pose @ np.diag([1.0, -1.0, 1.0, 1.0]))
        try:
            r.renderer.render(r.scene, flags=pr.RenderFlags.FLAT)
        finally:
            r.scene.set_pose(node, pose)
    n = len(states)
    return {
        "cpu_ms_per_frame": 1000 * (time.process_time() - c0) / n,
        "frames_per_s": n / (time.perf_counter() - t0),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--people", type=int, default=160)
    ap.add_argument("--frames", type=int, default=50)
    ap.add_argument("--look", choices=["plain", "varied"], default="varied")
    ap.add_argument("--reflection", action="store_true")
    ap.add_argument("--render-profile", choices=["default", "fast"], default="default")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    res = measure(a.people, a.frames, a.look, a.reflection, a.render_profile)
    text = json.dumps(res, indent=2)
    print(text)
    if a.json:
        a.json.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
