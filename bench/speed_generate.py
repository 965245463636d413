"""Speed benchmark of dataset generation (run: ``make bench-speed``).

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
import tempfile
import time
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=150, help="frames to render per measurement")
    ap.add_argument("--clip", type=float, default=20.0, help="seconds of pets-s7 to generate")
    ap.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = ap.parse_args()

    from scenarios.registry import resolve
    from sim.camera import PinholeCamera
    from sim.generate import generate
    from sim.render import CameraRenderer, encode_jpeg, encode_png
    from sim.simulate import Simulation

    results: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        spec, _ = resolve("pets-s1")
        t0 = time.perf_counter()
        generate(spec, Path(tmp) / "s1", seed=0, render=False)
        dt = time.perf_counter() - t0
        results["truth_only_pets_s1_s"] = dt
        results["truth_only_realtime_factor"] = spec.duration / dt
        print(
            f"truth-only pets-s1 ({spec.duration:.0f} s simulated): {dt:.2f} s wall, "
            f"{spec.duration / dt:.0f}x real time"
        )

        spec7, _ = resolve("pets-s7")
        sim = Simulation(spec7, seed=0)
        cam = PinholeCamera.from_spec(spec7.sensors.cameras[0])
        r = CameraRenderer(cam, sim, noise_sigma=spec7.sensors.cameras[0].noise_sigma)
        start = int(78 * spec7.tick_hz)  # the busiest stretch: owner, passers-by, group
        states = [s for s in sim.ticks() if start <= s.tick < start + args.frames]
        n_people = np.mean([len(s.persons) for s in states])
        for s in states[:5]:
            r.render(s, s.tick, with_mask=False)
        t0 = time.perf_counter()
        for s in states:
            fr = r.render(s, s.tick, with_mask=False)
        lit = len(states) / (time.perf_counter() - t0)
        t0 = time.perf_counter()
        for s in states:
            fr = r.render(s, s.tick, with_mask=False)
            encode_jpeg(fr.rgb, 85)
        lit_jpeg = len(states) / (time.perf_counter() - t0)
        t0 = time.perf_counter()
        for s in states:
            fr = r.render(s, s.tick, with_mask=True)
            encode_jpeg(fr.rgb, 85)
            encode_png(fr.mask)
        full = len(states) / (time.perf_counter() - t0)
        r.close()
        results.update(
            {
                "render_lit_noise_fps": lit,
                "render_plus_jpeg_fps": lit_jpeg,
                "render_jpeg_masks_fps": full,
                "people_in_view": float(n_people),
            }
        )
        print(f"render 720x576, {n_people:.1f} people, lighting+shadows+noise: {lit:.1f} frames/s")
        print(f"  + JPEG encoding: {lit_jpeg:.1f} frames/s")
        print(f"  + segmentation pass and mask PNG: {full:.1f} frames/s")

        for workers in (1, 2):
            t0 = time.perf_counter()
            _, summary = generate(
                spec7,
                Path(tmp) / f"s7w{workers}",
                seed=0,
                render=True,
                duration=args.clip,
                workers=workers,
            )
            dt = time.perf_counter() - t0
            n = summary["frames"][0]
            results[f"generate_rendered_fps_workers{workers}"] = n / dt
            print(
                f"rendered generation of pets-s7 ({n} frames, {workers} render process"
                f"{'es' if workers > 1 else ''}): {n / dt:.1f} frames/s end to end"
            )
    results["cpu_count"] = float(os.cpu_count() or 0)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
