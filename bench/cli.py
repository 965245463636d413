"""The ``vigil`` command line (Typer).

Every command prints one clear line and exits non-zero on bad input
(:class:`~contracts.errors.VigilError`); no tracebacks for user errors.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from contracts.errors import VigilError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="vigil: simulated people-tracking and event-recognition testbed.",
)
console = Console(stderr=True)
out = Console()


@app.command("scenarios")
def scenarios_cmd() -> None:
    """List registered scenarios with one-line descriptions."""
    from scenarios.registry import describe, registered

    table = Table("scenario", "description", box=None)
    for name, path in registered().items():
        table.add_row(name, describe(path))
    out.print(table)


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
) -> None:
    """Simulate a scenario and write a dataset with exact ground truth."""
    from scenarios.budget import check_budget, check_duration
    from scenarios.registry import resolve

    if duration is not None:
        check_duration(duration, field="--duration")
    spec, src = resolve(scenario)
    field = "--duration" if duration is not None else "duration"
    check_budget(spec, duration, render=not no_render, field=field, lasers=not no_lasers)
    from sim.generate import generate  # after the checks: a bad request ends before the import
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} ticks"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=console,
        disable=not console.is_terminal,
    ) as prog:
        task = prog.add_task(f"{spec.name} seed {seed}", total=None)

        def cb(done: int, total: int) -> None:
            prog.update(task, completed=done, total=total)

        path, summary = generate(
            spec,
            out_dir,
            seed=seed,
            duration=duration,
            render=not no_render,
            force=force,
            spec_source=str(src),
            progress=cb,
            workers=workers,
            lasers=not no_lasers,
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


@app.command("verify")
def verify_cmd(dataset: Annotated[Path, typer.Argument(help="dataset directory")]) -> None:
    """Check every file of a dataset against the sha256 sums in its manifest."""
    from sim.dataset import verify_dataset

    problems = verify_dataset(dataset)
    if problems:
        for p in problems:
            out.print(f"{dataset}/{p}")
        raise typer.Exit(1)
    out.print(f"{dataset}: all files match the manifest")


@app.command("truth")
def truth_cmd(dataset: Annotated[Path, typer.Argument(help="dataset directory")]) -> None:
    """Print a dataset's left-luggage truth (truth/events.json)."""
    from sim.dataset import read_manifest

    read_manifest(dataset)
    out.print_json(json.dumps(json.loads((dataset / "truth" / "events.json").read_text())))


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
    from pipeline.run import run_dataset

    cfg = None
    if config is not None:
        try:
            cfg = json.loads(config.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise VigilError(f"cannot read config ({exc})", file=config) from None
        if not isinstance(cfg, dict):
            raise VigilError("a config file holds a JSON object of overrides", file=config)
    if from_truth:
        from bench.oracle import run_from_truth
        from pipeline.run import config_for_dataset, pipeline_kind
        from sim.dataset import read_manifest

        if pipeline_kind(read_manifest(dataset), dataset / "manifest.json") != "video":
            raise VigilError(
                "--from-truth is for camera datasets (a laser run already holds its "
                "truth-input upper bound in activity.json)",
                file=dataset / "manifest.json",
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


@app.command("score")
def score_cmd(run_dir: Annotated[Path, typer.Argument(help="run directory")]) -> None:
    """Score a run against its dataset's truth: write RUNDIR/scores.json and print a table."""
    from bench.score import score_run

    s = score_run(run_dir)

    def fmt(v: object, nd: int = 3) -> str:
        if v is None:
            return "—"
        if isinstance(v, float):
            return f"{v:.{nd}f}"
        return str(v)

    ev = s["events"]
    table = Table("metric", "value", title=f"{s['scenario']} ({run_dir})", box=None)
    for m in ev["matched"]:
        table.add_row(
            f"{m['type']} frame", f"{m['frame']} (truth {m['gt_frame']}, {m['error_frames']:+d})"
        )
    table.add_row("events missed / false", f"{ev['missed']} / {ev['false']}")
    table.add_row("luggage xy error (m)", fmt(s["luggage_xy_error_m"]))
    pi = s["persons_involved"]
    table.add_row("persons involved", f"{pi['detected']} (truth {pi['truth']})")
    tr = s.get("tracking", {})
    for view in ("ground", "image"):
        v = tr.get(view)
        if isinstance(v, dict) and "MOTA" in v:
            table.add_row(
                f"{view} MOTA / IDF1 / MOTP",
                f"{fmt(v['MOTA'])} / {fmt(v['IDF1'])} / {fmt(v['MOTP'])}",
            )
            table.add_row(f"{view} FP / FN / IDSW", f"{v['FP']} / {v['FN']} / {v['IDSW']}")
    lt = s.get("laser", {}).get("tracking") if s.get("source") != "laser" else None
    if isinstance(lt, dict) and "MOTA" in lt:  # the laser sub-run of a mixed scene
        table.add_row("laser MOTA / IDF1", f"{fmt(lt['MOTA'])} / {fmt(lt.get('IDF1'))}")
    fps = s.get("timing", {}).get("frames_per_s")
    if fps:
        table.add_row("pipeline frames/s", fmt(fps, 1))
    out.print(table)
    out.print(f"scores written to {Path(run_dir) / 'scores.json'}", soft_wrap=True)


@app.command("bench")
def bench_cmd(
    suite_name: Annotated[str, typer.Argument(metavar="SUITE", help="built-in suite or file")],
    out_dir: Annotated[Path, typer.Option("--out", help="bench directory (resumable)")],
    workers: Annotated[int, typer.Option(help="local worker processes")] = 1,
    ray: Annotated[
        str | None, typer.Option("--ray", help="run on a Ray cluster: ADDRESS, 'auto' or 'local'")
    ] = None,
) -> None:
    """Generate, run, score and aggregate a benchmark suite; write report.md/.html."""
    from bench.report import write_report
    from bench.suite import expand, load_suite, run_suite

    suite, _ = load_suite(suite_name)
    if workers < 1:
        raise VigilError(f"must be at least 1 (got {workers})", field="--workers")
    n = len(expand(suite))
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} cells"),
        TimeElapsedColumn(),
        console=console,
        disable=not console.is_terminal,
    ) as prog:
        task = prog.add_task(f"bench {suite.name}", total=n)

        def cb(done: int, total: int, cell: str) -> None:
            prog.update(task, completed=done, description=f"bench {suite.name}: {cell}")

        res = run_suite(suite, out_dir, workers=workers, ray_address=ray, progress=cb)
    md, html_path = write_report(out_dir)
    out.print(f"{len(res.records)} cells done, {len(res.failures)} failed in {res.wall_s:.0f} s")
    for f in res.failures:
        out.print(f"  failed: {f['cell']}: {escape(f['error'])}")
    out.print(f"results: {Path(out_dir) / 'results.json'}")
    out.print(f"report:  {md} and {html_path}")
    if res.failures:
        raise typer.Exit(1)


