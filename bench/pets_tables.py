"""PETS 2006 Table 1 / Table 2 style results from run directories (and how to make them).

Layout expected under ``--runs`` (what ``--make`` produces)::

    RUNS/pets-s<N>-seed<S>/video/   vigil run DATA/pets-s<N>-seed<S> --out …/video
    RUNS/pets-s<N>-seed<S>/truth/   vigil run DATA/pets-s<N>-seed<S> --out …/truth --from-truth

each scored (``scores.json``). Usage::

    # generate datasets first (cam3, the paper's camera, is what the tables use):
    #   vigil generate pets-sN --seed S --camera cam3 --out DATA/pets-sN-seedS
    .venv/bin/python -m bench.pets_tables --data DATA --runs RUNS --seeds 0 3 --make
    .venv/bin/python -m bench.pets_tables --runs RUNS --seeds 0 3      # tables only

Writes ``bench/results/pets_table1.md`` and ``.json`` (``--out`` to change): per seed,
Table 1 (warning / alarm frames, luggage location, persons involved) from rendered
pixels next to the truth, the oracle run (event layer on truth trajectories: the
upper bound) and the paper's numbers (``bench/reference/pets2006_table1.json``);
Table 2 (contextual rule off); tracking MOTA / IDF1 per scenario; and for every
missed target the stage that loses it.

Targets: events within 3 frames of the truth, no false events, S3 silent, persons
involved correct, luggage xy error ≤ 0.15 m, ground-plane MOTA ≥ 0.8 and IDF1 ≥ 0.8.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

__all__ = ["TARGETS", "collect", "diagnose", "main", "render_markdown"]

REFERENCE = Path(__file__).parent / "reference" / "pets2006_table1.json"
TARGETS = {
    "event_error_frames": 3,
    "luggage_xy_m": 0.15,
    "mota": 0.8,
    "idf1": 0.8,
}


def _load(path: Path) -> dict[str, Any] | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _frames(report: dict[str, Any] | None, kind: str) -> list[int]:
    if not report:
        return []
    return sorted(int(e["frame"]) for e in report.get("events", []) if e["type"] == kind)


def _entry(run: Path) -> dict[str, Any] | None:
    scores = _load(run / "scores.json")
    if scores is None:
        return None
    return {
        "dir": str(run),
        "scores": scores,
        "events": _load(run / "events.json"),
        "events_no_context": _load(run / "events_no_context.json"),
        "run": _load(run / "run.json"),
    }


#: scenarios named rather than numbered: name → (table label, the paper's sequence whose
#: Table 1 row is its reference); ``pets-busy`` is the S7 script in a busy concourse
NAMED = {"busy": ("busy (S7)", "S7")}


def scenario_dir(n: int | str) -> str:
    """The dataset / run directory stem of a scenario argument: ``3`` → ``pets-s3``,
    ``busy`` → ``pets-busy``."""
    return f"pets-{n}" if str(n) in NAMED else f"pets-s{n}"


def _label(n: int | str) -> tuple[str, str]:
    """(table label, reference sequence) of a scenario argument."""
    return NAMED.get(str(n), (f"S{n}", f"S{n}"))


def collect(runs: Path, seeds: list[int], scenarios: list[int | str]) -> dict[str, Any]:
    """Read every ``RUNS/pets-s<N>-seed<S>/{video,truth}`` (``pets-busy-seed<S>`` for
    ``busy``) into one dict."""
    ref = json.loads(REFERENCE.read_text())
    out: dict[str, Any] = {"reference": ref, "seeds": {}}
    for seed in seeds:
        rows = {}
        for n in scenarios:
            base = runs / f"{scenario_dir(n)}-seed{seed}"
            video, oracle = _entry(base / "video"), _entry(base / "truth")
            if video is None and oracle is None:
                continue
            any_run = (video or oracle)["run"]  # type: ignore[index]
            truth = _load(Path(any_run["dataset"]) / "truth" / "events.json") if any_run else None
            label, ref_seq = _label(n)
            rows[label] = {"video": video, "oracle": oracle, "truth": truth, "ref": ref_seq}
        out["seeds"][str(seed)] = rows
    return out


def _event_ok(scores: dict[str, Any]) -> tuple[bool, bool]:
    """(all truth events matched within the target, no false events)."""
    ev = scores["events"]
    within = ev["missed"] == 0 and all(
        abs(m["error_frames"]) <= TARGETS["event_error_frames"] for m in ev["matched"]
    )
    return within, ev["false"] == 0


def _attendants(video: dict[str, Any], truth: dict[str, Any]) -> dict[int, int]:
    """Human tracks of the video run within 1 m of the true bag position during the truth's
    unattended run (from 30 s before the first truth event to the last one): id → frames."""
    import numpy as np
    import pyarrow.parquet as pq

    frames = [int(e["frame"]) for e in truth.get("events", []) if e["type"] in ("warning", "alarm")]
    if not frames or not truth.get("luggage") or not video.get("run"):
        return {}
    run_dir = Path(video["dir"])
    path = run_dir / "tracks_ground.parquet"
    if not path.is_file():
        return {}
    fps = float(truth.get("fps", 25.0))
    lo, hi = min(frames) - round(30 * fps), max(frames)
    t = pq.read_table(path).to_pandas()
    t = t[(t.type == "human") & (t.frame >= lo) & (t.frame <= hi)]
    x, y = truth["luggage"][0]["xy"]
    near = t[np.hypot(t.x - x, t.y - y) <= 1.0]
    counts = near.groupby("id").size()
    return {int(k): int(v) for k, v in counts.items() if v >= round(2 * fps)}


def diagnose(sname: str, row: dict[str, Any]) -> list[str]:
    """Missed targets of the video run of one scenario and the stage that loses each."""
    video, oracle = row["video"], row["oracle"]
    if video is None:
        return ["no video run"]
    s = video["scores"]
    ev_report = video["events"] or {}
    out: list[str] = []
    within, no_false = _event_ok(s)
    o_within, o_false = _event_ok(oracle["scores"]) if oracle else (True, True)
    truth_lug = (row["truth"] or {}).get("luggage", [])
    xy_err = s["luggage_xy_error_m"]
    lug_found = xy_err is not None and xy_err <= 1.0
    drop_ok = bool(ev_report.get("drop_offs"))
    if not within:
        if not o_within:
            stage = "event layer (fails on truth trajectories too)"
        elif truth_lug and not lug_found:
            stage = "luggage detection (no luggage track near the true bag: background/blobs/"
            stage += "blob-tracker mobility)"
        elif not drop_ok:
            stage = "drop-off (luggage track did not appear next to a person track: blob "
            stage += "split/combination)"
        else:
            stage = _event_timing_stage(video, row, ev_report, truth_lug)
        out.append(f"events not within ±{TARGETS['event_error_frames']} frames: {stage}")
    if not no_false:
        stage = "event layer" if not o_false else "tracking (spurious luggage/owner tracks)"
        if sname == "S3":
            out.append(f"S3 not silent: {stage}")
        else:
            out.append(f"{s['events']['false']} false events: {stage}")
    pi = s["persons_involved"]
    if pi["detected"] != pi["truth"]:
        o_pi = oracle["scores"]["persons_involved"] if oracle else pi
        if o_pi["detected"] != o_pi["truth"]:
            stage = "event layer / truth definition (wrong on truth trajectories too)"
        elif pi["detected"] > pi["truth"]:
            stage = "tracking (identity switches / fragments near the bag count as extra people)"
        else:
            stage = "tracking (people near the bag missed or merged)"
        out.append(f"persons involved {pi['detected']} ≠ {pi['truth']}: {stage}")
    if truth_lug and (xy_err is None or xy_err > TARGETS["luggage_xy_m"]):
        if not lug_found:
            stage = "luggage detection (no luggage track within 1 m)"
        else:
            stage = "ground-plane mapping of the luggage box (box bottom ≠ bag centre, shadow)"
        err = "none" if xy_err is None else f"{xy_err:.2f} m"
        out.append(f"luggage xy error {err} > {TARGETS['luggage_xy_m']} m: {stage}")
    g = s["tracking"]["ground"]
    if (g["MOTA"] or -1e9) < TARGETS["mota"] or (g["IDF1"] or -1e9) < TARGETS["idf1"]:
        out.append(_tracking_loss(g))
    return out


def _event_timing_stage(
    video: dict[str, Any],
    row: dict[str, Any],
    ev_report: dict[str, Any],
    truth_lug: list[dict[str, Any]],
) -> str:
    """The stage that puts the events off when the luggage and its drop-off were found:
    the luggage track's timing, or owner/attendance tracking."""
    s = video["scores"]
    errs = [m["error_frames"] for m in s["events"]["matched"]]
    t_drop = truth_lug[0].get("drop_frame") if truth_lug else None
    drops = sorted(int(d["frame"]) for d in ev_report.get("drop_offs", []))
    near = min(drops, key=lambda f: abs(f - t_drop)) if drops and t_drop else None
    if near is not None and abs(near - t_drop) > 25:
        return (
            f"luggage detection timing (drop-off detected at frame {near}, truth "
            f"{t_drop}: the luggage track starts {near - t_drop:+d} frames off; "
            f"matched errors {errs}, missed {s['events']['missed']})"
        )
    attend = _attendants(video, row["truth"] or {})
    who = (
        f"human tracks within 1 m of the bag while it is unattended in truth: "
        f"{attend} (a spurious or fragment track 'attends' it)"
        if attend
        else "owner track lost or switched near the bag"
    )
    return (
        f"owner/attendance tracking on the ground plane ({who}; drop-off at "
        f"{near} vs truth {t_drop}; matched errors {errs}, missed "
        f"{s['events']['missed']}, false {s['events']['false']})"
    )


