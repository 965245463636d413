"""The ``vigil`` command line (Typer).

Every command prints one clear line and exits non-zero on bad input
(:class:`~contracts.errors.VigilError`); no tracebacks for user errors.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from bench.report import _fmt
from contracts import progress
from contracts.errors import VigilError

_HELP = """vigil: simulated people-tracking and event-recognition testbed.

Progress goes to stderr: bars on a terminal, otherwise one plain line per task every 5 s
(VIGIL_PROGRESS_PERIOD) and every 10 %, whichever is rarer, plus a final line;
VIGIL_PROGRESS=plain|quiet forces a mode. --quiet and --json may also follow the command
(vigil generate pets-s1 --out DIR --json); --json prints the command's result as one JSON
document on stdout (README: "Command-line output").

Exit status: 0 ok; 1 the work ran and something failed; 2 bad input or usage; 130
interrupted."""

app = typer.Typer(
    add_completion=False,
    help=_HELP,
    context_settings={"help_option_names": ["-h", "--help"]},
    pretty_exceptions_enable=False,
)
console = Console(stderr=True)
out = Console()
#: the global options of this invocation (set by the app callback)
_opts = {"quiet": False, "json": False}


def _note(text: str) -> None:
    """A non-error remark on stderr (silenced by ``--quiet``)."""
    if not _opts["quiet"]:
        console.print(text, highlight=False)


def _result(doc: dict[str, Any]) -> None:
    """With ``--json``: the command's result as one JSON document on stdout (the human
    lines are silenced then); without it, nothing."""
    if _opts["json"]:
        sys.stdout.write(json.dumps(doc, sort_keys=True, default=str) + "\n")
        sys.stdout.flush()


def _workers(n: int, flag: str = "--workers", force: bool = False) -> int:
    """Check a worker count: at least 1, and capped at the CPU count unless ``force``
    (``--force-workers``); a cap is reported on stderr."""
    if n < 1:
        raise VigilError(f"must be at least 1 (got {n})", field=flag)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    cpus = max(1, cpus or 1)
    if n > cpus and not force:
        _note(f"note: {flag} {n} capped at {cpus} (the CPU count); --force-workers to override")
        return cpus
    return n


ForceWorkers = Annotated[
    bool, typer.Option("--force-workers", help="allow more worker processes than CPUs")
]


@app.command("scenarios")
def scenarios_cmd() -> None:
    """List registered scenarios with one-line descriptions."""
    from scenarios.registry import describe, registered

    table = Table("scenario", "description", box=None)
    rows = [{"name": name, "description": describe(path)} for name, path in registered().items()]
    for row in rows:
        table.add_row(row["name"], row["description"])
    out.print(table)
    _result({"scenarios": rows})


@app.command("generate")
def generate_cmd(
    scenario: Annotated[str, typer.Argument(help="registered name or spec file path")],
    out_dir: Annotated[Path, typer.Option("--out", help="dataset directory to create")],
    seed: Annotated[int, typer.Option(help="seed of every random generator")] = 0,
    duration: Annotated[float | None, typer.Option(help="override the scenario length, s")] = None,
    no_render: Annotated[bool, typer.Option("--no-render", help="write truth only (fast)")] = False,
    force: Annotated[bool, typer.Option(help="replace an existing dataset")] = False,
    workers: Annotated[
        int, typer.Option(help="camera rendering processes (output does not depend on it)")
    ] = 2,
    no_lasers: Annotated[
        bool,
        typer.Option(
            "--no-lasers", help="skip laser scans (they are written even with --no-render)"
        ),
    ] = False,
    force_workers: ForceWorkers = False,
    camera: Annotated[
        list[str] | None,
        typer.Option(
            "--camera",
            help="camera to write (repeatable; default every camera: PETS scenarios have "
            "cam3, cam1, cam2, cam4)",
        ),
    ] = None,
    render_profile: Annotated[
        str,
        typer.Option(
            "--render-profile",
            help="camera renderer: default (byte-stable frames) or fast (one draw call, "
            "no multisampling; recorded in the manifest)",
        ),
    ] = "default",
) -> None:
    """Simulate a scenario and write a dataset with exact ground truth."""
    from contracts.outputs import check_output
    from scenarios.budget import check_budget, check_duration
    from scenarios.registry import resolve

    check_output(out_dir, "dataset", force=force)  # before any work: fail in one line now
    workers = _workers(workers, force=force_workers)
    if duration is not None:
        check_duration(duration, field="--duration")
    spec, src = resolve(scenario)
    field = "--duration" if duration is not None else "duration"
    if camera:
        names = [c.name for c in spec.sensors.cameras]
        for name in camera:
            if name not in names:
                raise VigilError(
                    f"no camera named {name!r} in {spec.name} (cameras: "
                    f"{', '.join(names) or 'none'})",
                    field="--camera",
                )
    check_budget(
        spec, duration, render=not no_render, field=field, lasers=not no_lasers,
        cameras=camera or None,
    )  # fmt: skip
    if render_profile not in ("default", "fast"):  # sim.render_fast.PROFILES
        raise VigilError(
            f"unknown render profile {render_profile!r} (one of default, fast)",
            field="--render-profile",
        )
    from sim.generate import generate  # after the checks: a bad request ends before the import

    # progress: sim.generate reports the simulated ticks or the rendered frames per camera
    path, summary = generate(
        spec,
        out_dir,
        seed=seed,
        duration=duration,
        render=not no_render,
        force=force,
        spec_source=str(src),
        workers=workers,
        lasers=not no_lasers,
        cameras=camera or None,
        render_profile=render_profile,
    )
    ev = summary["events"]
    tm = summary["timing"]
    msg = ", ".join(f"{e['type']} at frame {e['frame']}" for e in ev["events"]) or "no events"
    out.print(f"dataset written to {path}")
    out.print(
        f"  {summary['ticks']} ticks, frames per camera {summary['frames']}, "
        f"{tm['total_s']:.1f} s wall; truth: {msg}"
    )
    check = ev.get("reference_check")
    if check is not None:
        state = "matches" if check["matches_reference"] else "deviates from"
        extra = "" if check["matches_reference"] else ": " + "; ".join(check["deviations"])
        out.print(f"  truth {state} the scenario's reference ({check['source']}){extra}")
    cams = summary.get("cameras") or [c.name for c in spec.sensors.cameras]
    _result(
        {
            "dataset": str(path),
            "scenario": spec.name,
            "seed": seed,
            "ticks": summary["ticks"],
            "frames": dict(zip(cams, summary["frames"], strict=False)),
            "seconds": tm["total_s"],
            "events": ev["events"],
            "reference_check": check,
        }
    )


@app.command("verify")
def verify_cmd(dataset: Annotated[Path, typer.Argument(help="dataset directory")]) -> None:
    """Check every file of a dataset against the sha256 sums in its manifest."""
    from contracts.io import verify_dataset

    problems = verify_dataset(dataset)
    _result({"dataset": str(dataset), "ok": not problems, "problems": list(problems)})
    if problems:
        for p in problems:
            out.print(f"{dataset}/{p}")
        raise typer.Exit(1)
    out.print(f"{dataset}: all files match the manifest")


@app.command("truth")
def truth_cmd(dataset: Annotated[Path, typer.Argument(help="dataset directory")]) -> None:
    """Print a dataset's left-luggage truth (truth/events.json)."""
    from contracts import paths
    from contracts.io import read_manifest, read_model
    from contracts.models import TruthEvents

    read_manifest(dataset)
    doc = read_model(dataset / paths.TRUTH_EVENTS, TruthEvents, root=dataset)
    out.print_json(json.dumps(doc))
    _result(doc)


