"""Waist-height vs leg-level laser tracking on the same scene and seed (issue 17 item 6).

Usage::

    .venv/bin/python -m bench.legs_compare \\
        --waist /work/data/corridor-s6-1800 --legs /work/data/corridor-legs-s6-1800 \\
        [--runs /tmp/legs-compare] [--out bench/results/legs] [--also-legs-on-waist]

The two datasets must be the same scenario family and seed and duration (``corridor`` and
``corridor-legs``: the same people on the same paths, only the scan plane differs, 0.9 m
against 0.3 m; checked from the manifests). Each cell runs the laser pipeline
(:func:`pipeline.laser.run.run_laser`, activity modelling off: only tracks are compared)
with one people model (``tracker_model``) and scores its tracks with the laser scorer
(:func:`bench.score_laser.score_laser_run`, as ``vigil score``: CLEAR-MOT / IDF1 at
0.5 m, people hit by fewer than 3 beams are don't-care):

* ``waist`` tracker on the waist-height scans (the paper's model, what vigil runs);
* ``legs`` tracker (:mod:`pipeline.laser.legs`, leg pairing) on the leg-level scans;
* ``waist`` tracker on the leg-level scans (how the one-blob model fails on two legs);
* with ``--also-legs-on-waist``, the ``legs`` tracker on the waist-height scans.

Writes ``OUT.json`` (every cell: dataset, manifest sha256, tracking metrics, the run's
wall and CPU seconds — CPU is the better measure on a shared machine) and ``OUT.md`` (a
table). Cells run one after the other in this process.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from contracts.errors import VigilError  # noqa: E402

__all__ = ["compare", "main", "markdown"]

_KEYS = ("MOTA", "IDF1", "MOTP", "FP", "FN", "IDSW", "GT", "n_track_ids", "n_truth_ids")


def _manifest(ds: Path) -> tuple[dict[str, Any], str]:
    path = ds / "manifest.json"
    if not path.is_file():
        raise VigilError("not a complete dataset (no manifest.json)", file=ds)
    raw = path.read_bytes()
    return json.loads(raw), hashlib.sha256(raw).hexdigest()


def _check_pair(waist: Path, legs: Path) -> dict[str, Any]:
    """Same scene family, seed and duration; returns both manifests' identities."""
    mw, hw = _manifest(waist)
    ml, hl = _manifest(legs)
    for key in ("seed", "duration_s"):
        if mw.get(key) != ml.get(key):
            raise VigilError(
                f"{key} differs: {mw.get(key)!r} (waist) vs {ml.get(key)!r} (legs)",
                file=legs / "manifest.json",
            )
    if ml.get("scenario") != f"{mw.get('scenario')}-legs":
        raise VigilError(
            f"scenario {ml.get('scenario')!r} is not the leg-level {mw.get('scenario')!r}-legs",
            file=legs / "manifest.json",
        )
    return {
        "waist": {"dataset": str(waist), "scenario": mw.get("scenario"), "sha256": hw},
        "legs": {"dataset": str(legs), "scenario": ml.get("scenario"), "sha256": hl},
        "seed": mw.get("seed"),
        "duration_s": mw.get("duration_s"),
    }


def _cell(ds: Path, model: str, run_dir: Path) -> dict[str, Any]:
    """Run the pipeline with ``tracker_model`` = ``model`` on ``ds``; score the tracks."""
    from bench.score_laser import score_laser_run
    from pipeline.laser.run import run_laser

    cpu0, wall0 = time.process_time(), time.perf_counter()
    run_laser(ds, run_dir, {"tracker_model": model, "activity": False})
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    scores = score_laser_run(run_dir)
    tr = scores["tracking"]
    return {
        "dataset": str(ds),
        "tracker_model": model,
        "run": str(run_dir),
        **{k: tr.get(k) for k in _KEYS},
        "tracking_s": scores.get("timing", {}).get("stages_s", {}).get("tracking_s"),
        "run_wall_s": wall,
        "run_cpu_s": cpu,
    }


def compare(waist: Path, legs: Path, runs: Path, *, legs_on_waist: bool = False) -> dict[str, Any]:
    """The comparison document (see module docstring)."""
    doc = _check_pair(waist, legs)
    plan = [("waist", waist, "waist"), ("legs", legs, "legs"), ("waist", legs, "legs")]
    if legs_on_waist:
        plan.append(("legs", waist, "waist"))
    doc["cells"] = []
    for model, ds, height in plan:
        cell = _cell(ds, model, runs / f"{model}-on-{height}")
        cell["scan_height"] = height
        doc["cells"].append(cell)
        print(
            f"{model} tracker on {height} scans: MOTA {cell['MOTA']:.3f} IDF1 {cell['IDF1']:.3f}",
            flush=True,
        )
    return doc


def _f(v: Any, digits: int = 3) -> str:
    return "—" if v is None else (f"{v:.{digits}f}" if isinstance(v, float) else str(v))


def markdown(doc: dict[str, Any]) -> str:
    """The comparison as a markdown table."""
    w, lg = doc["waist"], doc["legs"]
    lines = [
        "# Waist-height vs leg-level laser tracking (same scene, same seed)",
        "",
        "Regenerate: `.venv/bin/vigil generate SCENE --seed N --duration S --no-render "
        "--out DIR` for both scenes, then `.venv/bin/python -m bench.legs_compare --waist "
        "DIR_WAIST --legs DIR_LEGS` (see `bench/legs_compare.py`).",
        "",
        f"Scene `{w['scenario']}` / `{lg['scenario']}`, seed {doc['seed']}, "
        f"{_f(doc['duration_s'], 0)} s; manifests {w['sha256'][:12]} / {lg['sha256'][:12]}. "
        "CLEAR-MOT at 0.5 m; people hit by < 3 beams are don't-care.",
        "",
        "| tracker | scans | MOTA | IDF1 | MOTP m | FP | FN | IDSW | GT | tracks | truth ids "
        "| run CPU s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in doc["cells"]:
        h = "0.3 m (legs)" if c["scan_height"] == "legs" else "waist"
        lines.append(
            f"| {c['tracker_model']} | {h} | {_f(c['MOTA'])} | {_f(c['IDF1'])} | "
            f"{_f(c['MOTP'])} | {c['FP']} | {c['FN']} | {c['IDSW']} | {c['GT']} | "
            f"{c['n_track_ids']} | {c['n_truth_ids']} | {_f(c['run_cpu_s'], 1)} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--waist", type=Path, required=True, help="waist-height dataset")
    ap.add_argument("--legs", type=Path, required=True, help="the same seed at leg level")
    ap.add_argument("--runs", type=Path, default=Path("/tmp/legs-compare"), help="run dirs")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "legs")
    ap.add_argument("--also-legs-on-waist", action="store_true")
    args = ap.parse_args(argv)
    try:
        doc = compare(args.waist, args.legs, args.runs, legs_on_waist=args.also_legs_on_waist)
    except VigilError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(doc, indent=2) + "\n")
    args.out.with_suffix(".md").write_text(markdown(doc))
    print(f"written {args.out.with_suffix('.json')} and {args.out.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
