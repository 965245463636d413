"""Reports of a bench run: ``report.md`` and a self-contained ``report.html``.

Built only from ``DIR/results.json`` (and the cells' run directories for timings),
so a report can be rebuilt without recomputing anything. The HTML inlines its
figures as base64 PNGs, so it opens in a browser with no server.

Contents: the Table-1-style comparison with the paper's numbers (PETS cells),
the Table-2-style ablation without the contextual rule, tracking metrics per
cell, degradation curves over the difficulty sweeps, laser segmentation /
interaction / anomaly figures when laser cells exist, and timing per stage.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

REFERENCE = Path(__file__).resolve().parent / "reference" / "pets2006_table1.json"


def _fmt(v: Any, nd: int = 3) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_fmt(c) for c in r) + " |" for r in rows]
    return out


def _event_frames(scores: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """type → (pipeline frame, truth frame) from the matched events."""
    out: dict[str, tuple[Any, Any]] = {}
    for m in scores.get("events", {}).get("matched", []):
        out[m["type"]] = (m["frame"], m["gt_frame"])
    return out


def table1(records: list[dict[str, Any]]) -> list[list[Any]]:
    ref = json.loads(REFERENCE.read_text())
    rows = []
    for r in records:
        sc = r["scenario"]
        if not sc.startswith("pets-s"):
            continue
        key = "S" + sc.rsplit("s", 1)[1]
        s = r["scores"]
        ev = _event_frames(s)
        paper = ref["paper_result"].get(key, {})
        pi = s.get("persons_involved", {})
        rows.append(
            [
                sc,
                r["seed"],
                r["variant"],
                r["pipeline"],
                ev.get("warning", (None, None))[0],
                ev.get("warning", (None, None))[1],
                paper.get("warning_frame"),
                ev.get("alarm", (None, None))[0],
                ev.get("alarm", (None, None))[1],
                paper.get("alarm_frame"),
                s.get("events", {}).get("missed"),
                s.get("events", {}).get("false"),
                s.get("luggage_xy_error_m"),
                f"{_fmt(pi.get('detected'))}/{_fmt(pi.get('truth'))}",
                paper.get("persons"),
            ]
        )
    return rows


def table2(records: list[dict[str, Any]]) -> list[list[Any]]:
    rows = []
    for r in records:
        nc = r["scores"].get("events_no_context")
        if not nc:
            continue
        c = nc.get("counts") or {}
        rows.append(
            [
                r["scenario"],
                r["seed"],
                r["variant"],
                r["pipeline"],
                c.get("tracked_persons"),
                c.get("tracked_luggage"),
                c.get("drop_off_events"),
                c.get("warning_events"),
                c.get("alarm_events"),
                nc.get("false"),
            ]
        )
    return rows


def tracking_rows(records: list[dict[str, Any]]) -> list[list[Any]]:
    rows = []
    for r in records:
        tr = r["scores"].get("tracking", {})
        g, i = tr.get("ground", {}) or {}, tr.get("image", {}) or {}
        lz = r["scores"].get("laser", {}) or {}
        lt = lz.get("tracking", {}) if isinstance(lz, dict) else {}
        rows.append(
            [
                r["scenario"],
                r["seed"],
                r["variant"],
                r["pipeline"],
                g.get("MOTA", lt.get("MOTA")),
                g.get("IDF1", lt.get("IDF1")),
                g.get("IDSW"),
                i.get("MOTA"),
                i.get("IDF1"),
                i.get("HOTA"),
            ]
        )
    return rows


def method_lines(suite: dict[str, Any]) -> list[str]:
    """One line per suite pipeline: vigil's own (with its overrides) or a user's method
    (``command`` / ``module``, :mod:`bench.external`)."""
    lines = []
    for pl in suite.get("pipelines", []):
        if pl.get("command"):
            what = f"external command `{pl['command']}`"
        elif pl.get("module"):
            what = f"external entry point `{pl['module']}` (function(dataset, out))"
        elif pl.get("from_truth"):
            what = "vigil's event layer fed with the truth (upper bound)"
        else:
            what = "vigil's pipeline" + (" with overrides" if pl.get("config") else "")
        lines.append(f"- {pl.get('name')}: {what}")
    return lines


def _degradation_figures(records: list[dict[str, Any]], out: Path) -> list[Path]:
    """One PNG per knob: metric versus knob value (every scenario/pipeline a line)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    knobs: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        for k, v in (r.get("knobs") or {}).items():
            if isinstance(v, (int, float)):
                knobs.setdefault(k, []).append(r)
    figs = []
    for knob, recs in sorted(knobs.items()):
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
        groups: dict[tuple[str, str], list[tuple[float, dict[str, Any]]]] = {}
        for r in recs:
            groups.setdefault((r["scenario"], r["pipeline"]), []).append((r["knobs"][knob], r))
        for (sc, pl), pts in sorted(groups.items()):
            # include the plain variant of the same scenario/pipeline as the baseline point
            base = [
                r
                for r in records
                if r["scenario"] == sc and r["pipeline"] == pl and not r.get("knobs")
            ]
            pts = sorted(pts, key=lambda p: p[0])
            xs = [p[0] for p in pts]
            for ax, metric in zip(axes, ("MOTA", "IDF1"), strict=True):
                ys = [p[1]["scores"].get("tracking", {}).get(metric) for p in pts]
                ax.plot(
                    xs,
                    [y if y is not None else float("nan") for y in ys],
                    "o-",
                    label=f"{sc} / {pl}",
                )
                if base:
                    b = base[0]["scores"].get("tracking", {}).get(metric)
                    if b is not None:
                        ax.axhline(b, ls=":", lw=1, color="grey")
                ax.set_xlabel(knob)
                ax.set_ylabel(f"ground-plane {metric}")
                ax.set_ylim(-0.05, 1.05)
                ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        fig.suptitle(f"degradation over {knob} (dotted: default variant)")
        fig.tight_layout()
        p = out / f"degradation_{knob}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        figs.append(p)
    return figs


