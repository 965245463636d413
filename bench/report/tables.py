"""The report's tables, built from ``results.json`` records (one record per cell).

Table 1 (left-luggage events against the exact truth and the paper), Table 2 (without
the contextual rule), tracking, laser activity and timing rows. A row is a list of cell
values; :func:`_table` formats them as a markdown table (``—`` for a missing value).

Reference columns (the paper's frames and persons, ``bench/reference/pets2006_table1.json``)
follow :func:`reference_shown`: a value appears only where the cell's clip contains the
reference event.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

REFERENCE = Path(__file__).resolve().parents[1] / "reference" / "pets2006_table1.json"


def _fmt(v: Any, nd: int = 3) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_fmt(c).replace("|", "\\|") for c in r) + " |" for r in rows]
    return out


def _event_frames(scores: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """type → (pipeline frame, truth frame) from the matched events."""
    out: dict[str, tuple[Any, Any]] = {}
    for m in scores.get("events", {}).get("matched", []):
        out[m["type"]] = (m["frame"], m["gt_frame"])
    return out


def clip_of(record: dict[str, Any]) -> tuple[int | None, bool]:
    """``(frames in the cell's clip, the clip is the whole registered scenario)`` from the
    cell's dataset manifest; ``(None, False)`` when the dataset cannot be read or is a
    clip that starts at an offset (its frames count from the clip's start)."""
    from contracts.errors import VigilError
    from contracts.io import read_manifest

    ds = ((record.get("scores") or {}).get("cell") or {}).get("dataset")
    if not ds:
        return None, False
    try:
        man = read_manifest(ds)
    except VigilError:
        return None, False
    if man.get("clip_start_s"):  # a clip's frames are not the paper's (sim/clip.py)
        return None, False
    cams = [s for s in man.get("sensors", []) if s.get("type") == "camera"]
    fps = cams[0]["fps"] if cams else man["tick_hz"]
    frames = round(man["duration_s"] * fps) + 1
    try:
        from scenarios.registry import resolve

        full = man["duration_s"] >= resolve(man["scenario"])[0].duration
    except (VigilError, KeyError, ValueError):
        full = False
    return frames, bool(full)


def reference_shown(frame: int | None, clip_frames: int | None, full_clip: bool) -> bool:
    """Whether a reference value belongs in a row: its event ``frame`` (0-based) lies in
    a clip of ``clip_frames`` frames; a reference without an event frame (the paper
    reports no event, e.g. S3) applies only to the whole scenario (``full_clip``)."""
    if clip_frames is None:
        return False
    if frame is None:
        return full_clip
    return 0 <= frame < clip_frames


def _pets_key(scenario: str) -> str | None:
    """``pets-s3`` → ``S3``; None for other scenarios."""
    if not scenario.startswith("pets-s"):
        return None
    tail = scenario.rsplit("s", 1)[1]
    return "S" + tail if tail.isdigit() else None


def table1(
    records: list[dict[str, Any]],
    clips: dict[str, tuple[int | None, bool]] | None = None,
) -> tuple[list[str], list[list[Any]]]:
    """Table 1 header and rows (PETS cells). ``clips``: cell id → :func:`clip_of` (read
    from the manifests when None). The paper's columns are left out when no row's clip
    contains a reference event, and blank in rows whose clip does not."""
    ref = json.loads(REFERENCE.read_text())
    rows, shown_any = [], False
    for r in records:
        key = _pets_key(r["scenario"])
        if key is None:
            continue
        s = r["scores"]
        ev = _event_frames(s)
        paper = ref["paper_result"].get(key, {})
        n, full = clips[r["cell"]] if clips is not None and r["cell"] in clips else clip_of(r)
        w_ref, a_ref = paper.get("warning_frame"), paper.get("alarm_frame")
        show_w = bool(paper) and reference_shown(w_ref, n, full)
        show_a = bool(paper) and reference_shown(a_ref, n, full)
        shown_any |= show_w or show_a
        pi = s.get("persons_involved", {})
        rows.append(
            [
                r["scenario"],
                r["seed"],
                r["variant"],
                r["pipeline"],
                ev.get("warning", (None, None))[0],
                ev.get("warning", (None, None))[1],
                w_ref if show_w else None,
                ev.get("alarm", (None, None))[0],
                ev.get("alarm", (None, None))[1],
                a_ref if show_a else None,
                s.get("events", {}).get("missed"),
                s.get("events", {}).get("false"),
                s.get("luggage_xy_error_m"),
                f"{_fmt(pi.get('detected'))}/{_fmt(pi.get('truth'))}",
                paper.get("persons") if show_a else None,
            ]
        )
    header = list(TABLE1_HEADER)
    if not shown_any:
        drop = {i for i, h in enumerate(header) if h.startswith("paper")}
        header = [h for i, h in enumerate(header) if i not in drop]
        rows = [[c for i, c in enumerate(row) if i not in drop] for row in rows]
    return header, rows


TABLE1_HEADER = (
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
)


def table2(records: list[dict[str, Any]]) -> list[list[Any]]:
    """Table 2 rows (contextual rule off, ``events_no_context``): per cell the tracked
    persons and luggage, drop-off, warning and alarm events, false events."""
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
    """Per cell: ground (or laser) MOTA, IDF1, ID switches and image MOTA, IDF1, HOTA."""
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


def laser_rows(records: list[dict[str, Any]]) -> list[list[Any]]:
    """Per laser cell: segmentation precision/recall/F1 (session and ping-pong F1),
    interaction precision/recall and the anomaly hits and false flags per hour."""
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


def timing_rows(records: list[dict[str, Any]]) -> list[list[Any]]:
    """Per cell: the dataset's generation time (s, recorded when it was made — also when
    this cell reused the cached dataset), the run time (s), pipeline frames/s and the
    stages (ms/frame)."""
    rows = []
    for r in records:
        cell = r["scores"].get("cell", {})
        t = cell.get("timing", {})
        st = r["scores"].get("timing", {}) or {}
        stages = (st.get("stages_ms_per_frame") or {}) if isinstance(st, dict) else {}
        gen = t.get("generate_s") if "dataset_s" in t else None  # older records: a lookup
        rows.append(
            [
                r["cell"],
                gen,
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
