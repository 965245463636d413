"""``vigil demo --out DIR``: one camera scenario and one laser scenario, end to end.

Generates the rendered ``pets-s1`` (full length) and a 10-minute ``lab-pingpong``
laser session, runs both pipelines, scores them against the exact truth, writes
the bench report (``report.md`` / ``report.html``) and one rerun recording per
run (``*.rrd``). It is the built-in ``demo`` suite plus the recordings, so a
second call reuses everything already computed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from bench.suite import BenchResult, load_suite, run_suite
from contracts import progress as progress_out


def run_demo(
    out: str | Path, workers: int = 2, progress: Callable[[str, int, int], None] | None = None
) -> dict[str, Any]:
    """Run the demo into ``out``; returns where everything went."""
    from bench.report import write_report
    from bench.rerun_view import write_recording

    out = Path(out).absolute()
    suite, _ = load_suite("demo")

    def cb(done: int, total: int, cell: str) -> None:
        if progress is not None:
            progress(f"cells ({cell})", done, total)

    res: BenchResult = run_suite(suite, out, workers=workers, progress=cb)
    md, html = write_report(out)
    recordings = []
    bar = progress_out.iterate(res.records, "recordings", len(res.records), "recording")
    for i, rec in enumerate(bar):
        run_dir = out / "cells" / rec["cell"] / "run"
        rrd = out / f"{rec['cell']}.rrd"
        write_recording(run_dir, rrd, stride=2)
        recordings.append(rrd)
        if progress is not None:
            progress("recordings", i + 1, len(res.records))
    return {
        "results": out / "results.json",
        "report_md": md,
        "report_html": html,
        "recordings": recordings,
        "failures": res.failures,
        "records": res.records,
        "wall_s": res.wall_s,
    }