def _tracking_loss(g: dict[str, Any]) -> str:
    """Why ground-plane tracking ``g`` (CLEAR-MOT / IDF1 scores) misses its targets: the
    largest of the FP, FN and IDSW losses."""
    gt = max(g["GT"], 1)
    parts = {
        "FP (ghost / fragment tracks: blobs, blob tracker, combination)": g["FP"] / gt,
        "FN (missed objects: background / blobs / min track length)": g["FN"] / gt,
        "IDSW (association)": g["IDSW"] / gt,
    }
    worst = max(parts, key=lambda k: parts[k])
    return (
        f"ground MOTA {g['MOTA']:.3f} / IDF1 {g['IDF1']:.3f} below "
        f"{TARGETS['mota']}: largest loss {worst} = {parts[worst]:.2f} of GT "
        f"(FP {g['FP'] / gt:.2f}, FN {g['FN'] / gt:.2f}, IDSW {g['IDSW'] / gt:.3f})"
    )


def _fmt_frames(frames: list[int], truth: list[int]) -> str:
    if not frames:
        return "none"
    parts = []
    for f in frames:
        if truth:
            err = f - min(truth, key=lambda t: abs(t - f))
            parts.append(f"{f} ({err:+d})")
        else:
            parts.append(str(f))
    return ", ".join(parts)