def _f3(v: object) -> str:
    return f"{v:.3f}" if isinstance(v, float) else "—"


@app.command("demo")
def demo_cmd(
    out_dir: Annotated[Path, typer.Option("--out", help="where everything goes")] = Path(
        "out/demo"
    ),
    workers: Annotated[int, typer.Option(help="worker processes")] = 2,
) -> None:
    """The main job: a PETS scenario and a laser lab scene, generated, run, scored,
    reported and recorded for rerun."""
    from bench.demo import run_demo

    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=console,
    ) as prog:
        tasks: dict[str, Any] = {}

        def cb(stage: str, done: int, total: int) -> None:
            key = stage.split(" ")[0]
            if key not in tasks:
                tasks[key] = prog.add_task(stage, total=total)
            prog.update(tasks[key], completed=done, total=total, description=stage)

        res = run_demo(out_dir, workers=workers, progress=cb)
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
) -> None:
    """Write a rerun recording of a dataset (and of a run's outputs) for inspection."""
    from bench.rerun_view import write_recording

    if stride < 1:
        raise VigilError(f"must be at least 1 (got {stride})", field="--stride")
    summary = write_recording(path, rrd, stride=stride, max_frames=max_frames)
    out.print(
        f"recording written to {rrd} ({summary['frames_logged']} images, "
        f"{len(summary['entities'])} entity groups)"
    )
    if spawn:
        import shutil
        import subprocess

        viewer = shutil.which("rerun")
        if viewer is None or not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            out.print("no display here: open it elsewhere with `rerun " + str(rrd) + "`")
        else:
            subprocess.Popen([viewer, str(rrd)])


def main() -> None:
    """Console-script entry point: user errors become one line on stderr and exit code 2."""
    try:
        rc = app(standalone_mode=False)
    except VigilError as exc:
        # escape: a spec's own text ("[/x]" as a key) must not be read as rich markup
        console.print(f"[red]error:[/red] {escape(exc.message)}", highlight=False, soft_wrap=True)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except (typer.Abort, KeyboardInterrupt):
        console.print("aborted")
        sys.exit(130)
    except Exception as exc:  # click usage errors
        import click

        if isinstance(exc, click.ClickException):
            exc.show()
            sys.exit(exc.exit_code)
        raise
    # standalone_mode=False returns typer.Exit codes (and 130 for Ctrl-C) instead of raising
    if isinstance(rc, int) and rc != 0:
        if rc == 130:
            console.print("aborted")
        sys.exit(rc)


if __name__ == "__main__":
    main()