@app.command("run")
def run_cmd(
    dataset: Annotated[Path, typer.Argument(help="dataset directory")],
    out_dir: Annotated[Path, typer.Option("--out", help="run directory to write")],
    force: Annotated[bool, typer.Option(help="replace a previous run in --out")] = False,
    from_truth: Annotated[
        bool,
        typer.Option(
            "--from-truth",
            help="oracle: feed the truth trajectories (visibility-filtered) as tracks "
            "to the event layer (upper bound)",
        ),
    ] = False,
    config: Annotated[
        Path | None, typer.Option(help="JSON file of pipeline config overrides")
    ] = None,
) -> None:
    """Run the pipeline(s) that fit the dataset's sensors and write RUNDIR."""
    t0 = time.perf_counter()
    from contracts.io import read_json
    from contracts.outputs import check_output
    from pipeline.run import run_dataset

    check_output(out_dir, "run", force=force)  # before reading anything
    # a JSON object of overrides (UTF-8); errors name the file, the field, the problem
    cfg = read_json(config) if config is not None else None
    if config is not None:
        from pipeline.run import config_for_dataset

        try:  # checked before any work, and the error names the config file
            cfg = config_for_dataset(dataset, cfg)
        except VigilError as exc:
            raise exc.with_file(f"--config {config}") from None
    if from_truth:
        from bench.oracle import run_from_truth
        from contracts import paths
        from contracts.io import read_manifest
        from pipeline.run import config_for_dataset, pipeline_kind

        if pipeline_kind(read_manifest(dataset), dataset / paths.MANIFEST) != "video":
            raise VigilError(
                "--from-truth is for camera datasets (a laser run already holds its "
                "truth-input upper bound in activity.json)",
                file=dataset / paths.MANIFEST,
            )
        doc = run_from_truth(dataset, out_dir, force=force, config=config_for_dataset(dataset, cfg))
    else:
        # the overrides are applied to the config type of the dataset's pipeline
        doc = run_dataset(dataset, out_dir, force=force, config=cfg)
    gaps = doc.get("n_gaps", 0)
    ev = doc.get("events")
    out.print(f"run written to {out_dir} ({doc.get('pipeline')} pipeline)", soft_wrap=True)
    for name, rel in (doc.get("sub_runs") or {}).items():
        out.print(f"  {name} pipeline run written to {out_dir / rel}", soft_wrap=True)
    if isinstance(ev, dict) and "n" in ev:
        out.print(
            f"  {ev['n']} events, {ev.get('persons_involved', 0)} persons involved"
            + (f"; {gaps} unreadable frames skipped (listed in run.json)" if gaps else ""),
            soft_wrap=True,
        )
    elif doc.get("pipeline") == "laser" and gaps:
        out.print(f"  {gaps} laser scans missing or unreadable, skipped (listed in run.json)")
    _result(
        {
            "run": str(out_dir),
            "pipeline": doc.get("pipeline"),
            "sub_runs": {k: str(out_dir / v) for k, v in (doc.get("sub_runs") or {}).items()},
            "events": ev.get("n") if isinstance(ev, dict) else None,
            "persons_involved": ev.get("persons_involved") if isinstance(ev, dict) else None,
            "gaps": gaps,
            "seconds": time.perf_counter() - t0,
        }
    )


