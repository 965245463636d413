"""Scene event types on the truth-fed oracle over many seeds: ``python -m bench.scene_oracle``.

For every scenario and seed: generate truth only (``--no-render``), run the oracle
(:func:`bench.oracle.run_from_truth`: the event layer fed true tracks; the scene event
types see every person in view, :mod:`bench.oracle_scene`) and score the scene event
types against the truth (:func:`pipeline.events.scoring.score_event_types`). Writes
``bench/results/scene_events_oracle.json`` and ``.md``: per scenario and type, truth
events, detected, missed, false and the worst |frame error| over the seeds, plus the
left-luggage events (matched, missed, false). The oracle is exact when every truth
event is detected with frame error 0 and nothing is false.

Usage: ``python -m bench.scene_oracle [--seeds N] [--first S] [--scenarios a,b,...]
[--out DIR]``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path
from typing import Any

from contracts.event_rules import SCENE_TYPES

RESULTS = Path(__file__).resolve().parent / "results"
DEFAULT_SCENARIOS = ("pets-s1", "pets-s2", "pets-s3", "pets-s4", "pets-s5", "pets-s6", "pets-s7")


def one_cell(scenario: str, seed: int, work: Path) -> dict[str, Any]:
    """Generate, run the oracle and score one (scenario, seed); returns the cell's scores."""
    from bench.heldout import oracle_config
    from bench.oracle import run_from_truth
    from pipeline.events.scoring import score_event_types, score_events
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, src = resolve(scenario)
    ds, _ = generate(spec, work / f"{scenario}-{seed}", seed=seed, render=False, force=True,
                     spec_source=str(src), lasers=False)  # fmt: skip
    run = work / f"{scenario}-{seed}-oracle"
    run_from_truth(ds, run, force=True, config=oracle_config())
    pred = json.loads((run / "events.json").read_text())
    truth = json.loads((Path(ds) / "truth" / "events.json").read_text())
    ll = score_events(pred, truth)
    return {
        "left_luggage": {"errors": [m["error_frames"] for m in ll["matched"]],
                         "missed": ll["missed"], "false": ll["false"]},
        "types": score_event_types(pred, truth, fps=float(truth.get("fps") or 25.0)),
    }  # fmt: skip


def summarise(cells: dict[str, dict[int, dict[str, Any]]]) -> dict[str, Any]:
    """Per scenario: left luggage and, per scene type, totals over the seeds."""
    out: dict[str, Any] = {}
    for scen, by_seed in cells.items():
        ll = [c["left_luggage"] for c in by_seed.values()]
        row: dict[str, Any] = {
            "seeds": sorted(by_seed),
            "left_luggage": {
                "matched": sum(len(x["errors"]) for x in ll),
                "max_abs_error_frames": max(
                    (abs(e) for x in ll for e in x["errors"]), default=None
                ),
                "missed": sum(x["missed"] for x in ll),
                "false": sum(x["false"] for x in ll),
            },
        }
        for kind in SCENE_TYPES:
            blocks = [c["types"][kind] for c in by_seed.values() if kind in c["types"]]
            errs = [abs(m["error_frames"]) for b in blocks for m in b["matched"]]
            row[kind] = {
                "truth": sum(b["truth"] for b in blocks),
                "detected": sum(b["detected"] for b in blocks),
                "missed": sum(b["missed"] for b in blocks),
                "false": sum(b["false"] for b in blocks),
                "max_abs_error_frames": max(errs, default=None),
            }
        out[scen] = row
    return out


def markdown(summary: dict[str, Any]) -> str:
    """A table: scenario × type → detected/truth, false, worst |frame error|."""
    head = ["scenario", "seeds", "left luggage", *SCENE_TYPES]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for scen, row in summary.items():
        ll = row["left_luggage"]
        cells = [scen, str(len(row["seeds"])),
                 f"{ll['matched']} matched, {ll['missed']} missed, {ll['false']} false, "
                 f"max {ll['max_abs_error_frames']}"]  # fmt: skip
        for kind in SCENE_TYPES:
            r = row[kind]
            if not (r["truth"] or r["false"]):
                cells.append("–")
                continue
            cells.append(f"{r['detected']}/{r['truth']}, {r['false']} false, "
                         f"max {r['max_abs_error_frames']}")  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50, help="N seeds from --first (default 50)")
    ap.add_argument("--first", type=int, default=0, help="first seed (default 0)")
    ap.add_argument("--scenarios", default=",".join(DEFAULT_SCENARIOS))
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    cells: dict[str, dict[int, dict[str, Any]]] = {}
    with tempfile.TemporaryDirectory(prefix="vigil-scene-oracle-") as tmp:
        for scen in args.scenarios.split(","):
            cells[scen] = {}
            for seed in range(args.first, args.first + args.seeds):
                # progress: one cell per (scenario, seed)
                cells[scen][seed] = one_cell(scen, seed, Path(tmp))
    summary = summarise(cells)
    args.out.mkdir(parents=True, exist_ok=True)
    doc = {"seeds": list(range(args.first, args.first + args.seeds)), "summary": summary,
           "cells": cells}  # fmt: skip
    (args.out / "scene_events_oracle.json").write_text(json.dumps(doc, indent=1, sort_keys=True))
    (args.out / "scene_events_oracle.md").write_text(markdown(summary))
    print(markdown(summary), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
