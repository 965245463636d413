"""The ``vigil`` command line (Typer).

Every command prints one clear line and exits non-zero on bad input
(:class:`~sim.errors.VigilError`); no tracebacks for user errors.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from sim.errors import VigilError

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
) -> None:
    """Simulate a scenario and write a dataset with exact ground truth."""
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, src = resolve(scenario)
    if duration is not None and duration <= 0:
        raise VigilError(f"must be positive (got {duration})", field="--duration")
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


def main() -> None:
    """Console-script entry point: user errors become one line on stderr and exit code 2."""
    try:
        app(standalone_mode=False)
    except VigilError as exc:
        console.print(f"[red]error:[/red] {exc.message}", highlight=False, soft_wrap=True)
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


if __name__ == "__main__":
    main()
