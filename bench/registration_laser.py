"""Registration from the scans alone on laser datasets: per-laser error and wall time.

``python -m bench.registration_laser DATASET... [--windows N] [--window-s S]`` fits each
dataset's backgrounds as the laser pipeline does, runs
:func:`pipeline.laser.registration.register_lasers` (no pose prior) and prints one JSON
line per dataset: scene, seed, per-laser translation (m) and yaw (deg) errors of the
poses relative to the anchor laser, whether the estimate is confident, the seconds of
scans it read, and the wall time of the background fit and of the registration (s).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from contracts.io import read_manifest
from pipeline.laser.registration import register_lasers
from pipeline.laser.run import LaserPipelineConfig, _fit_backgrounds
from pipeline.laser.scans import laser_infos


def measure(dataset: Path, windows: int, window_s: float) -> dict[str, Any]:
    """One dataset's registration errors and wall times (see module docstring)."""
    manifest = read_manifest(dataset)
    infos = laser_infos(dataset)
    t0 = time.perf_counter()
    backgrounds = _fit_backgrounds(infos, LaserPipelineConfig())
    t1 = time.perf_counter()
    used = [(i, b) for i, b in zip(infos, backgrounds, strict=True) if b is not None]
    _, rep = register_lasers(
        [i for i, _ in used], [b for _, b in used], n_windows=windows, window_s=window_s
    )
    t2 = time.perf_counter()
    return {
        "dataset": str(dataset),
        "scenario": manifest.get("scenario"),
        "seed": manifest.get("seed"),
        "duration_s": manifest.get("duration_s"),
        "seconds_of_scans": rep["seconds_of_scans"],
        "confident": rep["confident"],
        "lasers": {
            la["name"]: [round(la["translation_error_m"], 4), round(la["yaw_error_deg"], 3)]
            for la in rep["lasers"]
        },
        "max_translation_error_m": rep["max_translation_error_m"],
        "max_yaw_error_deg": rep["max_yaw_error_deg"],
        "people_support": {"-".join(p["pair"]): p["people"]["support"] for p in rep["pairs"]},
        "background_wall_s": round(t1 - t0, 2),
        "registration_wall_s": round(t2 - t1, 2),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("datasets", nargs="+", type=Path)
    ap.add_argument("--windows", type=int, default=LaserPipelineConfig().registration_windows)
    ap.add_argument("--window-s", type=float, default=LaserPipelineConfig().registration_window_s)
    args = ap.parse_args(argv)
    for ds in args.datasets:
        print(json.dumps(measure(ds, args.windows, args.window_s)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
