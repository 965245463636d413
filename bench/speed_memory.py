"""Memory of dataset generation (part of ``make bench-speed``: ``bench/speed.py``).

Peak resident memory of ``vigil generate`` at two session lengths, to show whether memory
grows with the simulated duration (issue 13.4 asks that it not):

* ``courtyard --no-render`` (truth and laser scans) for 600 s and 3600 s;
* rendered ``pets-s1`` (frames, masks, box truth; two render processes) for 20 s and 60 s.

Each run is a fresh ``python -m bench.cli generate …`` subprocess. Two numbers per run:

* ``peak_rss_mb``: the largest single process (its ``VmHWM``, the kernel's high-water
  mark, last sampled up to ``poll_s`` before it ended; not ``ru_maxrss``, which counts the
  pages a child shared with a large parent before its ``exec``);
* ``peak_tree_rss_mb``: the largest sum of the resident sets of the whole process tree
  (the CLI and its render workers), sampled every ``poll_s`` from ``/proc``.

With ``--trace`` it runs the generator in this process under :mod:`tracemalloc` and prints
what grew between a quarter and nine tenths of the simulation loop (Python allocations only; numpy
arrays included). Usage::

    .venv/bin/python bench/speed_memory.py [--quick] [--out FILE.json]
    .venv/bin/python bench/speed_memory.py --trace pets-s1 --duration 40 [--workers 1]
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

__all__ = ["generate_rss", "memory_flatness", "trace_growth"]

#: (scenario, render, durations default, durations --quick)
RUNS = (
    ("courtyard", False, (600.0, 3600.0), (300.0, 1800.0)),
    ("pets-s1", True, (20.0, 60.0), (10.0, 30.0)),
)


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def _tree_sample(root: int) -> tuple[int, dict[int, int]]:
    """(sum of VmRSS, {pid: VmHWM}) in kB over ``root`` and its descendants, from ``/proc``."""
    parent: dict[int, int] = {}
    mem: dict[int, tuple[int, int]] = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as fh:
                stat = fh.read()
            with open(f"/proc/{d}/status") as fh:
                fields = dict(ln.split(":", 1) for ln in fh if ln.startswith(("VmRSS", "VmHWM")))
        except (OSError, ValueError):
            continue  # gone meanwhile
        # the command name may hold spaces and parentheses: fields start after the last ')'
        parent[int(d)] = int(stat.rsplit(")", 1)[1].split()[1])
        if fields:  # kernel threads have none
            mem[int(d)] = (int(fields["VmRSS"].split()[0]), int(fields["VmHWM"].split()[0]))
    tree, frontier = {root}, [root]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent.items() if pp == p and c not in tree]
        tree.update(kids)
        frontier.extend(kids)
    present = [p for p in tree if p in mem]
    return sum(mem[p][0] for p in present), {p: mem[p][1] for p in present}


def generate_rss(
    scenario: str, duration: float, render: bool, out: Path, workers: int = 2, poll_s: float = 0.2
) -> dict[str, Any]:
    """Run ``vigil generate SCENARIO --duration D [--no-render]`` in a subprocess and
    measure its memory (module docstring); the dataset goes to ``out``."""
    cmd = [sys.executable, "-m", "bench.cli", "generate", scenario, "--out", str(out)]
    cmd += ["--duration", f"{duration:g}", "--workers", str(workers)]
    if not render:
        cmd.append("--no-render")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    l0, t0 = _load(), time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    peak_tree, hwm = 0, {}
    while proc.poll() is None:
        tree_kb, seen = _tree_sample(proc.pid)
        peak_tree = max(peak_tree, tree_kb)
        hwm.update(seen)
        time.sleep(poll_s)
    err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {err[-500:]}")
    return {
        "scenario": scenario,
        "duration_s": duration,
        "render": render,
        "workers": workers,
        "wall_s": time.perf_counter() - t0,
        "peak_rss_mb": max(hwm.values(), default=0) / 1024,
        "peak_tree_rss_mb": peak_tree / 1024,
        "load": [l0, _load()],
    }


def memory_flatness(work: Path, quick: bool = False) -> dict[str, Any]:
    """Every run of :data:`RUNS` at its two durations; per scenario the growth of the
    peaks from the short to the long session (``long / short - 1``)."""
    out: dict[str, Any] = {}
    for scenario, render, full, short in RUNS:
        runs = [
            generate_rss(scenario, d, render, work / f"mem-{scenario}-{d:g}")
            for d in (short if quick else full)
        ]
        a, b = runs
        out[scenario] = {
            "runs": runs,
            "growth_peak_rss": b["peak_rss_mb"] / a["peak_rss_mb"] - 1,
            "growth_peak_tree_rss": b["peak_tree_rss_mb"] / a["peak_tree_rss_mb"] - 1,
        }
    return out


def trace_growth(scenario: str, duration: float, workers: int = 1, top: int = 12) -> list[str]:
    """Run the generator in this process under :mod:`tracemalloc`; the ``top`` allocation
    sites that grew most between a quarter and nine tenths of the simulation loop (Python
    allocations, numpy arrays included; not what native libraries allocate)."""
    import tracemalloc

    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve(scenario)
    snaps: list[Any] = []

    def progress(done: int, total: int) -> None:
        if done in (max(1, total // 4), max(2, total * 9 // 10)):
            snaps.append(tracemalloc.take_snapshot())

    tracemalloc.start(6)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            generate(spec, Path(tmp) / "ds", duration=duration, workers=workers, progress=progress)
    finally:
        tracemalloc.stop()
    lines = []
    for st in snaps[1].compare_to(snaps[0], "traceback")[:top]:
        where = " <- ".join(f"{Path(f.filename).name}:{f.lineno}" for f in st.traceback[::-1][:4])
        lines.append(f"{st.size_diff / 2**20:+8.2f} MB {st.count_diff:+8d} blocks  {where}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="half the session lengths")
    ap.add_argument("--out", type=Path, help="write the JSON here")
    ap.add_argument("--trace", metavar="SCENARIO", help="tracemalloc growth of one rendered run")
    ap.add_argument("--duration", type=float, default=40.0, help="with --trace, s")
    ap.add_argument("--workers", type=int, default=1, help="with --trace: render processes")
    args = ap.parse_args(argv)
    if args.trace:
        print("\n".join(trace_growth(args.trace, args.duration, args.workers)))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        res = memory_flatness(Path(tmp), args.quick)
    text = json.dumps(res, indent=2)
    if args.out:
        args.out.write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
