"""Speed benchmark of dataset generation (part of ``make bench-speed``: ``bench/speed.py``).

Prints, in one run:

* truth-only generation of the full ``pets-s1`` (s wall, real-time factor);
* camera rendering at 720×576 with lighting, shadows and noise (frames/s), and
  the same plus JPEG encoding, plus the segmentation pass and mask PNG;
* full rendered generation of a ``pets-s7`` clip (frames/s end to end).

Numbers depend on the machine; the README records the latest run on the
project's reference machine (2 cores, no GPU, Mesa llvmpipe).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

__all__ = ["generation_speed", "render_speed", "truth_only_speed"]


def truth_only_speed(scenario: str = "pets-s1") -> dict[str, float]:
    """Truth-only generation (``--no-render``) of the whole scenario: wall s, ×real time."""
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve(scenario)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        generate(spec, Path(tmp) / "ds", seed=0, render=False)
        dt = time.perf_counter() - t0
    return {"duration_s": spec.duration, "wall_s": dt, "x_real_time": spec.duration / dt}


def render_speed(
    frames: int = 150,
    scenario: str = "pets-s7",
    start_s: float = 78.0,
    profile: str = "default",
) -> dict[str, Any]:
    """Frames/s of one camera's :class:`~sim.render.CameraRenderer` (the generator's render
    path) over ``frames`` consecutive frames from ``start_s`` (pets-s7 at 78 s: the busiest
    stretch, owner, passers-by and a group): lit + soft shadows + noise, then + JPEG
    encoding, then + the segmentation pass and the mask PNG. Set-up is not counted.
    ``profile``: the render profile (:data:`sim.render_fast.PROFILES`). The box truth
    is not timed here (:func:`bench.speed_look.measure` times it)."""
    from scenarios.registry import resolve
    from sim.camera import PinholeCamera
    from sim.render import encode_jpeg, encode_png
    from sim.render_fast import make_renderer
    from sim.simulate import Simulation

    spec, _ = resolve(scenario)
    sim = Simulation(spec, seed=0, duration=start_s + frames / spec.tick_hz + 1.0)
    cs = spec.sensors.cameras[0]
    cam = PinholeCamera.from_spec(cs)
    r = make_renderer(profile, cam, sim, noise_sigma=cs.noise_sigma)
    start = int(start_s * spec.tick_hz)
    states = [s for s in sim.ticks() if start <= s.tick < start + frames]
    n_people = float(np.mean([len(s.persons) for s in states]))
    for s in states[:5]:
        r.render(s, s.tick, with_mask=False)

    cpu_ms: dict[str, float] = {}
    loads: dict[str, list[float]] = {}

    def timed(mask: bool, jpeg: bool) -> float:
        l0 = round(os.getloadavg()[0], 2)
        t0, c0 = time.perf_counter(), time.process_time()
        for s in states:
            fr = r.render(s, s.tick, with_mask=mask)
            if jpeg:
                encode_jpeg(fr.rgb, cs.jpeg_quality)
            if mask:
                encode_png(fr.mask)
        cpu_ms[f"mask{int(mask)}_jpeg{int(jpeg)}"] = 1000 * (time.process_time() - c0) / len(states)
        loads[f"mask{int(mask)}_jpeg{int(jpeg)}"] = [l0, round(os.getloadavg()[0], 2)]
        return len(states) / (time.perf_counter() - t0)

    out = {
        "scenario": scenario,
        "render_profile": profile,
        "start_s": start_s,
        "frames": len(states),
        "resolution": [cam.width, cam.height],
        "people_in_view": n_people,
        "lp_num_threads": os.environ.get("LP_NUM_THREADS"),
        "render_lit_noise_fps": timed(False, False),
        "render_plus_jpeg_fps": timed(False, True),
        "render_jpeg_masks_fps": timed(True, True),
        "cpu_ms_per_frame": cpu_ms,  # this process (llvmpipe's raster thread included)
        "load": loads,  # 1-min load average before and after each measurement
    }
    r.close()
    return out


def generation_speed(
    scenario: str = "pets-s7", clip: float = 20.0, workers: int = 1, out: Path | None = None
) -> dict[str, Any]:
    """Full rendered generation (simulate + render + masks + box truth + write) of the first
    ``clip`` s with ``workers`` render processes; the dataset is kept in ``out`` if given."""
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve(scenario)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        _, summary = generate(
            spec,
            out if out is not None else Path(tmp) / "ds",
            seed=0,
            render=True,
            duration=clip,
            workers=workers,
            force=True,
        )
        dt = time.perf_counter() - t0
    n = summary["frames"][0]
    return {"scenario": scenario, "duration_s": clip, "frames": n, "workers": workers,
            "wall_s": dt, "frames_per_s": n / dt}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=150, help="frames to render per measurement")
    ap.add_argument("--clip", type=float, default=20.0, help="seconds of pets-s7 to generate")
    ap.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = ap.parse_args()

    results: dict[str, float] = {}
    t = truth_only_speed("pets-s1")
    results["truth_only_pets_s1_s"] = t["wall_s"]
    results["truth_only_realtime_factor"] = t["x_real_time"]
    print(
        f"truth-only pets-s1 ({t['duration_s']:.0f} s simulated): {t['wall_s']:.2f} s wall, "
        f"{t['x_real_time']:.0f}x real time"
    )
    r = render_speed(args.frames)
    for k in ("render_lit_noise_fps", "render_plus_jpeg_fps", "render_jpeg_masks_fps"):
        results[k] = r[k]
    results["people_in_view"] = r["people_in_view"]
    n_people, lit = r["people_in_view"], r["render_lit_noise_fps"]
    print(f"render 720x576, {n_people:.1f} people, lighting+shadows+noise: {lit:.1f} frames/s")
    print(f"  + JPEG encoding: {r['render_plus_jpeg_fps']:.1f} frames/s")
    print(f"  + segmentation pass and mask PNG: {r['render_jpeg_masks_fps']:.1f} frames/s")
    for workers in (1, 2):
        g = generation_speed("pets-s7", args.clip, workers)
        results[f"generate_rendered_fps_workers{workers}"] = g["frames_per_s"]
        print(
            f"rendered generation of pets-s7 ({g['frames']} frames, {workers} render process"
            f"{'es' if workers > 1 else ''}): {g['frames_per_s']:.1f} frames/s end to end"
        )
    results["cpu_count"] = float(os.cpu_count() or 0)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