def _xy(report: dict[str, Any] | None, truth_xy: list[float] | None) -> str:
    if not report or not report.get("luggage"):
        return "none"
    import math

    items = report["luggage"]
    if truth_xy is not None:
        items = sorted(items, key=lambda it: math.dist(it["xy"], truth_xy))
    x, y = items[0]["xy"]
    more = f" (+{len(items) - 1})" if len(items) > 1 else ""
    return f"({x:.2f}, {y:.2f}){more}"


def _table1_lines(rows: dict[str, Any], ref: dict[str, Any]) -> list[str]:
    """Table 1 of one seed: warning and alarm frames (truth, video, oracle, paper)."""
    lines: list[str] = [
        "| seq | warning truth | warning video | warning oracle | warning paper | "
        "alarm truth | alarm video | alarm oracle | alarm paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for sname, row in rows.items():
        truth = row["truth"]
        paper = ref["paper_result"].get(row.get("ref", sname), {})
        cells = [sname]
        for kind in ("warning", "alarm"):
            tf = _frames(truth, kind)
            cells.append(", ".join(map(str, tf)) or "none")
            cells.append(_fmt_frames(_frames((row["video"] or {}).get("events"), kind), tf))
            cells.append(_fmt_frames(_frames((row["oracle"] or {}).get("events"), kind), tf))
            pf = paper.get(f"{kind}_frame")
            cells.append(str(pf) if pf is not None else "none")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _luggage_lines(rows: dict[str, Any], ref: dict[str, Any]) -> list[str]:
    """Table 1 continued: luggage position (m) and persons involved."""
    lines: list[str] = [
        "",
        "| seq | luggage xy truth | video (error m) | oracle | paper | "
        "persons truth | video | oracle | paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for sname, row in rows.items():
        truth = row["truth"] or {}
        paper = ref["paper_result"].get(row.get("ref", sname), {})
        txy = truth["luggage"][0]["xy"] if truth.get("luggage") else None
        v = row["video"]
        verr = v["scores"]["luggage_xy_error_m"] if v else None
        vxy = _xy(v["events"] if v else None, txy)
        if verr is not None:
            vxy += f" [{verr:.2f}]"
        oxy = _xy((row["oracle"] or {}).get("events"), txy)
        pxy = paper.get("luggage_xy")
        lines.append(
            "| "
            + " | ".join(
                [
                    sname,
                    f"({txy[0]:.2f}, {txy[1]:.2f})" if txy else "none",
                    vxy,
                    oxy,
                    f"({pxy[0]:.2f}, {pxy[1]:.2f})" if pxy else "—",
                    str(truth.get("persons_involved", "—")),
                    str(v["scores"]["persons_involved"]["detected"]) if v else "—",
                    str(row["oracle"]["scores"]["persons_involved"]["detected"])
                    if row["oracle"]
                    else "—",
                    str(paper.get("persons", "—")),
                ]
            )
            + " |"
        )
    return lines


def _no_context_counts(entry: dict[str, Any] | None) -> dict[str, Any]:
    """The event counts of a run entry's ``events_no_context`` report ({} if none)."""
    nc = (entry or {}).get("events_no_context") or {}
    return nc.get("counts") or {}


def _false_events(entry: dict[str, Any] | None) -> str:
    """False events without the contextual rule of a run entry, as a table cell."""
    if not entry:
        return "—"
    nc = entry["scores"].get("events_no_context")
    return str(nc["events"]["false"]) if nc else "—"


def _table2_lines(rows: dict[str, Any], ref: dict[str, Any]) -> list[str]:
    """Table 2 of one seed: event counts without the contextual rule."""
    lines: list[str] = [
        "",
        "### Table 2: without the contextual rule (video run; oracle in brackets)",
        "",
        "| seq | tracked persons | tracked luggage | drop-off events | warning events | "
        "alarm events | false events | paper (persons/luggage/drop/warn/alarm) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    t2 = ref["paper_without_contextual_rule"]
    for sname, row in rows.items():
        vc, oc = _no_context_counts(row["video"]), _no_context_counts(row["oracle"])
        cells = [sname]
        for key in (
            "tracked_persons",
            "tracked_luggage",
            "drop_off_events",
            "warning_events",
            "alarm_events",
        ):
            cells.append(f"{vc.get(key, '—')} ({oc.get(key, '—')})")
        cells.append(f"{_false_events(row['video'])} ({_false_events(row['oracle'])})")
        paper_keys = (
            "tracked_persons",
            "tracked_luggage",
            "drop_off_events",
            "warning_events",
            "alarm_events",
        )
        cells.append("/".join(str(t2[k].get(row.get("ref", sname), "—")) for k in paper_keys))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _f3(x: float | None) -> str:
    """``x`` with 3 decimals, or a dash."""
    return "—" if x is None else f"{x:.3f}"


def _tracking_lines(rows: dict[str, Any]) -> list[str]:
    """Tracking table of one seed (video runs): ground plane and image metrics."""
    lines: list[str] = [
        "",
        "### Tracking (video run): ground plane at 1 m, image at IoU 0.5",
        "",
        "| seq | ground MOTA | ground IDF1 | ground MOTP (m) | FP | FN | IDSW | GT | "
        "image MOTA | image IDF1 | track ids / truth ids | frames/s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for sname, row in rows.items():
        v = row["video"]
        if not v:
            continue
        g, im = v["scores"]["tracking"]["ground"], v["scores"]["tracking"]["image"]
        fps = (v["scores"].get("timing") or {}).get("frames_per_s")
        lines.append(
            f"| {sname} | {_f3(g['MOTA'])} | {_f3(g['IDF1'])} | {_f3(g['MOTP'])} | "
            f"{g['FP']} | {g['FN']} | {g['IDSW']} | {g['GT']} | {_f3(im['MOTA'])} | "
            f"{_f3(im['IDF1'])} | {g['n_track_ids']} / {g['n_truth_ids']} | "
            f"{'—' if fps is None else f'{fps:.1f}'} |"
        )
    return lines


def _missed_lines(rows: dict[str, Any]) -> list[str]:
    """The missed targets of one seed and the stage that loses them."""
    lines: list[str] = ["", "### Targets missed and the stage that loses them", ""]
    any_miss = False
    for sname, row in rows.items():
        for msg in diagnose(sname, row):
            any_miss = True
            lines.append(f"* **{sname}**: {msg}")
    if not any_miss:
        lines.append("All targets met.")
    return lines


def render_markdown(data: dict[str, Any]) -> str:
    ref = data["reference"]
    lines = [
        "# PETS 2006 left-luggage results on vigil datasets (Table 1 / Table 2 style)",
        "",
        "Regenerate: `.venv/bin/python -m bench.pets_tables --data DATA --runs RUNS "
        "--seeds 0 3 --make` (see `bench/pets_tables.py`).",
        "",
        "* **truth**: `truth/events.json` of the dataset (PETS rules on true positions);",
        "* **video**: the full pipeline on rendered pixels (`vigil run`), errors in frames "
        "against the truth in brackets;",
        "* **oracle**: the event layer on the truth trajectories (persons visible > 0.2, "
        "luggage once set down; `vigil run --from-truth`) — the upper bound;",
        "* **paper**: the paper's own result on the real PETS 2006 data (Table 1).",
        "",
        "Seed 0 is the canonical script (it reproduces PETS Table 1 exactly); other seeds "
        "jitter appearances, waypoints, times and speeds and are held out (no parameter "
        "was tuned on them or on seed 0; tuning used the seven full pets-s1…s7 "
        "datasets of seed 1).",
        "",
        "Frames/s are wall-clock rates of the whole run on the shared 2-core machine "
        "(other engineers' jobs ran at the same time, load average 3–9), so they vary "
        "with the load, not only with the scenario; see `bench/results/speed_video.md`.",
        "",
    ]
    for seed, rows in data["seeds"].items():
        lines += [f"## Seed {seed}", "", "### Table 1: events, luggage, persons", ""]
        lines += _table1_lines(rows, ref)
        lines += _luggage_lines(rows, ref)
        lines += _table2_lines(rows, ref)
        lines += _tracking_lines(rows)
        lines += _missed_lines(rows)
        lines.append("")
    return "\n".join(lines)


def _summary_json(data: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {"targets": TARGETS, "seeds": {}}
    for seed, rows in data["seeds"].items():
        srows = {}
        for sname, row in rows.items():
            entry: dict[str, Any] = {
                "truth": row["truth"]
                and {k: row["truth"].get(k) for k in ("events", "luggage", "persons_involved")}
            }
            for src in ("video", "oracle"):
                e = row[src]
                if e:
                    s = e["scores"]
                    entry[src] = {
                        "events": s["events"],
                        "luggage_xy_error_m": s["luggage_xy_error_m"],
                        "persons_involved": s["persons_involved"],
                        "events_no_context": s.get("events_no_context"),
                        "tracking": {
                            v: {
                                k: s["tracking"][v][k]
                                for k in ("MOTA", "IDF1", "MOTP", "FP", "FN", "IDSW", "GT")
                            }
                            for v in ("ground", "image")
                            if "MOTA" in s["tracking"].get(v, {})
                        },
                        "timing": s.get("timing"),
                        "report": e["events"],
                    }
            entry["missed_targets"] = diagnose(sname, row)
            srows[sname] = entry
        out["seeds"][seed] = srows
    out["paper"] = data["reference"]["paper_result"]
    out["paper_without_contextual_rule"] = data["reference"]["paper_without_contextual_rule"]
    return out


def _make(data_dir: Path, runs: Path, seeds: list[int], scenarios: list[int | str]) -> None:
    vigil = [sys.executable, "-c", "from bench.cli import main; main()"]
    for seed in seeds:
        for n in scenarios:
            ds = data_dir / f"{scenario_dir(n)}-seed{seed}"
            if not (ds / "manifest.json").is_file():
                print(f"skipping {ds}: no dataset", file=sys.stderr)
                continue
            base = runs / f"{scenario_dir(n)}-seed{seed}"
            for sub, extra in (("video", []), ("truth", ["--from-truth"])):
                out = base / sub
                subprocess.run(
                    [*vigil, "run", str(ds), "--out", str(out), "--force", *extra], check=True
                )
                subprocess.run([*vigil, "score", str(out)], check=True)


def _scenario_arg(text: str) -> int | str:
    if text in NAMED:
        return text
    if text.isdigit() and 1 <= int(text) <= 7:
        return int(text)
    raise argparse.ArgumentTypeError(f"{text!r}: a PETS sequence 1-7 or one of {sorted(NAMED)}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="PETS Table 1/2 style tables from run dirs")
    ap.add_argument("--runs", type=Path, required=True)
    ap.add_argument("--data", type=Path, help="dataset root (for --make)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument(
        "--scenarios",
        type=_scenario_arg,
        nargs="+",
        default=list(range(1, 8)),
        help="PETS sequence numbers 1-7, or busy (pets-busy, referenced to S7)",
    )
    ap.add_argument("--make", action="store_true", help="run and score the pipelines first")
    ap.add_argument("--out", type=Path, default=Path("bench/results/pets_table1.md"))
    args = ap.parse_args(argv)
    if args.make:
        if args.data is None:
            ap.error("--make needs --data")
        _make(args.data, args.runs, args.seeds, args.scenarios)
    data = collect(args.runs, args.seeds, args.scenarios)
    md = render_markdown(data)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(md)
    args.out.with_suffix(".json").write_text(json.dumps(_summary_json(data), indent=2))
    print(md)


if __name__ == "__main__":
    main()
