"""Speed and peak memory of the laser pipeline (goal: 3.5-h courtyard ≤ 30 s wall, ≤ 1 GB).

Usage::

    .venv/bin/python bench/speed_laser_pipeline.py DATASET [DATASET ...] [--json FILE]
        [--no-truth] [--in-process]
    .venv/bin/python bench/speed_laser_pipeline.py --generate DIR [--duration 12600] [--seed 3]

Runs ``vigil run DATASET`` (tracking + activity modelling, with the truth upper bound
as ``vigil run`` does; ``--no-truth`` leaves it out) in a child process per dataset and
reports its wall time, CPU time and peak resident memory (``ru_maxrss`` of the child
from ``wait4``: the pipeline's own high-water mark, imports included), the 1-minute load
average before and after (the machine may be shared: at load above the core count the
wall time grows, CPU time and memory do not), the per-stage seconds and resident
high-water marks of ``timing.json``, and — when the session is shorter than 3.5 h — a
linear extrapolation of the times to 12,600 s, marked as such. Given two or more
datasets (e.g. 30 min and 3.5 h of one scene) it also reports the growth of the peak
memory from the shortest to the longest session: the pipeline streams scans and tracks,
so it should be near zero. ``--code DIR`` runs another vigil checkout (e.g. main, to
compare before and after). ``--in-process`` times :func:`pipeline.laser.run.run_laser`
in this process instead (no peak memory; what ``bench/speed.py`` uses for its short
session). ``--generate`` first generates ``courtyard`` (not timed).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

__all__ = ["boundedness", "main", "measure", "measure_cli"]

TARGET_S = 30.0
TARGET_RSS_MB = 1024.0
SESSION_S = 12_600.0


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def _summary(doc: dict[str, Any], out: Path, wall: float, cpu: float | None) -> dict[str, Any]:
    """Report keys shared by both ways of running: session, steps, tracks, stages, ×real
    time and the 3.5-h extrapolation of ``wall`` and ``cpu`` (s)."""
    timing = json.loads((out / "timing.json").read_text())
    span = doc["t_span"][1] - doc["t_span"][0] if doc.get("t_span") else 0.0
    scale = SESSION_S / span if span > 0 else float("nan")
    report = {
        "session_s": span,
        "steps": doc["steps"],
        "tracks": doc["n_tracks"],
        "wall_s": wall,
        "cpu_s": cpu,
        "x_real_time": span / wall if wall > 0 else None,
        "stages_s": timing["stages_s"],
        "stages_peak_rss_mb": timing.get("stages_peak_rss_mb"),
        "target_s": TARGET_S,
        "extrapolated": span < SESSION_S - 1.0,
        "wall_s_for_3_5_h": wall * scale,
        "cpu_s_for_3_5_h": cpu * scale if cpu is not None else None,
    }
    report["met_wall"] = report["wall_s_for_3_5_h"] <= TARGET_S
    report["met_cpu"] = cpu is not None and report["cpu_s_for_3_5_h"] <= TARGET_S
    return report


def measure(dataset: Path, out: Path | None = None) -> dict[str, Any]:
    """Time :func:`pipeline.laser.run.run_laser` in this process on ``dataset`` (run
    directory ``out``, else a temporary one; without the truth upper bound): wall and
    CPU s, per stage, ×real time, and the 3.5-h extrapolation."""
    from pipeline.laser.run import run_laser

    out = out or Path(tempfile.mkdtemp(prefix="vigil-speed-laser-"))
    l0 = _load()
    cpu0, wall0 = time.process_time(), time.perf_counter()
    doc = run_laser(dataset, out, {"activity_truth_upper_bound": False})
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    report = {"dataset": str(Path(dataset).absolute()), "how": "in-process, no truth"}
    report.update(_summary(doc, out, wall, cpu))
    report["load"] = [l0, _load()]
    return report


def measure_cli(
    dataset: Path, out: Path | None = None, truth: bool = True, code: Path = ROOT
) -> dict[str, Any]:
    """``vigil run dataset --out out`` in a child process: wall, CPU (user + system) and
    peak RSS (MB) of the child, load before/after, stages (see module docstring).
    ``code``: the vigil checkout to run (default this one; another to compare)."""
    out = out or Path(tempfile.mkdtemp(prefix="vigil-speed-laser-")) / "run"
    cmd = [sys.executable, "-m", "bench.cli", "--quiet", "run", str(dataset)]
    cmd += ["--out", str(out), "--force"]
    cfg_file = None
    if not truth:
        cfg_file = out.parent / f"{out.name}-config.json"
        cfg_file.parent.mkdir(parents=True, exist_ok=True)
        cfg_file.write_text(json.dumps({"activity_truth_upper_bound": False}))
        cmd += ["--config", str(cfg_file)]
    env = dict(os.environ, PYTHONPATH=str(code))
    l0 = _load()
    wall0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=code, env=env, stdout=subprocess.DEVNULL)
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - wall0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"vigil run {dataset} failed (exit {proc.returncode})")
    doc = json.loads((out / "run.json").read_text())
    report = {
        "dataset": str(Path(dataset).absolute()),
        "how": "vigil run (child process)" + ("" if truth else ", no truth upper bound"),
        "code": str(code),
        "seed": doc.get("seed"),
        "peak_rss_mb": ru.ru_maxrss / 1024.0,
        "target_rss_mb": TARGET_RSS_MB,
    }
    report.update(_summary(doc, out, wall, ru.ru_utime + ru.ru_stime))
    report["met_rss"] = report["peak_rss_mb"] <= TARGET_RSS_MB
    report["load"] = [l0, _load()]
    return report


def boundedness(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Peak memory of the longest session over the shortest one's (``growth``: relative)."""
    short = min(runs, key=lambda r: r["session_s"])
    long = max(runs, key=lambda r: r["session_s"])
    return {
        "short_s": short["session_s"],
        "long_s": long["session_s"],
        "short_peak_rss_mb": short["peak_rss_mb"],
        "long_peak_rss_mb": long["peak_rss_mb"],
        "growth": long["peak_rss_mb"] / short["peak_rss_mb"] - 1.0,
    }


