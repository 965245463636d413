"""Next-interaction prediction pooled over recordings, with bootstrap intervals (issue 17, 5).

The paper's Fig. 6: recall and precision of predicting whether two people's next
activities will be an interaction, given the last ``h`` activities of each. One
recording gives few pairs of persons; this pools the ``prediction.pairs`` of the
``activity.json`` of several laser runs (each run: Markov models learned in its first
half, tested on its second, and the other way round with ``prediction.folds = 2``;
:func:`pipeline.activity.run.run_activity`) and bootstraps
over the pooled pairs (:func:`pipeline.activity.interactions.bootstrap_prediction`:
1000 resamples, seed 0, 95 % percentile intervals). A pair is two persons of one
recording whose aligned test sequences are longer than the shortest history. Both inputs
of a run are pooled separately: the pipeline's tracks (``tracks``, persons = tracks
re-identified by their desk) and the truth trajectories (``truth``, the upper bound).

Usage::

    .venv/bin/python -m bench.prediction RUNDIR [RUNDIR ...] --out bench/results/prediction
    # --datasets DS ... --work DIR runs the laser pipeline first (RUNDIR = DIR/<name>)
    # --refresh recomputes activity.json from the run's tracks (activity stage only),
    # --history 1-13 with it evaluates those history lengths

Writes ``OUT.json`` (per run and pooled, per input and history length: counts,
recall / precision and intervals) and ``OUT.md`` (the tables).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from contracts import paths
from contracts.io import read_json, write_run_json
from pipeline.activity.config import ActivityConfig, activity_config
from pipeline.activity.interactions import bootstrap_prediction, bootstrap_rows, pair_clusters
from pipeline.config_model import override

__all__ = ["main", "pool_prediction", "refresh_activity"]

SOURCES = ("tracks", "truth")


def refresh_activity(run: Path, changes: dict[str, Any] | None = None) -> None:
    """Recompute ``RUN/activity.json`` from the run's tracks (and the truth trajectories
    for the ``truth`` part, if present) with the current activity code and the run's
    activity config, with ``changes`` (nested overrides) applied (the laser stages are
    not rerun)."""
    from pipeline.activity.run import environment_kind, run_activity, truth_tracks
    from pipeline.laser.run import read_tracks

    doc = read_json(run / paths.RUN)
    ds = Path(doc["dataset"])
    act = read_json(run / paths.ACTIVITY)
    cfg = activity_config((doc.get("config") or {}).get("activity_config") or {})
    if changes:
        cfg = override(cfg, changes, "activity")
    span = tuple(act["tracks"]["session"])
    env = environment_kind(ds, cfg)
    new = {"tracks": run_activity(read_tracks(run / paths.TRACKS_GROUND), cfg, environment=env,
                                  session=span)}  # fmt: skip
    new["tracks"]["source"] = act["tracks"].get("source", paths.TRACKS_GROUND)
    if "truth" in act:
        tcfg = dataclasses.replace(
            cfg, prediction=dataclasses.replace(cfg.prediction, sequences="track")
        )
        new["truth"] = run_activity(truth_tracks(ds), tcfg, environment=env, session=span)
        new["truth"]["source"] = act["truth"].get("source")
    write_run_json(run / paths.ACTIVITY, new)


def _run_entry(run: Path, source: str) -> dict[str, Any] | None:
    act = read_json(run / paths.ACTIVITY).get(source)
    if not act or not act.get("prediction"):
        return None
    pred = act["prediction"]
    if "pairs" not in pred:
        raise SystemExit(f"{run / paths.ACTIVITY}: prediction.pairs missing (rerun with --refresh)")
    return {
        "run": str(run),
        "dataset": Path(str(read_json(run / paths.RUN).get("dataset", ""))).name or None,
        "history_lengths": list(act["config"]["prediction"]["history_lengths"]),
        "n_models": pred.get("n_models"),
        "n_persons": pred.get("n_persons"),
        "n_pairs": pred.get("n_pairs"),
        "pairs": pred["pairs"],
    }


def pool_prediction(
    entries: Sequence[dict[str, Any]], config: ActivityConfig | None = None
) -> dict[str, Any]:
    """Pool the pairs of several runs and bootstrap over them.

    Args:
        entries: per run ``{history_lengths, pairs: [{counts: (H, 4)}]}`` (same ``H``).
        config: the bootstrap settings (``prediction.bootstrap_*``).
    """
    pc = (config or ActivityConfig()).prediction
    hist = entries[0]["history_lengths"] if entries else list(pc.history_lengths)
    for e in entries:
        if e["history_lengths"] != hist:
            raise SystemExit(f"{e['run']}: history lengths {e['history_lengths']} != {hist}")
    pairs = [
        {**p, "unit": [e["run"], p.get("persons", i)]}
        for e in entries
        for i, p in enumerate(e["pairs"])
    ]
    # the folds of one pair of persons of one run are one resampling unit
    counts = pair_clusters(pairs, len(hist), key="unit")
    b = bootstrap_prediction(
        counts, hist, n_resamples=pc.bootstrap_resamples, seed=pc.bootstrap_seed,
        level=pc.bootstrap_level,
    )  # fmt: skip
    return {
        "n_runs": len(entries),
        "n_pairs": len(pairs),
        "n_person_pairs": int(counts.shape[0]),
        "bootstrap": {
            "unit": "pair of persons of a run (its folds together)",
            "n_resamples": pc.bootstrap_resamples,
            "seed": pc.bootstrap_seed,
            "level": pc.bootstrap_level,
        },
        "by_history": bootstrap_rows(b, counts),
    }


def _fmt(v: float | None, ci: Sequence[float | None]) -> str:
    if v is None:
        return "–"
    lo, hi = ci
    return f"{v:.2f} [{lo:.2f}, {hi:.2f}]" if lo is not None and hi is not None else f"{v:.2f}"


def _markdown(doc: dict[str, Any]) -> str:
    lines = [
        "# Next-interaction prediction, pooled (paper Fig. 6)",
        "",
        "Markov models learned in one half of each recording, tested on the other (both",
        "ways: 2-fold cross-validation); pairs of persons (per fold) pooled over the runs;",
        "95 % bootstrap intervals over pairs of persons (the two folds of a pair together)",
        f"({doc['pooled']['tracks']['bootstrap']['n_resamples']} resamples, seed "
        f"{doc['pooled']['tracks']['bootstrap']['seed']}). Windows: predictions made (one per",
        "history window of a pair); pairs interacting / predicted: pairs of persons with at",
        "least one true / predicted next interaction. Intervals are over pairs: when one pair",
        "makes every prediction, the precision interval collapses to that pair's precision.",
        "",
        "Runs: " + ", ".join(str(r["dataset"]) for r in doc["runs"]["tracks"]),
        "",
    ]
    for src in SOURCES:
        pooled = doc["pooled"].get(src)
        if not pooled:
            continue
        what = "pipeline tracks (persons re-identified by desk)" if src == "tracks" else (
            "truth trajectories (upper bound)")  # fmt: skip
        per_run = ", ".join(f"{r['dataset']}: {r['n_pairs']}" for r in doc["runs"][src])
        lines += [
            f"## {what}: {pooled['n_pairs']} pairs × folds, {pooled['n_person_pairs']} "
            f"pairs of persons ({per_run})",
            "",
            "| h | windows | pairs | pairs interacting / predicted | TP | FP | FN "
            "| recall [95 % CI] | precision [95 % CI] |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in pooled["by_history"]:
            lines.append(
                f"| {r['history_length']} | {r['n_predictions']} | "
                f"{r['n_pairs_with_predictions']} | {r['n_pairs_interacting']} / "
                f"{r['n_pairs_predicted']} | {r['tp']} | {r['fp']} | {r['fn']} | "
                f"{_fmt(r['recall'], r['recall_ci'])} | {_fmt(r['precision'], r['precision_ci'])} |"
            )
        lines.append("")
    return "\n".join(lines)


def _run_pipeline(dataset: Path, work: Path) -> Path:
    out = work / dataset.name
    if not (out / paths.ACTIVITY).is_file():
        cmd = [sys.executable, "-m", "bench.cli", "run", str(dataset), "--out", str(out), "--force"]
        subprocess.run(cmd, check=True)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m bench.prediction", description=__doc__.split("\n")[0]
    )
    ap.add_argument("runs", nargs="*", type=Path, help="laser run directories")
    ap.add_argument("--datasets", nargs="*", type=Path, default=[], help="run these first")
    ap.add_argument("--work", type=Path, default=Path("/tmp/vigil-prediction"))
    ap.add_argument("--refresh", action="store_true", help="recompute activity.json first")
    ap.add_argument(
        "--history", help="with --refresh: history lengths A-B (default: the run's, 7-13)"
    )
    ap.add_argument("--out", type=Path, default=Path("bench/results/prediction"))
    args = ap.parse_args(argv)
    runs = list(args.runs) + [_run_pipeline(d, args.work) for d in args.datasets]
    if not runs:
        ap.error("give run directories or --datasets")
    for r in runs:
        if not (r / paths.ACTIVITY).is_file():
            print(f"{r / paths.ACTIVITY}: missing (not a laser run with activity)", file=sys.stderr)
            return 2
        if args.refresh:
            changes = None
            if args.history:
                lo, _, hi = args.history.partition("-")
                hs = list(range(int(lo), int(hi or lo) + 1))
                changes = {"prediction": {"history_lengths": hs}}
            refresh_activity(r, changes)
    doc: dict[str, Any] = {"runs": {}, "pooled": {}}
    for src in SOURCES:
        entries = [e for r in runs if (e := _run_entry(r, src)) is not None]
        # the dataset name, not the run's local path, goes to the results
        doc["runs"][src] = [
            {k: v for k, v in e.items() if k not in ("pairs", "run")} for e in entries
        ]
        if entries:
            doc["pooled"][src] = pool_prediction(entries)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    args.out.with_suffix(".md").write_text(_markdown(doc) + "\n")
    print(_markdown(doc))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
