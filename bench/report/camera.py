"""Figures of one camera-scenario cell: keyframes, event timeline, trajectories, posteriors.

Inputs are the cell's run directory (``cells/<cell>/run``: ``run.json``,
``tracks_ground.parquet``, ``<cam>/tracks.txt``, ``events.json``, ``posteriors.parquet``)
and its dataset (``truth/events.json``, ``truth/boxes_<cam>.parquet``,
``truth/trajectories.parquet``, ``spec.json``, ``<cam>/frames/NNNNNN.jpg``). Frames are
0-based camera frames; positions are world metres on the floor.

Events are drawn generically by their ``type`` string (``warning``, ``alarm``, and any type
the event layer adds), one timeline row per type. Truth is green, the pipeline magenta, the
paper's reference frame blue (only where the clip contains it, :func:`.tables.reference_shown`).

Too-little-data minimums (each plot is replaced by a sentence below them):
:data:`MIN_TRACK_POINTS`, :data:`MIN_POSTERIOR_FRAMES`; a keyframe needs the rendered frame,
a timeline at least one event of the truth or of the pipeline.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from contracts import paths

from .figures import (
    PIPELINE_COLOUR,
    REFERENCE_COLOUR,
    TRUTH_COLOUR,
    Plot,
    Shortfall,
    pyplot,
    safe_name,
    save,
)

#: a trajectory panel needs at least this many positions (truth or pipeline)
MIN_TRACK_POINTS = 10
#: a posterior panel needs at least this many evaluated frames of its model
MIN_POSTERIOR_FRAMES = 10
#: keyframes drawn per cell (the first truth event of each type, in frame order)
MAX_KEYFRAMES = 4
#: posterior curves per model (the pairs with the highest posterior)
MAX_CURVES = 6
#: the timeline adds a zoom when its events span less than this fraction of the clip
ZOOM_FRACTION = 0.25
#: frames shown before the first and after the last event in the zoom
ZOOM_MARGIN = 60
#: posterior models in display order; other models follow alphabetically
MODEL_ORDER = ("drop_off", "warning", "alarm")


@dataclass(frozen=True)
class CameraCell:
    """What the camera figures of one cell read."""

    cell: str
    scenario: str
    pipeline: str
    dataset: Path
    run: Path
    camera: str
    fps: float
    n_frames: int
    rendered: bool


def camera_cell(record: dict[str, Any], bench_dir: Path) -> CameraCell | None:
    """The cell's paths if it is a built-in camera run whose dataset and run exist."""
    run = bench_dir / "cells" / record["cell"] / "run"
    ds = Path(((record.get("scores") or {}).get("cell") or {}).get("dataset") or "")
    if not (run / paths.RUN).is_file() or not (ds / paths.MANIFEST).is_file():
        return None
    doc = json.loads((run / paths.RUN).read_text())
    man = json.loads((ds / paths.MANIFEST).read_text())
    cams = [s for s in man.get("sensors", []) if s.get("type") == "camera"]
    if not cams:
        return None
    cam = doc.get("ground_camera") or cams[0]["name"]
    sensor = next((c for c in cams if c["name"] == cam), cams[0])
    fps = float(sensor["fps"])
    return CameraCell(
        cell=record["cell"],
        scenario=record["scenario"],
        pipeline=record["pipeline"],
        dataset=ds,
        run=run,
        camera=sensor["name"],
        fps=fps,
        n_frames=round(float(man["duration_s"]) * fps) + 1,
        rendered=bool(man.get("rendered")) and int(sensor.get("frames", 0)) > 0,
    )


def _events(path: Path) -> list[dict[str, Any]]:
    """The ``events`` list of an events file (truth or run); [] when absent."""
    if not path.is_file():
        return []
    doc = json.loads(path.read_text())
    evs = doc.get("events", []) if isinstance(doc, dict) else []
    return [e for e in evs if isinstance(e, dict) and "type" in e and "frame" in e]


