"""The validity table (issue 14 item 6): per failure mode, its knob, the effect on vigil's
pipeline and on a baseline, from a ``vigil bench validity`` directory.

    python -m bench.validity BENCH_DIR --out bench/results/validity

writes ``validity.json`` (every cell's headline metrics, by failure mode, pipeline and
knob value) and ``validity.md`` (the table). Each failure mode names the scenario and
knob of ``bench/suites/validity.yaml`` and the metrics that show it; a value is the
cell's score (image metrics: the person class on cam3 boxes; ground: all classes on the
floor plane; events: PETS warnings and alarms). The default variant sits at the
scenario's own value of the knob (:func:`bench.report.degradation.default_value`);
``merge_offset`` has none (nobody walks beside the owner without it: shown as "none").
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.report.degradation import _spec_of, default_value


@dataclass(frozen=True)
class Mode:
    """One failure mode: its letter, what it is, where it is (scenario, knob; knob None =
    the scenario's default itself) and the metrics that show it."""

    key: str
    what: str
    scenario: str
    knob: str | None
    metrics: tuple[str, ...]


#: the failure modes of issue 14's table, as the validity suite reproduces them
MODES: tuple[Mode, ...] = (
    Mode("a", "two people merged in one blob from the start", "pets-s1", "merge_offset",
         ("image MOTA", "image IDF1", "image FN", "ground MOTA")),
    Mode("b", "detector misses at large tilt", "pets-s7", "camera_height",
         ("image MOTA", "image IDF1", "image FN", "ground MOTA")),
    Mode("c", "S7's group of three hides a person", "pets-s7", None,
         ("image MOTA", "image FN", "image MT", "image PT", "image IDSW")),
    Mode("c2", "S7 at PETS density (45 more people)", "pets-s7", "crowd",
         ("image MOTA", "image IDF1", "image FN", "image FP", "ground MOTA")),
    Mode("d", "shadows taken for foreground", "pets-s7", "shadow_strength",
         ("image MOTA", "image FP", "image HOTA", "ground MOTA")),
    Mode("e", "S4's second person taken for the owner", "pets-s4", "companion_at_drop",
         ("missed events", "false events", "alarm error (frames)", "ground IDF1")),
    Mode("f", "a seated owner beside the bag: false alarm", "pets-seated", "seated_owner",
         ("false events", "luggage HOTA", "ground MOTA", "image MOTA")),
    Mode("g", "stationary laser pairs flagged as interacting", "lab-pingpong", None,
         ("ranked pairs", "false pairs", "interaction precision", "interaction recall",
          "stationary candidates")),
    Mode("h", "bicycles taken for people (courtyard lasers)", "courtyard", "bicycles",
         ("tracks on bicycles", "bicycles tracked", "bicycles", "laser IDF1", "laser MOTA")),
)  # fmt: skip


def _get(d: Any, *keys: str) -> float | None:
    for k in keys:
        d = d.get(k) if isinstance(d, dict) else None
    return float(d) if isinstance(d, int | float) and not isinstance(d, bool) else None


def _laser_metric(scores: dict[str, Any], name: str) -> float | None:
    """Laser metrics: tracking (``laser MOTA``/``IDF1``, bicycles: distinct truth
    bicycles, those tracked, tracks on them) and the interaction ranking (ranked pairs,
    false pairs = ranked pairs that match no truth interaction)."""
    las = scores.get("laser") or {}
    if name.startswith("laser "):
        return _get(las, "tracking", name.split(" ", 1)[1])
    bikes = ((las.get("tracking") or {}).get("tracks_on_movers") or {}).get("bicycle")
    if name in ("tracks on bicycles", "bicycles tracked", "bicycles"):
        key = {"tracks on bicycles": "tracks", "bicycles tracked": "objects_tracked"}
        return _get(bikes or {"objects": 0, "tracks": 0, "objects_tracked": 0},
                    key.get(name, "objects"))  # fmt: skip
    inter = las.get("interactions") or {}
    n = _get(inter, "n_detected_pairs")
    if name == "ranked pairs":
        return n
    if name == "false pairs":
        prec = _get(inter, "precision")
        return None if n is None else float(round(n * (1.0 - (prec or 0.0)))) if n else 0.0
    if name == "stationary candidates":
        return _get(inter, "stationary_candidates")
    return _get(inter, name.split(" ", 1)[1])  # interaction precision / recall


LASER_METRICS = (
    "laser MOTA", "laser IDF1", "tracks on bicycles", "bicycles tracked", "bicycles",
    "ranked pairs", "false pairs", "interaction precision", "interaction recall",
    "stationary candidates",
)  # fmt: skip


def metric(scores: dict[str, Any], name: str) -> float | None:
    """A headline metric of a cell's ``scores.json`` by its table name."""
    if name in LASER_METRICS:
        return _laser_metric(scores, name)
    img = (scores.get("tracking") or {}).get("image") or {}
    if name.startswith("image "):
        return _get(img, name.split(" ", 1)[1])
    if name.startswith("ground "):
        return _get(scores, "tracking", "ground", name.split(" ", 1)[1])
    if name == "luggage HOTA":
        return _get(img, "luggage", "HOTA")
    ev = scores.get("events") or {}
    if name in ("missed events", "false events"):
        return _get(ev, name.split()[0])
    if name.endswith("error (frames)"):
        etype = name.split()[0]
        errs = [m["error_frames"] for m in ev.get("matched", []) if m.get("type") == etype]
        return float(sum(errs) / len(errs)) if errs else None
    raise KeyError(name)


def collect(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per failure mode and pipeline: the knob values (default first) and each metric's
    value at them (None where the cell lacks it, e.g. events of a tracker that writes
    none)."""
    out = []
    for mode in MODES:
        recs = [r for r in records if r["scenario"] == mode.scenario]
        if not recs:
            continue
        rows = []
        for pl in sorted({r["pipeline"] for r in recs}):
            pts = []
            for r in recs:
                if r["pipeline"] != pl:
                    continue
                knobs = r.get("knobs") or {}
                if knobs and (mode.knob is None or set(knobs) != {mode.knob}):
                    continue
                x = knobs.get(mode.knob) if knobs else None
                if not knobs and mode.knob is not None:
                    x = default_value(mode.knob, _spec_of(r))
                pts.append(
                    {
                        "variant": r["variant"],
                        "default": not knobs,
                        "value": x,
                        "cell": r["cell"],
                        "metrics": {m: metric(r["scores"], m) for m in mode.metrics},
                    }
                )
            pts.sort(key=lambda p: (not p["default"], p["value"] if p["value"] is not None else 0))
            rows.append({"pipeline": pl, "points": pts})
        out.append(
            {
                "mode": mode.key,
                "what": mode.what,
                "scenario": mode.scenario,
                "knob": mode.knob,
                "metrics": list(mode.metrics),
                "pipelines": rows,
            }
        )
    return out


def _fmt(v: float | None) -> str:
    if v is None:
        return "—"
    return (
        f"{v:.0f}" if float(v).is_integer() and abs(v) >= 1 else f"{v:.3f}".rstrip("0").rstrip(".")
    )


def _key(p: dict[str, Any]) -> tuple[bool, float | None]:
    return (p["default"], p["value"])


def _axis(mode: dict[str, Any]) -> list[dict[str, Any]]:
    """The knob values of a mode's table row: the points of its pipeline with most."""
    return max((r["points"] for r in mode["pipelines"]), key=len, default=[])


def _effect(row: dict[str, Any], metrics: list[str], axis: list[dict[str, Any]]) -> str:
    """``metric a → b → c`` at the knob values of ``axis`` (— where the row has no cell)."""
    at = {_key(p): p for p in row["points"]}
    parts = []
    for m in metrics:
        vals = [at[_key(p)]["metrics"][m] if _key(p) in at else None for p in axis]
        if all(v is None for v in vals):
            continue
        parts.append(f"{m} {' → '.join(_fmt(v) for v in vals)}")
    return "; ".join(parts) or "—"


def _values(mode: dict[str, Any]) -> str:
    if mode["knob"] is None:
        return "default scenario"
    vals = [
        ("none" if p["value"] is None else _fmt(p["value"])) + (" (default)" * p["default"])
        for p in _axis(mode)
    ]
    return f"`{mode['knob']}` {' → '.join(vals)}"


def table(modes: list[dict[str, Any]], baselines: dict[str, str]) -> list[str]:
    """The markdown table: failure mode, knob (values in order), effect on vigil's
    pipeline, effect on the baseline (``baselines``: scenario → pipeline name)."""
    lines = [
        "| failure mode | scenario, knob | effect on the pipeline (vigil) "
        "| effect on the baseline |",
        "|---|---|---|---|",
    ]
    for m in modes:
        by = {r["pipeline"]: r for r in m["pipelines"]}
        own = by.get("vigil")
        base_name = baselines.get(m["scenario"])
        base = by.get(base_name) if base_name else None
        lines.append(
            f"| {m['mode']}. {m['what']} | {m['scenario']}, {_values(m)} | "
            f"{_effect(own, m['metrics'], _axis(m)) if own else '—'} | "
            f"{(base_name + ': ' + _effect(base, m['metrics'], _axis(m))) if base else '—'} |"
        )
    return lines


def bench_records(bench_dir: Path, suite_name: str | None = None) -> dict[str, Any]:
    """``results.json`` of a finished bench; of one still running (or stopped), or with
    ``suite_name`` given, the same document built from the cells of that suite done so
    far (``cells/<id>/scores.json``; the suite named by ``bench.json`` by default),
    ``wall_s`` None."""
    from contracts.io import read_json

    if suite_name is None and (bench_dir / "results.json").is_file():
        return read_json(bench_dir / "results.json")
    from bench.suite import _record, code_version, expand, load_suite

    suite, _ = load_suite(suite_name or read_json(bench_dir / "bench.json")["suite"])
    cells = []
    for c in expand(suite):
        p = bench_dir / "cells" / c.cell_id / "scores.json"
        if p.is_file():
            cells.append(_record(c, read_json(p), cached=True))
    return {
        "suite": suite.model_dump(mode="json"),
        "cells": cells,
        "wall_s": None,
        "workers": None,
        "code_version": code_version(),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bench_dir", type=Path)
    ap.add_argument("--out", type=Path, required=True, help="path stem: writes .md and .json")
    ap.add_argument("--note", default="", help="a line under the table (seeds, load, wall)")
    ap.add_argument(
        "--suite",
        help="read the cells of this suite from BENCH_DIR/cells (a bench still running, or "
        "one whose cells were run by several suite files)",
    )
    a = ap.parse_args(argv)
    doc = bench_records(a.bench_dir, a.suite)
    modes = collect(doc["cells"])
    baselines = {}
    for m in modes:
        others = [r["pipeline"] for r in m["pipelines"] if r["pipeline"] != "vigil"]
        if others:
            baselines[m["scenario"]] = others[0]
    a.out.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "suite": doc["suite"]["name"],
        "seeds": doc["suite"]["seeds"],
        "wall_s": doc["wall_s"],
        "workers": doc["workers"],
        "code_version": doc["code_version"],
        "note": a.note,
    }
    a.out.with_suffix(".json").write_text(
        json.dumps({**meta, "modes": modes}, indent=2, sort_keys=True) + "\n"
    )
    md = [
        f"# Validity suite (`vigil bench validity`, seed(s) {doc['suite']['seeds']})",
        "",
        *table(modes, baselines),
        "",
        "Values in knob order, the default variant first; image = person class on cam3 "
        "boxes (TrackEval), ground = all classes on the floor plane (1 m), events = PETS "
        "warnings and alarms. `python -m bench.validity BENCH_DIR --out STEM`.",
    ]
    if a.note:
        md += ["", a.note]
    a.out.with_suffix(".md").write_text("\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
