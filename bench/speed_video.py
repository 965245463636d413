"""Speed of the video pipeline: frames/s and ms per frame per stage (``make``-free script).

Usage::

    .venv/bin/python -m bench.speed_video DATASET [--frames N] [--every 0 5 10] \\
        [--out bench/results/speed_video.json]

Runs :func:`pipeline.video.run.run_video` on the first ``--frames`` frames of a
rendered dataset (e.g. pets-s1, 720×576) once per detector interval ``k`` in
``--every`` (0 = HOG detector off), scores each run (so the speed/accuracy trade of
running the detector more often is visible), and writes a JSON report and a
Markdown table next to it. Target: ≥ 50 frames/s at 720×576 on 2 cores. Frames/s
counts wall time of the whole run (reading, background training, all stages,
combination, ground plane, events, writing). Other processes on the machine
share the cores; the load average at the start is recorded.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import tempfile
from pathlib import Path
from typing import Any

from bench.score import score_run
from pipeline.video.run import VideoPipelineConfig, run_video

__all__ = ["main", "measure"]

TARGET_FPS = 50.0


def measure(
    dataset: Path, frames: int | None, every: list[int], keep: Path | None = None
) -> dict[str, Any]:
    """Run once per detector interval; returns the report dict. With ``keep`` the run
    directories are kept as ``keep/k<every>``."""
    rows = []
    manifest = json.loads((dataset / "manifest.json").read_text())
    cam = next(s for s in manifest["sensors"] if s.get("type", "camera") == "camera")
    for k in every:
        cfg = dataclasses.replace(VideoPipelineConfig(), detect_every=k, max_frames=frames)
        with tempfile.TemporaryDirectory() as tmp_dir:
            tmp = str(keep / f"k{k}") if keep is not None else tmp_dir
            load = os.getloadavg()[0]
            run_video(dataset, tmp, cfg)
            timing = json.loads((Path(tmp) / "timing.json").read_text())
            scores = score_run(tmp)
        g = scores["tracking"]["ground"]
        rows.append(
            {
                "detect_every": k,
                "frames": timing["frames"],
                "frames_per_s": timing["frames_per_s"],
                "total_s": timing["total_s"],
                "stages_ms_per_frame": timing["stages_ms_per_frame"],
                "load_average_at_start": load,
                "ground_MOTA": g["MOTA"],
                "ground_IDF1": g["IDF1"],
                "image_MOTA": scores["tracking"]["image"]["MOTA"],
            }
        )
    return {
        "dataset": str(dataset),
        "scenario": manifest.get("scenario"),
        "resolution": [cam["width"], cam["height"]],
        "cpu_count": os.cpu_count(),
        "target_frames_per_s": TARGET_FPS,
        "runs": rows,
    }


def _markdown(report: dict[str, Any]) -> str:
    stages = sorted({s for r in report["runs"] for s in r["stages_ms_per_frame"]})
    w, h = report["resolution"]
    lines = [
        f"# Video pipeline speed — {report['scenario']} ({w}×{h}), {report['cpu_count']} cores",
        "",
        "k = HOG detector + human tracker every k-th frame (0 = off). ms per frame of "
        "each stage, averaged over all processed frames.",
        "",
        "| k | frames | frames/s | ground MOTA | ground IDF1 | load | " + " | ".join(stages) + " |",
        "|---" * (6 + len(stages)) + "|",
    ]
    for r in report["runs"]:
        ms = r["stages_ms_per_frame"]

        def f3(v: float | None) -> str:
            return "—" if v is None else f"{v:.3f}"

        lines.append(
            f"| {r['detect_every']} | {r['frames']} | {r['frames_per_s']:.1f} | "
            f"{f3(r['ground_MOTA'])} | {f3(r['ground_IDF1'])} | "
            f"{r['load_average_at_start']:.1f} | "
            + " | ".join(f"{ms.get(s, 0.0):.2f}" for s in stages)
            + " |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", type=Path)
    ap.add_argument("--frames", type=int, default=None, help="first N frames only")
    ap.add_argument("--every", type=int, nargs="+", default=[5, 0, 1, 10])
    ap.add_argument("--out", type=Path, default=Path("bench/results/speed_video.json"))
    args = ap.parse_args(argv)
    report = measure(args.dataset, args.frames, args.every)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2))
    md = _markdown(report)
    args.out.with_suffix(".md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
