"""Scene event types re-run on cached tracks: ``python -m bench.scene_cached CELL ...``.

For held-out pixel cells already run (``CELL/run-*/tracks_ground.parquet``, made by
:mod:`bench.heldout`): the event layer's scene event types
(:func:`pipeline.events.scene.detect_scene_events`) on the cell's tracks, with the
streaming path's event settings and the drop-off owners of
:func:`pipeline.events.left_luggage.detect_left_luggage`, scored against the cell's
``dataset/truth/events.json`` (:func:`pipeline.events.scoring.score_event_types`: within
10 s; theft, bag swap also within 1.5 m). Seconds per cell, no rendering, no video
stage, no tracking scores: for a change to the scene layer or to the truth rule (re-derive
the truth first: ``python -m sim.rederive_truth CELL/dataset``). ``--run NAME`` picks the run
directory (default: the first ``run-*`` with tracks). Prints one line per cell and a table
per scenario and type: truth, missed, false, median and worst |frame error|, and the cells
whose every truth event is within 50 frames (loitering, 2 s) / 25 frames (theft, 1 s).
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

__all__ = ["cell_scores", "main"]

def _within() -> dict[str, int]:
    """Frames within which every truth event of a cell counts as "within" (issue 15):
    :mod:`bench.heldout`'s tolerances."""
    from bench.heldout import LOITER_WITHIN_FRAMES, THEFT_WITHIN_FRAMES

    return {"theft": THEFT_WITHIN_FRAMES, "loitering": LOITER_WITHIN_FRAMES}


def cell_scores(cell: Path, run: str | None = None) -> dict[str, Any] | None:
    """``score_event_types`` of the scene events on ``cell``'s cached tracks (None: no run)."""
    from bench.stream import STREAM_BACKGROUND_FRAMES, _stream_config
    from pipeline.events.left_luggage import detect_left_luggage
    from pipeline.events.scene import detect_scene_events
    from pipeline.events.scoring import score_event_types
    from pipeline.events.tracks import read_ground_tracks

    runs = [cell / run] if run else sorted(cell.glob("run-*"))
    src = next((r for r in runs if (r / "tracks_ground.parquet").is_file()), None)
    if src is None:
        return None
    cfg = _stream_config(None, STREAM_BACKGROUND_FRAMES).events
    tracks = read_ground_tracks(src / "tracks_ground.parquet")
    grid = cfg.grid(tracks)  # the event layer's own grid: smoothing, gaps, ghosts
    owners = {int(d["luggage_id"]): int(d["owner_id"])
              for d in detect_left_luggage(grid, cfg).drop_offs}  # fmt: skip
    scene = detect_scene_events(grid, owners, handoff=cfg.handoff())
    truth = json.loads((cell / "dataset" / "truth" / "events.json").read_text())
    return score_event_types({"events": scene}, truth, fps=tracks.fps)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.scene_cached", description=__doc__)
    ap.add_argument("cells", nargs="+", type=Path)
    ap.add_argument("--run", help="run directory name inside each cell")
    args = ap.parse_args(argv)
    within_frames = _within()
    agg: dict[tuple[str, str], dict[str, Any]] = {}
    for cell in args.cells:
        sc = cell_scores(cell, args.run)
        if sc is None:
            continue
        name = cell.name.rsplit("-seed", 1)[0]
        bits = []
        for kind, b in sc.items():
            a = agg.setdefault((name, kind), {"truth": 0, "missed": 0, "false": 0, "errs": [],
                                              "cells": 0, "within": 0})  # fmt: skip
            errs = [m["error_frames"] for m in b["matched"]]
            for k in ("truth", "missed", "false"):
                a[k] += b[k]
            a["errs"] += errs
            if b["truth"]:
                tol = within_frames.get(kind, 250)
                a["cells"] += 1
                a["within"] += int(b["missed"] == 0 and all(abs(e) <= tol for e in errs))
            if b["truth"] or b["false"]:
                bits.append(f"{kind} truth {b['truth']} missed {b['missed']} false {b['false']} "
                            f"errors {errs}")  # fmt: skip
        print(f"{cell.name}: {'; '.join(bits) or 'nothing'}", flush=True)
    print("\n| scenario | type | truth | missed | false | median | worst | within |")
    print("|---|---|---|---|---|---|---|---|")
    for (name, kind), a in sorted(agg.items()):
        if a["truth"] or a["false"]:
            e = [abs(x) for x in a["errs"]]
            med = f"{statistics.median(e):g}" if e else "—"
            worst = str(max(e)) if e else "—"
            within = f"{a['within']}/{a['cells']}" if kind in within_frames else "—"
            print(f"| {name} | {kind} | {a['truth']} | {a['missed']} | {a['false']} | {med} "
                  f"| {worst} | {within} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