def _print(report: dict[str, Any]) -> None:
    for r in report["runs"]:
        rss = f", peak RSS {r['peak_rss_mb']:.0f} MB" if "peak_rss_mb" in r else ""
        cpu = f", CPU {r['cpu_s']:.1f} s" if r.get("cpu_s") is not None else ""
        print(
            f"{r['dataset']}: {r['session_s']:.0f} s session, {r['wall_s']:.1f} s wall"
            f"{cpu}{rss}, load {r['load'][0]:.1f} → {r['load'][1]:.1f}; stages "
            + ", ".join(f"{k} {v:.1f}" for k, v in r["stages_s"].items())
        )
    b = report.get("boundedness")
    if b:
        print(
            f"peak RSS {b['short_s']:.0f} s → {b['long_s']:.0f} s: {b['short_peak_rss_mb']:.0f} → "
            f"{b['long_peak_rss_mb']:.0f} MB ({100 * b['growth']:+.1f} %)"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset", nargs="*", type=Path, help="laser dataset directories")
    ap.add_argument("--generate", type=Path, help="generate courtyard into this directory")
    ap.add_argument("--duration", type=float, default=SESSION_S, help="with --generate, s")
    ap.add_argument("--seed", type=int, default=3, help="with --generate")
    ap.add_argument("--out", type=Path, help="run directories go here (default: temporary)")
    ap.add_argument("--json", type=Path, help="also write the report here")
    ap.add_argument("--no-truth", action="store_true", help="without the truth upper bound")
    ap.add_argument("--in-process", action="store_true", help="run_laser in this process")
    ap.add_argument("--code", type=Path, default=ROOT, help="vigil checkout to run (compare)")
    args = ap.parse_args(argv)

    datasets = list(args.dataset)
    if args.generate is not None:
        from scenarios.registry import resolve
        from sim.generate import generate

        spec, _ = resolve("courtyard")
        t0 = time.perf_counter()
        dataset, _ = generate(
            spec, args.generate, seed=args.seed, duration=args.duration, render=False, force=True
        )
        print(f"generated {dataset} in {time.perf_counter() - t0:.0f} s (not timed)")
        datasets.append(Path(dataset))
    if not datasets:
        ap.error("give DATASET or --generate DIR")

    runs = []
    for k, ds in enumerate(datasets):
        out = args.out / f"run-{k}-{ds.name}" if args.out is not None else None
        if args.in_process:
            runs.append(measure(ds, out))
        else:
            runs.append(measure_cli(ds, out, truth=not args.no_truth, code=args.code.absolute()))
    report: dict[str, Any] = {"cpu_count": os.cpu_count(), "runs": runs}
    if len(runs) > 1 and not args.in_process:
        report["boundedness"] = boundedness(runs)
    _print(report)
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