def laser_rows(records: list[dict[str, Any]]) -> list[list[Any]]:
    rows = []
    for r in records:
        lz = r["scores"].get("laser")
        if not isinstance(lz, dict):
            continue
        seg = (lz.get("segmentation") or {}).get("session", {})
        pp = (lz.get("segmentation") or {}).get("pingpong", {}) or {}
        it = lz.get("interactions") or {}
        an = lz.get("anomaly") or {}
        rows.append(
            [
                r["scenario"],
                r["seed"],
                r["variant"],
                seg.get("precision"),
                seg.get("recall"),
                seg.get("F1"),
                pp.get("F1"),
                it.get("precision"),
                it.get("recall"),
                it.get("top_pair_is_pingpong"),
                it.get("stationary_false_positive_pairs"),
                f"{an.get('hits')}/{an.get('truth_windows')}",
                an.get("false_flags_per_hour"),
            ]
        )
    return rows


def _laser_figures(records: list[dict[str, Any]], out: Path) -> list[Path]:
    """Fig. 6 (next-interaction prediction vs history length) and Fig. 8 (anomaly flags)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figs: list[Path] = []
    pred = [(r, (r["scores"].get("laser") or {}).get("prediction") or {}) for r in records]
    pred = [(r, p) for r, p in pred if p.get("by_history")]
    if pred:
        fig, ax = plt.subplots(figsize=(5, 3.2))
        for r, p in pred:
            h = [b["history_length"] for b in p["by_history"]]
            for key, style in (("recall", "o-"), ("precision", "s--")):
                ys = [b[key] if b[key] is not None else float("nan") for b in p["by_history"]]
                ax.plot(h, ys, style, label=f"{r['scenario']} {key}")
        ax.set_xlabel("history length (activities)")
        ax.set_ylim(-0.05, 1.05)
        ax.set_title("next-interaction prediction (Fig. 6 style)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        figs.append(out / "laser_prediction.png")
        fig.savefig(figs[-1], dpi=110)
        plt.close(fig)
    for r in records:
        cell_run = out / "cells" / r["cell"] / "run" / "activity.json"
        if not cell_run.is_file():
            continue
        act = json.loads(cell_run.read_text())
        an = (act.get("tracks") or act).get("anomaly") if isinstance(act, dict) else None
        windows = an.get("windows") if isinstance(an, dict) else None
        if not windows:
            continue
        t = [w["t_start"] for w in windows]
        counts = [w["total"] for w in windows]
        fig, ax = plt.subplots(figsize=(7, 3))
        ax.bar([x / 60 for x in t], counts, width=4, color="#89a")
        for w in windows:
            if w.get("flagged_clusters"):
                ax.axvspan(w["t_start"] / 60, w["t_end"] / 60, color="red", alpha=0.3)
        ax.set_xlabel("time (min)")
        ax.set_ylabel("activities per 5 min")
        ax.set_title(f"{r['scenario']}: Poisson anomaly flags (red) — Fig. 8 style")
        fig.tight_layout()
        figs.append(out / f"anomaly_{r['cell']}.png")
        fig.savefig(figs[-1], dpi=110)
        plt.close(fig)
    return figs


def _timing_rows(records: list[dict[str, Any]]) -> list[list[Any]]:
    rows = []
    for r in records:
        cell = r["scores"].get("cell", {})
        t = cell.get("timing", {})
        st = r["scores"].get("timing", {}) or {}
        stages = (st.get("stages_ms_per_frame") or {}) if isinstance(st, dict) else {}
        rows.append(
            [
                r["cell"],
                t.get("generate_s"),
                t.get("run_s"),
                st.get("frames_per_s"),
                ", ".join(
                    f"{k.removesuffix('_s')} {v:.2f}"
                    for k, v in sorted(stages.items())
                    if isinstance(v, float)
                ),
            ]
        )
    return rows


def write_report(bench_dir: str | Path) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` in ``bench_dir`` from its ``results.json``."""
    d = Path(bench_dir)
    res = json.loads((d / "results.json").read_text())
    records = res["cells"]
    figs = _degradation_figures(records, d)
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
    md += _event_sections(records)
    md += _tracking_section(records, figs)
    md += _laser_section(records, d)
    md += ["## Timing", ""]
    md += _table(
        ["cell", "generate (s)", "run (s)", "pipeline fps", "stages (ms/frame)"],
        _timing_rows(records),
    )
    if res["failures"]:
        md += ["", "## Failures", ""] + [f"- `{f['cell']}`: {f['error']}" for f in res["failures"]]
    md_path = d / "report.md"
    md_path.write_text("\n".join(md) + "\n")
    html_path = d / "report.html"
    html_path.write_text(_to_html(md, d))
    return md_path, html_path