def _scores_table(s: dict[str, Any], title: str) -> Table:
    """The summary table of a scores document (only the blocks it has)."""
    table = Table("metric", "value", title=f"{s.get('scenario')} ({title})", box=None)
    ev = s.get("events")
    if ev is not None:
        for m in ev["matched"]:
            table.add_row(
                f"{m['type']} frame",
                f"{m['frame']} (truth {m['gt_frame']}, {m['error_frames']:+d})",
            )
        table.add_row("events missed / false", f"{ev['missed']} / {ev['false']}")
        table.add_row("luggage xy error (m)", _fmt(s.get("luggage_xy_error_m")))
        pi = s.get("persons_involved") or {}
        table.add_row("persons involved", f"{pi.get('detected')} (truth {pi.get('truth')})")
    for kind, b in (s.get("event_types") or {}).items():
        if b.get("truth") or b.get("predicted"):
            errs = ", ".join(f"{m['error_frames']:+d}" for m in b.get("matched", []))
            table.add_row(
                f"{kind} detected / truth",
                f"{b['detected']} / {b['truth']}, {b['false']} false"
                + (f" (frame errors {errs})" if errs else ""),
            )
    tr = s.get("tracking", {})
    views = [("ground", tr.get("ground")), ("image person", tr.get("image"))]
    views.append(("image luggage", (tr.get("image") or {}).get("luggage")))
    views.append(("laser", (s.get("laser") or {}).get("tracking")))
    for view, v in views:
        if isinstance(v, dict) and "MOTA" in v:
            hota = f" / HOTA {_fmt(v['HOTA'])}" if "HOTA" in v else ""
            table.add_row(f"{view} MOTA / IDF1", f"{_fmt(v['MOTA'])} / {_fmt(v['IDF1'])}{hota}")
            table.add_row(f"{view} FP / FN / IDSW", f"{v['FP']} / {v['FN']} / {v['IDSW']}")
        for cls, m in ((v or {}).get("tracks_on_movers") or {}).items():
            table.add_row(
                f"{view} tracks on {cls}s",
                f"{m['tracks']} ({m['objects_tracked']} of {m['objects']} {cls}s tracked)",
            )
    fps = s.get("timing", {}).get("frames_per_s")
    if fps:
        table.add_row("pipeline frames/s", _fmt(fps, 1))
    return table