def _drop_offs(path: Path) -> list[dict[str, Any]]:
    """The truth's set-down moments as keyframe events (type ``set down``, the bag's
    ``drop_frame``) from ``truth/events.json`` → ``luggage``; [] when absent."""
    if not path.is_file():
        return []
    doc = json.loads(path.read_text())
    bags = doc.get("luggage", []) if isinstance(doc, dict) else []
    return [
        {"type": "set down", "frame": int(b["drop_frame"]), "luggage_id": b.get("id")}
        for b in bags
        if isinstance(b, dict) and isinstance(b.get("drop_frame"), int)
    ]


def timeline_rows(
    truth: list[dict[str, Any]], pipeline: list[dict[str, Any]]
) -> list[tuple[str, list[int], list[int]]]:
    """``(type, truth frames, pipeline frames)`` per event type, types ordered by their
    first frame (truth or pipeline), then by name."""
    types: dict[str, tuple[list[int], list[int]]] = {}
    for side, evs in ((0, truth), (1, pipeline)):
        for e in evs:
            types.setdefault(str(e["type"]), ([], []))[side].append(int(e["frame"]))
    first = {k: min(v[0] + v[1]) for k, v in types.items()}
    return [
        (k, sorted(v[0]), sorted(v[1]))
        for k, v in sorted(types.items(), key=lambda kv: (first[kv[0]], kv[0]))
    ]


def event_spans(events: list[dict[str, Any]]) -> list[tuple[int, int, str]]:
    """``(start_frame, frame, type)`` of the events that last (a ``start_frame`` before
    their ``frame``, e.g. ``loitering``)."""
    out = []
    for e in events:
        a = e.get("start_frame")
        if isinstance(a, int) and not isinstance(a, bool) and a < int(e["frame"]):
            out.append((a, int(e["frame"]), str(e["type"])))
    return out


def keyframe_events(
    truth: list[dict[str, Any]], pipeline: list[dict[str, Any]], limit: int = MAX_KEYFRAMES
) -> list[tuple[str, int, str]]:
    """``(type, frame, "truth"|"pipeline")``: the first truth event of each type in frame
    order (the pipeline's first of a type the truth lacks), at most ``limit``."""
    out: dict[str, tuple[int, str]] = {}
    for side, evs in (("truth", truth), ("pipeline", pipeline)):
        for e in sorted(evs, key=lambda e: int(e["frame"])):
            out.setdefault(str(e["type"]), (int(e["frame"]), side))
    ordered = sorted(out.items(), key=lambda kv: (kv[1][0], kv[0]))
    return [(k, f, side) for k, (f, side) in ordered[:limit]]


def _mot_boxes(path: Path, frame: int) -> list[tuple[int, tuple[float, float, float, float]]]:
    """``(id, (x, y, w, h) px)`` of a MOTChallenge file at 0-based ``frame``."""
    if not path.is_file():
        return []
    from pipeline.video.mot_io import read_mot

    return [(r.track_id, r.box) for r in read_mot(path) if r.frame == frame]


def _truth_boxes(cc: CameraCell, frame: int) -> list[tuple[int, str, tuple[float, ...]]]:
    """``(id, type, (x0, y0, x1, y1) px)`` of the visible truth boxes at ``frame``."""
    import pyarrow.compute as pc

    from contracts.io import read_table

    t = read_table(cc.dataset / paths.boxes(cc.camera), "boxes", root=cc.dataset)
    t = t.filter(pc.and_(pc.equal(t["frame"], frame), pc.greater(t["visible_px"], 0)))
    d = t.to_pydict()
    return [
        (int(i), str(ty), (x0, y0, x1, y1))
        for i, ty, x0, y0, x1, y1 in zip(
            d["id"], d["type"], d["vis_x0"], d["vis_y0"], d["vis_x1"], d["vis_y1"], strict=True
        )
    ]