def _event_sections(records: list[dict[str, Any]]) -> list[str]:
    """Markdown lines of the left-luggage sections (Table 1 and Table 2 style); empty
    when no cell has such results."""
    md: list[str] = []
    t1 = table1(records)
    if t1:
        md += [
            "## Left-luggage events (Table 1 style)",
            "",
            "Frames: pipeline / exact truth / the paper's result on real PETS video.",
            "",
        ]
        md += _table(
            [
                "scenario",
                "seed",
                "variant",
                "pipeline",
                "warning",
                "truth",
                "paper",
                "alarm",
                "truth",
                "paper",
                "missed",
                "false",
                "luggage xy err (m)",
                "persons (det/truth)",
                "paper persons",
            ],
            t1,
        )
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


def _tracking_section(records: list[dict[str, Any]], figs: list[Path]) -> list[str]:
    """Markdown lines of the tracking table and the degradation figures ``figs``."""
    md: list[str] = []
    md += [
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
    if figs:
        md += ["## Degradation curves", ""] + [f"![{p.stem}]({p.name})" for p in figs] + [""]
    return md


def _laser_section(records: list[dict[str, Any]], d: Path) -> list[str]:
    """Markdown lines of the laser activity table and figures (written into ``d``); empty
    without laser cells."""
    md: list[str] = []
    lr = laser_rows(records)
    if lr:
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
        lfigs = _laser_figures(records, d)
        md += [f"![{p.stem}]({p.name})" for p in lfigs] + ([""] if lfigs else [])
    return md


def _to_html(md: list[str], d: Path) -> str:
    """A minimal markdown→HTML for the report's own subset (headings, tables, images)."""
    body: list[str] = []
    in_table = False
    for line in md:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            if not in_table:
                body.append("<table>")
                in_table = True
                body.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
            else:
                body.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            body.append("</table>")
            in_table = False
        if line.startswith("# "):
            body.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            body.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("![") and "](" in line:
            name = line.split("](", 1)[1].rstrip(")")
            data = base64.b64encode((d / name).read_bytes()).decode()
            body.append(
                f'<p><img alt="{html.escape(name)}" src="data:image/png;base64,{data}"></p>'
            )
        elif line.strip():
            body.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        body.append("</table>")
    style = (
        "body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
        "table{border-collapse:collapse;font-size:13px;margin:1em 0}"
        "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}"
        "th{background:#f0f0f0}img{max-width:100%}"
    )
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>vigil report</title>"
        f"<style>{style}</style></head><body>" + "\n".join(body) + "</body></html>\n"
    )