def _result_files(
    tracks: list[str],
    ground: Path | None,
    events: Path | None,
    laser: Path | None,
    results: Path | None,
) -> Any:
    """``ResultFiles`` from the score options (``--results DIR`` first, options override)."""
    from bench.score import ResultFiles, result_files_in

    rf = result_files_in(results) if results is not None else ResultFiles()
    for item in tracks:
        cam, sep, file = item.partition("=")
        if not sep or not cam or not file:
            raise VigilError(f"{item!r}: expected CAM=FILE", field="--tracks")
        rf.tracks[cam] = Path(file)
    for name, v in (("ground", ground), ("events", events), ("laser_tracks", laser)):
        if v is not None:
            setattr(rf, name, Path(v))
    for name, v in [*rf.tracks.items(), ("ground", rf.ground), ("events", rf.events),
                    ("laser_tracks", rf.laser_tracks)]:  # fmt: skip
        if v is not None and not Path(v).is_file():
            raise VigilError(f"no such file ({name})", file=v)
    return rf


@app.command("score")
def score_cmd(
    path: Annotated[Path, typer.Argument(help="run directory, or dataset with result files")],
    tracks: Annotated[
        list[str] | None,
        typer.Option("--tracks", help="CAM=FILE: MOTChallenge results (1-based), repeatable"),
    ] = None,
    ground: Annotated[Path | None, typer.Option(help="ground.csv: frame,id,x,y (m)")] = None,
    events: Annotated[Path | None, typer.Option(help="events.json (PETS warnings)")] = None,
    laser_tracks: Annotated[
        Path | None, typer.Option("--laser-tracks", help="laser_tracks.csv: t,id,x,y")
    ] = None,
    results: Annotated[
        Path | None, typer.Option(help="directory in the result layout (README)")
    ] = None,
    out_file: Annotated[Path | None, typer.Option("--out", help="scores.json to write")] = None,
) -> None:
    """Score a run (RUNDIR/scores.json) or result files made elsewhere against a dataset."""
    from bench.score import score_results, score_run

    given = bool(tracks) or any(v is not None for v in (ground, events, laser_tracks, results))
    if not (path / "manifest.json").is_file():  # a run directory; score_run names what's missing
        if given or out_file is not None:
            raise VigilError(
                "a run directory is scored from its own files; --tracks/--ground/--events/"
                "--laser-tracks/--results/--out need a dataset",
                file=path,
            )
        s = score_run(path)
        out.print(_scores_table(s, str(path)))
        out.print(f"scores written to {path / 'scores.json'}", soft_wrap=True)
        _result(_headline(s, path / "scores.json"))
        return
    target = _check_scores_out(out_file) if out_file is not None else None
    rf = _result_files(tracks or [], ground, events, laser_tracks, results)
    s = score_results(path, rf)
    out.print(_scores_table(s, "external results"))
    if target is not None:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f".{target.name}.partial-{os.getpid()}")
        tmp.write_text(json.dumps(s, indent=2))
        tmp.replace(target)
        out.print(f"scores written to {out_file}", soft_wrap=True)
    _result(_headline(s, out_file))


def _headline(s: dict[str, Any], file: Path | None) -> dict[str, Any]:
    """``score --json``: the headline metrics of a scores document (the full document is
    the scores file)."""
    ev = s.get("events")
    tr = s.get("tracking", {})
    views = {
        "ground": tr.get("ground"),
        "image": tr.get("image"),
        "image_luggage": (tr.get("image") or {}).get("luggage"),
        "laser": (s.get("laser") or {}).get("tracking"),
    }
    keys = ("MOTA", "IDF1", "HOTA", "FP", "FN", "IDSW")
    return {
        "scores_file": None if file is None else str(file),
        "scenario": s.get("scenario"),
        "events": None
        if ev is None
        else {
            "matched": [
                {k: m.get(k) for k in ("type", "frame", "gt_frame", "error_frames")}
                for m in ev["matched"]
            ],
            "missed": ev["missed"],
            "false": ev["false"],
        },
        "luggage_xy_error_m": s.get("luggage_xy_error_m"),
        "tracking": {
            view: {k: v[k] for k in keys if k in v}
            for view, v in views.items()
            if isinstance(v, dict) and "MOTA" in v
        },
        "frames_per_s": s.get("timing", {}).get("frames_per_s"),
    }