def _draw_keyframe(ax: Any, cc: CameraCell, img: np.ndarray, frame: int) -> None:
    """One camera frame on ``ax`` with truth boxes (green, solid, ``T<id>`` above) and
    pipeline boxes (magenta, dashed, ``P<id>`` below)."""
    from matplotlib.patches import Rectangle

    h, w = img.shape[:2]
    ax.imshow(img)
    for tid, ty, (x0, y0, x1, y1) in _truth_boxes(cc, frame):
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.5, ec=TRUTH_COLOUR))
        label = f"T{tid}" + (" bag" if ty != "person" else "")
        ax.text(x0, y0 - 2, label, color="white", fontsize=7, va="bottom",
                bbox={"fc": TRUTH_COLOUR, "ec": "none", "pad": 1})  # fmt: skip
    for pid, (x, y, bw, bh) in _mot_boxes(cc.run / paths.mot_tracks(cc.camera), frame):
        ax.add_patch(Rectangle((x, y), bw, bh, fill=False, lw=1.5, ls="--", ec=PIPELINE_COLOUR))
        ax.text(x + bw, y + bh + 2, f"P{pid}", color="white", fontsize=7, ha="right", va="top",
                bbox={"fc": PIPELINE_COLOUR, "ec": "none", "pad": 1})  # fmt: skip
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.set_axis_off()


def keyframes(cc: CameraCell, events: list[tuple[str, int, str]], fig_dir: Path) -> Plot:
    """The camera frames of ``events`` (:func:`keyframe_events`) side by side, two per row,
    with the truth and pipeline boxes."""
    title = f"{cc.cell}: keyframes"
    if not events:
        return Shortfall(title, "neither the truth nor the pipeline has an event in this clip.")
    missing = [f for _, f, _ in events if not (cc.dataset / paths.frame(cc.camera, f)).is_file()]
    if not cc.rendered or missing:
        first = missing[0] if missing else events[0][1]
        return Shortfall(title, f"the dataset has no rendered frame {first} of {cc.camera}.")
    from PIL import Image

    imgs = [np.asarray(Image.open(cc.dataset / paths.frame(cc.camera, f)).convert("RGB"))
            for _, f, _ in events]  # fmt: skip
    h, w = imgs[0].shape[:2]
    ncol = min(2, len(events))
    nrow = -(-len(events) // ncol)
    scale = 5.6 / (w / 100)  # each panel 5.6 in wide
    fig, axes = pyplot().subplots(
        nrow, ncol, figsize=(5.6 * ncol, (h / 100 * scale + 0.35) * nrow), squeeze=False
    )
    for ax, (etype, frame, side), img in zip(axes.flat, events, imgs, strict=False):
        _draw_keyframe(ax, cc, img, frame)
        ax.set_title(f"{side} {etype}: {cc.camera} frame {frame}")
    for ax in list(axes.flat)[len(events) :]:
        ax.set_visible(False)
    fig.tight_layout()
    what = ", ".join(f"{e} (frame {f})" for e, f, _ in events)
    caption = (f"{cc.cell}: {cc.camera} at {what}; truth boxes green (T id), pipeline "
               "magenta dashed (P id)")  # fmt: skip
    return save(fig, fig_dir, safe_name(f"{cc.cell}_keyframes"), caption)


def zoom_window(frames: list[int], n_frames: int, margin: int = 0) -> tuple[int, int] | None:
    """``(first, last)`` frame of a zoom on ``frames`` (± ``margin``, default
    :data:`ZOOM_MARGIN`, inside the clip), or None when the events already span more than
    :data:`ZOOM_FRACTION` of the clip."""
    if not frames:
        return None
    margin = margin or ZOOM_MARGIN
    a, b = max(0, min(frames) - margin), min(n_frames - 1, max(frames) + margin)
    return (a, b) if b - a < ZOOM_FRACTION * n_frames else None


def event_timeline(
    cc: CameraCell,
    truth: list[dict[str, Any]],
    pipeline: list[dict[str, Any]],
    reference: dict[str, int],
    fig_dir: Path,
) -> Plot:
    """Events over time: one row per type, truth (circles) against pipeline (crosses), and
    the paper's frame (blue bar) for the types in ``reference`` (type → 0-based frame,
    already restricted to the clip); a zoom on the events beside the whole clip when they
    are close together (:func:`zoom_window`)."""
    title = f"{cc.cell}: event timeline"
    rows = timeline_rows(truth, pipeline)
    for k in reference:
        if k not in {r[0] for r in rows}:
            rows.append((k, [], []))
    if not rows:
        return Shortfall(title, "neither the truth nor the pipeline has an event in this clip.")
    plt = pyplot()
    frames = [f for _, tf, pf in rows for f in tf + pf] + list(reference.values())
    zoom = zoom_window(frames, cc.n_frames)
    spans = [(0, cc.n_frames - 1)] + ([zoom] if zoom else [])
    fig, axes = plt.subplots(
        1,
        len(spans),
        figsize=(10, 1.5 + 0.45 * len(rows)),
        squeeze=False,
        gridspec_kw={"width_ratios": [3, 2][: len(spans)]},
    )
    row_of = {r[0]: y for y, r in enumerate(rows)}
    for ax, (a, b) in zip(axes[0], spans, strict=True):
        for y, (etype, tf, pf) in enumerate(rows):
            ax.plot(tf, [y + 0.12] * len(tf), "o", color=TRUTH_COLOUR, ms=7)
            ax.plot(pf, [y - 0.12] * len(pf), "x", color=PIPELINE_COLOUR, ms=8, mew=2)
            if etype in reference:
                ref = [reference[etype]] * 2
                ax.plot(ref, [y - 0.35, y + 0.35], color=REFERENCE_COLOUR, lw=2.5)
        for evs, dy, colour in ((truth, 0.12, TRUTH_COLOUR), (pipeline, -0.12, PIPELINE_COLOUR)):
            for s0, s1, etype in event_spans(evs):  # e.g. loitering: start_frame → frame
                ax.plot([s0, s1], [row_of[etype] + dy] * 2, "-", color=colour, lw=2, alpha=0.6)
        ax.set_yticks(range(len(rows)), [r[0] for r in rows])
        ax.set_ylim(-0.6, len(rows) - 0.4 + 0.5)
        ax.set_xlim(a, b)
        ax.grid(axis="x", alpha=0.3)
    handles = [
        plt.Line2D([], [], marker="o", ls="", color=TRUTH_COLOUR, label="truth"),
        plt.Line2D([], [], marker="x", ls="", color=PIPELINE_COLOUR, mew=2, label="pipeline"),
    ]
    if reference:
        handles.append(
            plt.Line2D([], [], color=REFERENCE_COLOUR, lw=2.5, label="paper (real PETS)")
        )
    axes[0, 0].legend(handles=handles, loc="upper left", ncol=3, fontsize=7)
    axes[0, 0].set_xlabel(f"frame ({cc.fps:g} fps; clip of {cc.n_frames} frames)")
    axes[0, 0].set_title("whole clip")
    if zoom:
        axes[0, 1].set_title(f"zoom: frames {zoom[0]}–{zoom[1]}")
        axes[0, 1].set_xlabel("frame")
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, fig_dir, safe_name(f"{cc.cell}_timeline"), title)


