"""Speed of the laser pipeline alone on a long courtyard session (target: 3.5 h in < 60 s).

Usage::

    .venv/bin/python bench/speed_laser_pipeline.py DATASET [--out RUNDIR] [--json FILE]
    .venv/bin/python bench/speed_laser_pipeline.py --generate DIR [--duration 12600] [--seed 3]

Times :func:`pipeline.laser.run.run_laser` (background, pose estimation, tracking, activity
modelling; without the truth upper bound, without scoring) on an existing laser dataset,
or first generates ``courtyard`` with ``--generate`` (generation is not timed). Reports
wall time and this process's CPU time (the machine may be shared: CPU time is the
better measure of the pipeline's own cost), per stage, and — when the session is
shorter than 3.5 h — a linear extrapolation to 12,600 s, marked as such.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

__all__ = ["main", "measure"]

TARGET_S = 60.0
SESSION_S = 12_600.0


def measure(dataset: Path, out: Path | None = None) -> dict[str, Any]:
    """Time :func:`pipeline.laser.run.run_laser` on ``dataset`` (run directory ``out``, else a
    temporary one); wall and CPU s, per stage, ×real time, and the 3.5-h extrapolation."""
    from pipeline.laser.run import run_laser

    out = out or Path(tempfile.mkdtemp(prefix="vigil-speed-laser-"))
    cpu0, wall0 = time.process_time(), time.perf_counter()
    doc = run_laser(dataset, out, {"activity_truth_upper_bound": False})
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    timing = json.loads((out / "timing.json").read_text())
    span = doc["t_span"][1] - doc["t_span"][0] if doc.get("t_span") else 0.0
    scale = SESSION_S / span if span > 0 else float("nan")
    report = {
        "dataset": str(Path(dataset).absolute()),
        "session_s": span,
        "steps": doc["steps"],
        "tracks": doc["n_tracks"],
        "wall_s": wall,
        "cpu_s": cpu,
        "x_real_time": span / wall if wall > 0 else None,
        "stages_s": timing["stages_s"],
        "target_s": TARGET_S,
        "extrapolated": span < SESSION_S - 1.0,
        "wall_s_for_3_5_h": wall * scale,
        "cpu_s_for_3_5_h": cpu * scale,
    }
    report["met_wall"] = report["wall_s_for_3_5_h"] < TARGET_S
    report["met_cpu"] = report["cpu_s_for_3_5_h"] < TARGET_S
    return report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset", nargs="?", type=Path, help="laser dataset directory")
    ap.add_argument("--generate", type=Path, help="generate courtyard into this directory")
    ap.add_argument("--duration", type=float, default=SESSION_S, help="with --generate, s")
    ap.add_argument("--seed", type=int, default=3, help="with --generate")
    ap.add_argument("--out", type=Path, help="run directory (default: a temporary one)")
    ap.add_argument("--json", type=Path, help="also write the report here")
    args = ap.parse_args(argv)

    if args.generate is not None:
        from scenarios.registry import resolve
        from sim.generate import generate

        spec, _ = resolve("courtyard")
        t0 = time.perf_counter()
        dataset, _ = generate(
            spec, args.generate, seed=args.seed, duration=args.duration, render=False, force=True
        )
        print(f"generated {dataset} in {time.perf_counter() - t0:.0f} s (not timed)")
    elif args.dataset is not None:
        dataset = args.dataset
    else:
        ap.error("give DATASET or --generate DIR")

    report = measure(dataset, args.out)
    text = json.dumps(report, indent=2)
    print(text)
    if args.json is not None:
        args.json.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