def _is_scores_file(path: Path) -> bool:
    """True if ``path`` is a scores document ``vigil score`` wrote (a small JSON object
    with ``scenario`` and ``source``), the only kind of file ``--out`` may replace."""
    try:
        doc = json.loads(path.read_text()) if path.stat().st_size < 16 << 20 else None
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and {"scenario", "source"} <= doc.keys()


def _check_scores_out(out_file: Path) -> Path:
    """``score --out`` checked before any work (:func:`contracts.outputs.check_output`):
    never a directory, a dangling link or a file other than a scores document; a missing parent
    directory is created, so it is checked as a directory to create."""
    from contracts.outputs import check_output

    if not os.path.lexists(out_file.parent) and out_file.name not in ("", ".", ".."):
        check_output(out_file.parent, "run")
        return Path(os.path.abspath(out_file))
    return check_output(out_file, "file", accept_file=_is_scores_file)


@app.command("bench")
def bench_cmd(
    suite_name: Annotated[str, typer.Argument(metavar="SUITE", help="built-in suite or file")],
    out_dir: Annotated[Path, typer.Option("--out", help="bench directory (resumable)")],
    workers: Annotated[int, typer.Option(help="local worker processes")] = 1,
    ray: Annotated[
        str | None,
        typer.Option("--ray", help="run on a Ray cluster: HOST:PORT, 'auto' or 'local'"),
    ] = None,
    force_workers: ForceWorkers = False,
) -> None:
    """Generate, run, score and aggregate a benchmark suite; write report.md/.html."""
    from bench.report import write_report
    from bench.suite import check_ray, expand, load_suite, run_suite
    from contracts.outputs import check_output

    check_output(out_dir, "bench")
    suite, _ = load_suite(suite_name)
    workers = _workers(workers, force=force_workers)
    if ray is not None:
        ray = check_ray(ray)  # a bad or unreachable address: one line, within 10 s
    expand(suite)  # every cell checked before any work
    # progress: run_suite reports the cells done/failed (and, in-process, each cell's work)
    res = run_suite(suite, out_dir, workers=workers, ray_address=ray)
    md, html_path = write_report(out_dir)
    _result(
        {
            "suite": suite.name,
            "results": str(Path(out_dir) / "results.json"),
            "report_md": str(md),
            "report_html": str(html_path),
            "cells": len(res.records) + len(res.failures),
            "done": len(res.records),
            "failed": len(res.failures),
            "failures": res.failures,
            "seconds": res.wall_s,
        }
    )
    out.print(f"{len(res.records)} cells done, {len(res.failures)} failed in {res.wall_s:.0f} s")
    for f in res.failures:
        out.print(f"  failed: {f['cell']}: {escape(f['error'])}")
    out.print(f"results: {Path(out_dir) / 'results.json'}")
    out.print(f"report:  {md} and {html_path}")
    if res.failures:
        raise typer.Exit(1)  # the work ran and cells failed: CI must see it


def _f3(v: object) -> str:
    return f"{v:.3f}" if isinstance(v, float) else "—"