def _floor(ax: Any, spec: dict[str, Any]) -> None:
    """Floor rectangle and props (rotated footprints) of a ``spec.json`` on ``ax``."""
    from matplotlib.patches import Polygon, Rectangle

    env = spec.get("environment", {})
    f = env.get("floor", {})
    if {"x_min", "x_max", "y_min", "y_max"} <= set(f):
        ax.add_patch(
            Rectangle(
                (f["x_min"], f["y_min"]),
                f["x_max"] - f["x_min"],
                f["y_max"] - f["y_min"],
                fc="#f4f4f0",
                ec="#888",
                lw=1,
            )
        )
    for p in env.get("props", []):
        cx, cy = p["center"]
        sx, sy = p["size"][0] / 2, p["size"][1] / 2
        a = math.radians(p.get("yaw_deg", 0.0))
        ca, sa = math.cos(a), math.sin(a)
        pts = [
            (cx + ca * x - sa * y, cy + sa * x + ca * y)
            for x, y in ((-sx, -sy), (sx, -sy), (sx, sy), (-sx, sy))
        ]
        ax.add_patch(Polygon(pts, closed=True, fc="#c8c8c0", ec="#777", lw=0.6))


def _truth_tracks(ds: Path) -> dict[tuple[int, str], np.ndarray]:
    """Truth floor paths: ``(id, type) → (N, 2)`` of persons, and of luggage while it is
    on the floor (not carried), frame order."""
    from contracts.io import read_trajectories

    cols = ["frame", "id", "type", "x", "y", "carried_by"]
    t = read_trajectories(ds, columns=cols).to_pydict()
    out: dict[tuple[int, str], list[tuple[int, float, float]]] = {}
    for fr, i, ty, x, y, by in zip(*(t[c] for c in cols), strict=True):
        keep = ty == "person" or (ty == "luggage" and by is None)
        if keep and math.isfinite(x) and math.isfinite(y):
            out.setdefault((int(i), str(ty)), []).append((int(fr), x, y))
    return {k: np.array([(x, y) for _, x, y in sorted(v)]) for k, v in out.items()}


