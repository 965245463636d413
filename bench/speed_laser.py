"""Laser generation speed: rays/s, simulated seconds per wall second, raw rayTestBatch.

Usage::

    .venv/bin/python bench/speed_laser.py [--scenario courtyard] [--duration 600]
                                          [--caster analytic|pybullet|both] [--keep DIR]

For each caster it generates the scenario (truth + laser scans, the normal
``vigil generate`` path) into a temporary directory and prints the rays cast per
second of casting time, the simulated seconds per wall second of the whole run
(×real time), and the peak resident memory (``ru_maxrss``; run one caster per
process for a clean peak). Then it measures pybullet's raw ``rayTestBatch``
throughput on the same scene (the environment plus the people present at the
busiest scan tick, posed as kinematic bodies): batches of one scan of every laser
and batches of 16,383 rays, with ``numThreads`` 1 and 2.
"""

from __future__ import annotations

import argparse
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from scenarios.registry import resolve  # noqa: E402
from sim.generate import generate  # noqa: E402
from sim.laser import LaserModel  # noqa: E402


def run_generate(name: str, duration: float, caster: str, out: Path) -> dict[str, float]:
    spec, _ = resolve(name)
    t0 = time.perf_counter()
    _, summary = generate(
        spec, out, duration=duration, render=False, force=True, laser_caster=caster
    )
    wall = time.perf_counter() - t0
    tm = summary["timing"]
    rays = summary.get("laser_rays", 0)
    return {
        "wall_s": wall,
        "x_real_time": duration / wall,
        "rays": rays,
        "cast_s": tm.get("laser_s", 0.0),
        "rays_per_s": rays / max(tm.get("laser_s", 1e-9), 1e-9),
        "rays_per_wall_s": rays / wall,
        "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def raw_raytest(name: str, duration: float, seconds: float = 1.5) -> dict[str, float]:
    """pybullet rayTestBatch throughput on the scene at its busiest scan tick."""
    from sim.sensors import SimNeeds
    from sim.simulate import Simulation
    from sim.world import pb

    spec, _ = resolve(name)
    sim = Simulation(spec, duration=duration, pose_people=False)
    # busiest tick: most people present
    counts = np.zeros(sim.n_ticks, int)
    for plan in sim.plans.values():
        for a, b in plan.tick_visits():
            counts[a:b] += 1
    k_busy = int(counts.argmax())
    # pose (with pybullet bodies) at tick 0 and at the busiest tick only
    sim.needs = SimNeeds(pose=True, pose_strides=(max(k_busy, 1),), bodies=True)
    lasers = [LaserModel.from_spec(s) for s in spec.sensors.lasers]
    frm = np.concatenate([np.tile(m.origin(), (m.n_beams, 1)) for m in lasers])
    to = np.concatenate([m.origin() + m.directions() * m.range_max for m in lasers])
    out: dict[str, float] = {"people": float(counts[k_busy]), "t_busiest": k_busy * sim.dt}
    it = sim.ticks()
    for st in it:
        if st.tick == k_busy:
            world = sim.world
            assert world is not None
            ray = world.prepare_rays()
            big_f = np.tile(frm, (16_383 // len(frm) + 1, 1))[:16_383]
            big_t = np.tile(to, (16_383 // len(to) + 1, 1))[:16_383]
            for label, (f, t) in {
                "scan": (frm.tolist(), to.tolist()),
                "16383": (big_f.tolist(), big_t.tolist()),
            }.items():
                for threads in (1, 2):
                    n, t0 = 0, time.perf_counter()
                    while time.perf_counter() - t0 < seconds:
                        pb.rayTestBatch(f, t, numThreads=threads, physicsClientId=ray)
                        n += len(f)
                    out[f"rays_per_s_{label}_threads{threads}"] = n / (time.perf_counter() - t0)
            break
    it.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="courtyard")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--caster", default="both", choices=["analytic", "pybullet", "both"])
    ap.add_argument("--keep", type=Path, default=None, help="keep the dataset here")
    ap.add_argument("--no-raw", action="store_true", help="skip the raw rayTestBatch test")
    args = ap.parse_args()
    casters = ["analytic", "pybullet"] if args.caster == "both" else [args.caster]
    tmp = Path(tempfile.mkdtemp(prefix="vigil-laser-bench-"))
    try:
        for c in casters:
            out = args.keep if args.keep is not None else tmp / c
            r = run_generate(args.scenario, args.duration, c, out)
            print(
                f"{args.scenario} {args.duration:.0f} s, caster {c}: "
                f"{r['rays'] / 1e6:.2f} M rays in {r['cast_s']:.1f} s casting "
                f"-> {r['rays_per_s'] / 1e6:.2f} M rays/s ({r['rays_per_wall_s'] / 1e6:.2f} M/s "
                f"of wall time); whole run {r['wall_s']:.1f} s wall = "
                f"{r['x_real_time']:.1f}x real time; peak RSS {r['maxrss_mb']:.0f} MB",
                flush=True,
            )
            if args.keep is None:
                shutil.rmtree(out, ignore_errors=True)
        if not args.no_raw:
            raw = raw_raytest(args.scenario, min(args.duration, 3600.0))
            print(
                f"raw pybullet rayTestBatch on {args.scenario} "
                f"({raw['people']:.0f} people posed, t = {raw['t_busiest']:.1f} s): "
                + ", ".join(
                    f"{k.removeprefix('rays_per_s_')} {v / 1e6:.3f} M rays/s"
                    for k, v in raw.items()
                    if k.startswith("rays_per_s")
                )
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