@app.command("demo")
def demo_cmd(
    out_dir: Annotated[Path, typer.Option("--out", help="where everything goes")] = Path(
        "out/demo"
    ),
    workers: Annotated[int, typer.Option(help="worker processes")] = 2,
    force_workers: ForceWorkers = False,
) -> None:
    """The main job: a PETS scenario and a laser lab scene, generated, run, scored,
    reported and recorded for rerun."""
    from bench.demo import run_demo
    from contracts.outputs import check_output

    check_output(out_dir, "bench")
    workers = _workers(workers, force=force_workers)
    # progress: the bench cells, then the recordings (bench.demo)
    res = run_demo(out_dir, workers=workers)
    headline = []
    for rec in res["records"]:
        s = rec["scores"]
        tr = s.get("tracking") or (s.get("laser") or {}).get("tracking") or {}
        ev = s.get("events") or {}
        line = f"{rec['scenario']}: MOTA {_f3(tr.get('MOTA'))}, IDF1 {_f3(tr.get('IDF1'))}"
        if ev.get("matched") or ev.get("missed"):
            errs = [m["error_frames"] for m in ev.get("matched", [])]
            line += (
                f"; events matched {len(errs)} (frame errors {errs}), "
                f"missed {ev.get('missed')}, false {ev.get('false')}"
            )
        out.print(line)
        headline.append({"cell": rec["cell"], "scenario": rec["scenario"], "tracking": tr,
                         "events": ev or None})  # fmt: skip
    _result(
        {
            "results": str(res["results"]),
            "report_md": str(res["report_md"]),
            "report_html": str(res["report_html"]),
            "recordings": [str(r) for r in res["recordings"]],
            "cells": headline,
            "failures": res["failures"],
            "seconds": res["wall_s"],
        }
    )
    out.print(f"results:    {res['results']}")
    out.print(f"report:     {res['report_md']} and {res['report_html']}")
    for r in res["recordings"]:
        out.print(f"recording:  {r}   (open with: rerun {r})")
    out.print(f"done in {res['wall_s']:.0f} s")
    if res["failures"]:
        for f in res["failures"]:
            out.print(f"failed: {f['cell']}: {escape(f['error'])}")
        raise typer.Exit(1)


@app.command("view")
def view_cmd(
    path: Annotated[Path, typer.Argument(help="dataset or run directory")],
    rrd: Annotated[Path, typer.Option("--rrd", help="recording file to write")],
    stride: Annotated[int, typer.Option(help="log every N-th camera image")] = 1,
    max_frames: Annotated[int | None, typer.Option(help="log at most this many images")] = None,
    spawn: Annotated[bool, typer.Option(help="open the rerun viewer on the recording")] = False,
    screenshot_at: Annotated[
        list[int] | None,
        typer.Option(
            "--screenshot-at",
            help="also save RRD-STEM_FRAME.png beside the recording: the headless viewer "
            "at this frame (repeatable; needs a Vulkan driver, e.g. mesa-vulkan-drivers)",
        ),
    ] = None,
) -> None:
    """Write a rerun recording of a dataset (and of a run's outputs) for inspection."""
    from bench.rerun_view import check_rrd_target, write_recording

    if stride < 1:
        raise VigilError(f"must be at least 1 (got {stride})", field="--stride")
    if max_frames is not None and max_frames < 1:
        raise VigilError(f"must be at least 1 (got {max_frames})", field="--max-frames")
    rrd = check_rrd_target(rrd)
    shots = sorted(set(screenshot_at or []))
    if shots:
        from bench.rerun_shot import check_screenshot_targets

        check_screenshot_targets(rrd, shots)
    summary = write_recording(path, rrd, stride=stride, max_frames=max_frames)
    out.print(
        f"recording written to {rrd} ({summary['frames_logged']} images, "
        f"{len(summary['entities'])} entity groups)"
    )
    pngs = []
    if shots:
        from bench.rerun_shot import screenshots

        pngs = screenshots(rrd, shots, rrd.parent)
        for png in pngs:
            out.print(f"screenshot: {png}")
    _result({"rrd": str(rrd), "frames_logged": summary["frames_logged"],
             "entity_groups": len(summary["entities"]),
             "screenshots": [str(p) for p in pngs]})  # fmt: skip
    if spawn:
        import shutil
        import subprocess

        viewer = shutil.which("rerun")
        if viewer is None or not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            out.print("no display here: open it elsewhere with `rerun " + str(rrd) + "`")
        else:
            subprocess.Popen([viewer, str(rrd)])