def _pipeline_tracks(run: Path) -> dict[tuple[int, str], np.ndarray]:
    """Pipeline floor paths from ``tracks_ground.parquet``: ``(id, type) → (N, 2)``."""
    from contracts.io import read_table

    p = run / paths.TRACKS_GROUND
    if not p.is_file():
        return {}
    t = read_table(p, "tracks_ground", ["frame", "id", "type", "x", "y"], root=run).to_pydict()
    out: dict[tuple[int, str], list[tuple[int, float, float]]] = {}
    for fr, i, ty, x, y in zip(t["frame"], t["id"], t["type"], t["x"], t["y"], strict=True):
        if math.isfinite(x) and math.isfinite(y):
            out.setdefault((int(i), str(ty)), []).append((int(fr), x, y))
    return {k: np.array([(x, y) for _, x, y in sorted(v)]) for k, v in out.items()}


def trajectories(cc: CameraCell, fig_dir: Path) -> Plot:
    """Ground-plane paths of the truth (left) and the pipeline (right) over the floor plan;
    luggage as squares, ids at each path's end."""
    title = f"{cc.cell}: ground-plane trajectories"
    truth, pipe = _truth_tracks(cc.dataset), _pipeline_tracks(cc.run)
    n_pts = sum(len(v) for v in truth.values()) + sum(len(v) for v in pipe.values())
    if n_pts < MIN_TRACK_POINTS:
        return Shortfall(
            title,
            f"{n_pts} floor positions (truth and pipeline) is fewer than "
            f"the {MIN_TRACK_POINTS} a map needs.",
        )
    spec = json.loads((cc.dataset / paths.SPEC).read_text())
    plt = pyplot()
    fig, axes = plt.subplots(
        1, 2, figsize=(10, 4.8), sharex=True, sharey=True, layout="constrained"
    )
    for ax, tracks, colour, prefix, name in (
        (axes[0], truth, TRUTH_COLOUR, "T", "truth"),
        (axes[1], pipe, PIPELINE_COLOUR, "P", "pipeline"),
    ):
        _floor(ax, spec)
        for (tid, ty), xy in sorted(tracks.items()):
            if ty == "person" or ty == "human":
                ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=0.9, alpha=0.8)
                ax.text(xy[-1, 0], xy[-1, 1], f"{prefix}{tid}", fontsize=6, color=colour)
            else:
                ax.plot(*np.median(xy, axis=0), "s", color="black", mfc=colour, ms=6)
                ax.text(*np.median(xy, axis=0), f" {prefix}{tid} bag", fontsize=6)
        ax.set_title(f"{name}: {sum(1 for k in tracks if k[1] != 'luggage')} tracks")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.grid(alpha=0.2)
    axes[0].set_ylabel("y (m)")
    fig.suptitle(title)
    return save(fig, fig_dir, safe_name(f"{cc.cell}_trajectories"), title)


def _model_order(models: list[str]) -> list[str]:
    known = [m for m in MODEL_ORDER if m in models]
    return known + sorted(m for m in models if m not in MODEL_ORDER)


