"""Reports of a bench run: ``report.md``, ``report.html`` and their PNGs in ``figures/``.

Built from ``DIR/results.json``, the cells' run directories and their datasets, so a
report can be rebuilt without recomputing anything (``write_report(DIR)``). The HTML
(:mod:`.html`, markdown-it-py) and the markdown reference the same PNG files relatively,
so both open from disk; PNG bytes depend only on the inputs (:mod:`.figures`).

Contents, each section only when some cell has its data:

* Table 1 (left-luggage events: pipeline, exact truth, the paper's frames where the clip
  contains them) and Table 2 (without the contextual rule), :mod:`.tables`;
* tracking metrics per cell;
* degradation curves per knob of a stress suite (:mod:`.degradation`);
* per camera cell: keyframes at the events with truth and pipeline boxes, the event
  timeline, ground-plane trajectories and the event layer's posteriors (:mod:`.camera`);
* per laser cell: the laser paper's Figs. 2, 4, 5, 6, 7b and 8 (:mod:`.laser`);
* timing (the dataset's real generation time, run time, stages).

A plot that rests on too little data is replaced by a sentence saying so.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from . import camera, degradation, laser
from .figures import FIGURE_DIR, Plot, Shortfall, markdown
from .html import to_html
from .tables import (
    _fmt,
    _table,
    clip_of,
    laser_rows,
    method_lines,
    reference_shown,
    table1,
    table2,
    timing_rows,
    tracking_rows,
)

T = TypeVar("T")

__all__ = [
    "_fmt",
    "clip_of",
    "reference_shown",
    "table1",
    "table2",
    "tracking_rows",
    "write_report",
]


def write_report(bench_dir: str | Path) -> tuple[Path, Path]:
    """Write ``report.md``, ``report.html`` and ``figures/*.png`` in ``bench_dir`` from its
    ``results.json``; returns the two report paths."""
    d = Path(bench_dir)
    res = json.loads((d / "results.json").read_text())
    records = res["cells"]
    fig_dir = d / FIGURE_DIR
    if fig_dir.is_dir():
        for old in fig_dir.glob("*.png"):  # figures of an earlier build of this report
            old.unlink()
    clips = {r["cell"]: clip_of(r) for r in records}
    md: list[str] = [
        f"# vigil bench: {res['suite']['name']}",
        "",
        res["suite"].get("description", ""),
        "",
        f"{len(records)} cells, {len(res['failures'])} failed, "
        f"{res['wall_s']:.0f} s wall, workers: {res['workers']}, "
        f"code version {res['code_version']}.",
        "",
    ]
    methods = method_lines(res["suite"])
    if methods:
        md += ["Pipelines (a block a method did not write is shown as —):", "", *methods, ""]
    md += _event_sections(records, clips)
    md += _tracking_section(records)
    md += _plots_section(
        "Degradation curves",
        degradation.degradation_plots(records, fig_dir),
        d,
        "One panel per metric, one line per scenario / pipeline; the ring "
        "marks the default variant (the scenario's own value of the knob).",
    )
    md += _camera_section(records, clips, d, fig_dir)
    md += _laser_section(records, d, fig_dir)
    md += [
        "## Timing",
        "",
        "generate: the dataset's generation time, recorded when it was made (also for "
        "cells that reused it from the cache; — when not recorded).",
        "",
    ]
    md += _table(
        ["cell", "generate (s)", "run (s)", "pipeline fps", "stages (ms/frame)"],
        timing_rows(records),
    )
    if res["failures"]:
        md += ["", "## Failures", ""] + [f"- `{f['cell']}`: {f['error']}" for f in res["failures"]]
    text = "\n".join(md) + "\n"
    md_path = d / "report.md"
    md_path.write_text(text)
    html_path = d / "report.html"
    html_path.write_text(to_html(text, f"vigil bench: {res['suite']['name']}"))
    return md_path, html_path


def _plots_section(title: str, plots: list[Plot], base: Path, intro: str = "") -> list[str]:
    if not plots:
        return []
    md = [f"## {title}", ""] + ([intro, ""] if intro else [])
    for p in plots:
        md += markdown(p, base)
    return md


def _event_sections(
    records: list[dict[str, Any]], clips: dict[str, tuple[int | None, bool]]
) -> list[str]:
    """Markdown lines of the left-luggage sections (Table 1 and Table 2 style); empty
    when no cell has such results."""
    md: list[str] = []
    header, t1 = table1(records, clips)
    if t1:
        paper = "paper" in header
        md += [
            "## Left-luggage events (Table 1 style)",
            "",
            "Frames: pipeline / exact truth"
            + (
                " / the paper's result on real PETS video (shown only where the clip "
                "contains the paper's event frame)."
                if paper
                else ". No clip contains the paper's event frames, so its columns are left out."
            ),
            "",
        ]
        md += _table(header, t1)
        md.append("")
    t2 = table2(records)
    if t2:
        md += ["## Without the contextual rule (Table 2 style)", ""]
        md += _table(
            [
                "scenario",
                "seed",
                "variant",
                "pipeline",
                "tracked persons",
                "tracked luggage",
                "drop-offs",
                "warnings",
                "alarms",
                "false events",
            ],
            t2,
        )
        md.append("")
    return md


def _tracking_section(records: list[dict[str, Any]]) -> list[str]:
    """Markdown lines of the tracking table."""
    md = [
        "## Tracking",
        "",
        "CLEAR-MOT / IDF1 on the ground plane (1 m; lasers 0.5 m; all classes) and on image "
        "boxes (IoU 0.5; person class, HOTA by TrackEval).",
        "",
    ]
    md += _table(
        [
            "scenario",
            "seed",
            "variant",
            "pipeline",
            "ground MOTA",
            "ground IDF1",
            "IDSW",
            "image MOTA",
            "image IDF1",
            "image HOTA",
        ],
        tracking_rows(records),
    )
    md.append("")
    return md


def _reference_frames(record: dict[str, Any], clip: tuple[int | None, bool]) -> dict[str, int]:
    """Event type → the paper's frame for this cell's scenario, only those in the clip."""
    from .tables import REFERENCE, _pets_key

    key = _pets_key(record["scenario"])
    if key is None:
        return {}
    paper = json.loads(REFERENCE.read_text())["paper_result"].get(key, {})
    out = {}
    for k, v in paper.items():
        if k.endswith("_frame") and isinstance(v, int) and reference_shown(v, *clip):
            out[k.removesuffix("_frame")] = v
    return out


def _guarded(cell: str, make: Callable[[], T]) -> T | Shortfall:
    """``make()``, or a sentence naming the unreadable file of a damaged cell: one bad
    cell costs its figures, not the report."""
    from contracts.errors import VigilError

    try:
        return make()
    except VigilError as exc:
        return Shortfall(f"{cell}: figures", f"a file of the cell cannot be read: {exc}.")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        what = " ".join(str(exc).split())[:160] or type(exc).__name__
        return Shortfall(f"{cell}: figures", f"a file of the cell cannot be read ({what}).")


def _camera_section(
    records: list[dict[str, Any]],
    clips: dict[str, tuple[int | None, bool]],
    base: Path,
    fig_dir: Path,
) -> list[str]:
    md: list[str] = []
    for r in records:
        cc = _guarded(r["cell"], lambda r=r: camera.camera_cell(r, base))
        if cc is None:
            continue
        if isinstance(cc, Shortfall):
            md += markdown(cc, base)
            continue
        if not md:
            md += [
                "## Camera scenarios",
                "",
                "Truth in green (ids T…), the pipeline in magenta (ids P…), the paper's "
                "frame in blue where the clip contains it.",
                "",
            ]
        md += [f"### {r['cell']}", ""]
        ref = _reference_frames(r, clips[r["cell"]])
        plots = _guarded(r["cell"], lambda cc=cc, ref=ref: camera.camera_plots(cc, ref, fig_dir))
        for p in plots if isinstance(plots, list) else [plots]:
            md += markdown(p, base)
    return md


def _laser_section(records: list[dict[str, Any]], base: Path, fig_dir: Path) -> list[str]:
    """Markdown lines of the laser activity table and figures; empty without laser cells."""
    md: list[str] = []
    lr = laser_rows(records)
    if not lr:
        return md
    md += [
        "## Laser activity modelling",
        "",
        "Segmentation against exact truth boundaries (tolerance in scores.json), "
        "interactions, anomaly windows.",
        "",
    ]
    md += _table(
        [
            "scenario",
            "seed",
            "variant",
            "seg P",
            "seg R",
            "seg F1",
            "ping-pong F1",
            "interaction P",
            "interaction R",
            "top pair = ping-pong",
            "stationary FP pairs",
            "anomaly hits",
            "false flags/h",
        ],
        lr,
    )
    md.append("")
    f6 = laser.fig6(records, fig_dir)
    if f6 is not None:
        md += markdown(f6, base)
    for r in records:
        plots = _guarded(r["cell"], lambda r=r: laser.laser_cell_plots(r, base, fig_dir))
        plots = plots if isinstance(plots, list) else [plots]
        if plots:
            md += [f"### {r['cell']}", ""]
            for p in plots:
                md += markdown(p, base)
    return md