@app.command("export")
def export_cmd(
    dataset: Annotated[Path, typer.Argument(help="dataset directory")],
    fmt: Annotated[str, typer.Option("--format", help="mot, coco, rosbag2 or ground")],
    out_dir: Annotated[Path, typer.Option("--out", help="export directory to create")],
    camera: Annotated[
        list[str] | None, typer.Option("--camera", help="camera to export (mot, coco; repeatable)")
    ] = None,
    boxes: Annotated[
        str, typer.Option(help="mot boxes: visible (as vigil score) or full (amodal, MOT17)")
    ] = "visible",
    force: Annotated[bool, typer.Option(help="replace a previous export in --out")] = False,
) -> None:
    """Export a dataset's truth for other tools: MOTChallenge, COCO, a ROS 2 bag, ground CSV."""
    from bench.export import export_dataset

    doc = export_dataset(dataset, fmt, out_dir, cameras=camera, force=force, boxes=boxes)
    _result({"format": fmt, "out": str(out_dir), **doc})
    out.print(f"{fmt} export written to {out_dir} in {doc['wall_s']:.1f} s", soft_wrap=True)
    frames = doc.get("frames")
    if frames and frames["linked"] + frames["copied"]:
        why = f" ({frames['reason']})" if frames.get("reason") else ""
        n = frames["linked"] + frames["copied"]
        out.print(f"  {n} frames placed as {frames['mode']}{why}", soft_wrap=True)
    for name, s in (doc.get("sequences") or doc.get("cameras") or {}).items():
        counts = s.get("gt_rows") or s.get("annotations")
        out.print(f"  {name}: {', '.join(f'{k} {v}' for k, v in counts.items())}", soft_wrap=True)
    for topic, t in (doc.get("topics") or {}).items():
        out.print(f"  {topic} ({t['type']}): {t['messages']} messages", soft_wrap=True)
    if fmt == "ground":
        out.print(f"  {', '.join(f'{k} {v}' for k, v in doc['rows'].items())} rows")


@app.command("check")
def check_cmd(
    scenario: Annotated[str, typer.Argument(help="registered name or spec file path")],
    seeds: Annotated[int, typer.Option(help="check seeds 0 … N−1")] = 2,
    duration: Annotated[
        float | None, typer.Option(help="simulate only this long, s (default: the spec's)")
    ] = None,
) -> None:
    """Generate a scenario truth-only twice per seed: determinism and valid files."""
    from bench.check import check_scenario

    if seeds < 1:
        raise VigilError(f"must be at least 1 (got {seeds})", field="--seeds")
    results = check_scenario(scenario, range(seeds), duration)
    table = Table("seed", "result", "s", "truth vs reference", box=None)
    for r in results:
        verdict = "ok" if r.ok else "FAILED: " + "; ".join(r.problems)
        table.add_row(str(r.seed), escape(verdict), f"{r.seconds:.1f}", escape(r.reference or "—"))
    out.print(table)
    bad = [r.seed for r in results if not r.ok]
    out.print(f"{scenario}: {len(results) - len(bad)}/{len(results)} seeds pass")
    _result(
        {
            "scenario": scenario,
            "seeds": [
                {
                    "seed": r.seed,
                    "ok": r.ok,
                    "problems": list(r.problems),
                    "seconds": r.seconds,
                    "reference": r.reference,
                }
                for r in results
            ],
            "passed": len(results) - len(bad),
            "failed": len(bad),
        }
    )
    if bad:
        raise typer.Exit(1)


def _version() -> str:
    """``vigil X.Y.Z`` from the installed package metadata."""
    from importlib import metadata

    try:
        return f"vigil {metadata.version('vigil')}"
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a bare checkout
        return "vigil (version unknown: package not installed)"