def posterior_curves(
    rows: dict[str, list[Any]],
) -> dict[str, list[tuple[tuple[int, int], np.ndarray, np.ndarray]]]:
    """Posterior columns (``contracts.schemas.POSTERIORS``) → model → up to
    :data:`MAX_CURVES` ``((luggage_id, human_id), frames, posteriors)``, highest peak
    first; models with fewer than :data:`MIN_POSTERIOR_FRAMES` distinct frames left out."""
    by: dict[str, dict[tuple[int, int], list[tuple[int, float]]]] = {}
    for m, lug, hum, fr, p in zip(
        rows["model"],
        rows["luggage_id"],
        rows["human_id"],
        rows["frame"],
        rows["posterior"],
        strict=True,
    ):
        by.setdefault(str(m), {}).setdefault((int(lug), int(hum)), []).append((int(fr), float(p)))
    out = {}
    for m in _model_order(list(by)):
        pairs = by[m]
        if len({f for pts in pairs.values() for f, _ in pts}) < MIN_POSTERIOR_FRAMES:
            continue
        curves = []
        for key, pts in pairs.items():
            pts.sort()
            a = np.array(pts)
            curves.append((key, a[:, 0].astype(int), a[:, 1]))
        curves.sort(key=lambda c: (-float(c[2].max()), c[0]))
        out[m] = curves[:MAX_CURVES]
    return out


def posteriors(
    cc: CameraCell, truth: list[dict[str, Any]], pipeline: list[dict[str, Any]], fig_dir: Path
) -> Plot:
    """Drop-off / warning / alarm posteriors P(H | E) over frames, one panel per model, with
    the truth's (green) and the pipeline's (magenta) events of that type."""
    title = f"{cc.cell}: event-layer posteriors"
    p = cc.run / paths.POSTERIORS
    if not p.is_file():
        return Shortfall(
            title, "the run wrote no posteriors (no bag was ever a drop-off candidate)."
        )
    from contracts.io import read_table

    curves = posterior_curves(read_table(p, "posteriors", root=cc.run).to_pydict())
    if not curves:
        return Shortfall(title, f"no model was evaluated on {MIN_POSTERIOR_FRAMES} or more frames.")
    plt = pyplot()
    fig, axes = plt.subplots(
        len(curves), 1, figsize=(8, 1.2 + 1.6 * len(curves)), sharex=True, squeeze=False
    )
    for ax, (model, cs) in zip(axes[:, 0], curves.items(), strict=True):
        for (lug, hum), fr, post in cs:
            ax.plot(fr, post, lw=1.1, label=f"bag P{lug} / person P{hum}")
        styles = (
            (truth, {"color": TRUTH_COLOUR, "lw": 3, "alpha": 0.45}),
            (pipeline, {"color": PIPELINE_COLOUR, "lw": 1.2, "ls": "--"}),
        )
        for evs, style in styles:
            for e in evs:
                if e["type"] == model:
                    ax.axvline(int(e["frame"]), **style)
        ax.axhline(0.5, color="grey", lw=0.6, ls=":")
        ax.set_ylim(-0.03, 1.03)
        ax.set_ylabel(f"P({model})")
        ax.legend(loc="upper left", fontsize=6, ncol=2)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlim(0, cc.n_frames - 1)
    axes[-1, 0].set_xlabel(
        "frame (events of the panel's type: truth wide green, pipeline dashed magenta)"
    )
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, fig_dir, safe_name(f"{cc.cell}_posteriors"), title)


def camera_plots(cc: CameraCell, reference: dict[str, int], fig_dir: Path) -> list[Plot]:
    """Every figure of one camera cell, in report order."""
    truth = _events(cc.dataset / paths.TRUTH_EVENTS)
    pipe = _events(cc.run / paths.EVENTS)
    drops = _drop_offs(cc.dataset / paths.TRUTH_EVENTS)
    plots: list[Plot] = [keyframes(cc, keyframe_events(drops + truth, pipe), fig_dir)]
    plots.append(event_timeline(cc, truth, pipe, reference, fig_dir))
    plots.append(trajectories(cc, fig_dir))
    plots.append(posteriors(cc, truth, pipe, fig_dir))
    return plots