@app.callback(invoke_without_command=True)
def _global_options(
    ctx: typer.Context,
    version: Annotated[
        bool, typer.Option("--version", help="print the version and exit", is_eager=True)
    ] = False,
    quiet: Annotated[
        bool,
        typer.Option(
            "--quiet",
            help="no progress and no notes on stderr, only errors (stdout still has the result)",
        ),
    ] = False,
    json_out: Annotated[
        bool,
        typer.Option(
            "--json",
            help="print the command's result as one JSON document on stdout instead of text",
        ),
    ] = False,
) -> None:
    """The global options (see :data:`_HELP`)."""
    _opts["quiet"], _opts["json"] = quiet, json_out
    out.quiet = json_out  # --json: stdout carries only the JSON document
    progress.configure("quiet" if quiet else "auto")
    if version:
        out.print(_version(), highlight=False)
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:
        # bare `vigil`: the help text, then one error line and status 2 (a usage error);
        # with --json the help goes to stderr, so stdout stays empty as on every error
        with contextlib.redirect_stdout(sys.stderr if json_out else sys.stdout):
            typer.echo(ctx.get_help())  # typer's rich help prints itself to sys.stdout
        _error_line("no command given (usage: vigil [OPTIONS] COMMAND [ARGS]...)")
        raise typer.Exit(2)


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that every ``with`` block (partial dataset and
    run directories, locks) cleans up exactly as for Ctrl-C."""


def _on_sigterm(signum: int, frame: object) -> None:
    from contracts import interrupt

    interrupt.request(signum)  # raised again by the tick loop if this one is swallowed
    raise _Terminated()


def _on_sigint(signum: int, frame: object) -> None:
    from contracts import interrupt

    interrupt.request(signum)
    raise KeyboardInterrupt()


def _error_line(text: str) -> None:
    # escape: a spec's own text ("[/x]" as a key) must not be read as rich markup
    console.print(f"[red]error:[/red] {escape(text)}", highlight=False, soft_wrap=True)


def _usage_error(exc: Exception) -> int:
    """One line for a click usage error: the problem plus the usage hint; returns 2."""
    ctx = getattr(exc, "ctx", None)
    msg = " ".join(str(exc.format_message()).split())  # type: ignore[attr-defined]
    hint = ""
    if ctx is not None:
        usage = " ".join(ctx.get_usage().split()).removeprefix("Usage: ")
        hint = f" (usage: {usage}; `{ctx.command_path} -h` for help)"
    _error_line(msg + hint)
    return 2


def _stopping(exc: BaseException) -> bool:
    """True when ``exc`` is how a requested stop (Ctrl-C, SIGTERM) surfaced: the signal
    handler's :class:`KeyboardInterrupt` raised inside a C call is wrapped by it — ctypes
    reports it as ``ArgumentError('argument 3: _Terminated: ', ...)`` when SIGTERM lands
    while a GL call converts its arguments — so any exception escaping a command after a
    stop was requested (:func:`contracts.interrupt.requested`) is that stop."""
    from contracts import interrupt

    return interrupt.requested() is not None and isinstance(exc, Exception)


def _exit_status(exc: BaseException) -> int:
    """Map an exception escaping a command to an exit status, printing one line."""
    from typer._click.exceptions import ClickException

    if isinstance(exc, VigilError):
        _error_line(exc.message)
        return int(getattr(exc, "exit_code", 2))
    if isinstance(exc, typer.Exit):
        return int(exc.exit_code)
    if isinstance(exc, typer.Abort | KeyboardInterrupt) or _stopping(exc):
        console.print("aborted", highlight=False)
        return 130
    if isinstance(exc, ClickException):
        return _usage_error(exc) if exc.exit_code == 2 else exc.exit_code
    if os.environ.get("VIGIL_DEBUG"):
        raise exc
    if isinstance(exc, MemoryError):
        _error_line("out of memory (VIGIL_DEBUG=1 shows the traceback)")
        return 1
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        _error_line(f"{where}{exc.strerror or exc} (VIGIL_DEBUG=1 shows the traceback)")
        return 1
    detail = " ".join(str(exc).split())[:300]
    _error_line(
        f"internal error: {type(exc).__name__}: {detail} (a bug in vigil; VIGIL_DEBUG=1 "
        "shows the traceback)"
    )
    return 1


#: the global options also accepted after the command (``vigil generate ... --json``)
_GLOBAL_FLAGS = ("--quiet", "--json")


def _lift_global_flags(args: list[str]) -> list[str]:
    """Move ``--quiet``/``--json`` given after the command to the front (before a ``--``),
    where click expects the group's options; every other argument keeps its order."""
    end = args.index("--") if "--" in args else len(args)
    flags = [a for a in args[:end] if a in _GLOBAL_FLAGS]
    rest = [a for a in args[:end] if a not in _GLOBAL_FLAGS]
    return [*dict.fromkeys(flags), *rest, *args[end:]]


def main() -> None:
    """Console-script entry point. Exit status: 0 success; 1 the work ran and something
    failed; 2 bad input or usage (one line on stderr, nothing written); 130 interrupted
    (Ctrl-C or SIGTERM; partial outputs are removed)."""
    import signal

    signal.signal(signal.SIGTERM, _on_sigterm)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_sigint)
    try:
        rc = app(args=_lift_global_flags(sys.argv[1:]), standalone_mode=False, prog_name="vigil")
    except BaseException as exc:  # every way out gets one line and a status
        progress.close_all()  # no bar left running under the error line
        if isinstance(exc, SystemExit):
            raise
        sys.exit(_exit_status(exc))
    progress.close_all()
    # standalone_mode=False returns typer.Exit codes (and 130 for Ctrl-C) instead of raising
    if isinstance(rc, int) and rc != 0:
        if rc == 130:
            console.print("aborted", highlight=False)
        sys.exit(rc)


if __name__ == "__main__":
    main()
