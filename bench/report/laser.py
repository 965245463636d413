"""Figures of the laser paper (Panangadan et al.) computed from a laser run.

Inputs: the cell's run directory (``activity.json``: segments with cluster labels and
entropies, interactions, prediction, anomaly windows; ``tracks_ground.parquet``: the
tracks). The segments' positions and symbol distributions are reproduced by running the
activity stage's segmentation (:func:`pipeline.activity.run.segment_tracks`) on the run's
tracks with the run's own activity config; they must reproduce ``activity.json``'s
segments exactly (same count and spans), else the segment figures are replaced by a
sentence. Positions are world metres, times seconds on the dataset clock.

* Fig. 2 — a track split into segments (the track with the most segments, up to
  :data:`FIG2_MAX_SEGMENTS`);
* Fig. 4 — the mean displacement-symbol distribution of every cluster;
* Fig. 5 — spatial maps: mean segment entropy per floor cell (a), positions of tracks
  during detected (non-stationary) interactions (b);
* Fig. 6 — next-interaction recall and precision against history length;
* Fig. 7b — the courtyard's clusters (outdoor runs): the mean path of each cluster;
* Fig. 8 — activities per 5-min window with the anomaly flags.

Too-little-data minimums: :data:`MIN_SEGMENTS_FIG2`, :data:`MIN_CLUSTERS`,
:data:`MIN_MAP_POINTS`, :data:`MIN_PREDICTION_INSTANCES` per point and
:data:`MIN_HISTORY_POINTS` points, :data:`MIN_WINDOWS`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from contracts import paths

from .figures import Plot, Shortfall, pyplot, safe_name, save

#: Fig. 2 needs a track with at least this many segments
MIN_SEGMENTS_FIG2 = 2
#: Fig. 2 prefers a track with at most this many segments (readability)
FIG2_MAX_SEGMENTS = 6
#: Figs. 4 and 7b need at least this many non-empty clusters
MIN_CLUSTERS = 2
#: a Fig. 5 map needs at least this many positions
MIN_MAP_POINTS = 20
#: a Fig. 6 point needs this many test instances (tp+fn for recall, tp+fp for precision)
MIN_PREDICTION_INSTANCES = 5
#: a Fig. 6 curve needs this many history lengths with enough instances
MIN_HISTORY_POINTS = 2
#: Fig. 8 needs this many anomaly windows
MIN_WINDOWS = 3
#: floor cell of the Fig. 5 maps (m)
MAP_CELL_M = 0.25
#: points per cluster path in Fig. 7b (the clustering's own resampling)
PATH_POINTS = 20


@dataclass(frozen=True)
class LaserSegments:
    """The run's segments with what the figures need: per segment its track, span (s),
    cluster label, entropy (bits), resampled positions (N, 2) and symbol distribution (9,)."""

    track: list[int]
    span: list[tuple[float, float]]
    label: list[int]
    entropy: list[float]
    xy: list[np.ndarray]
    distribution: list[np.ndarray]


def _activity_doc(run: Path) -> dict[str, Any] | None:
    p = run / paths.ACTIVITY
    if not p.is_file():
        return None
    doc = json.loads(p.read_text())
    return doc.get("tracks") if isinstance(doc.get("tracks"), dict) else None


def reproduce_segments(run: Path, doc: dict[str, Any]) -> LaserSegments | str:
    """The segments of ``doc`` (``activity.json`` → ``tracks``) with positions and
    distributions, or the reason they cannot be reproduced (a sentence)."""
    from contracts.errors import VigilError
    from pipeline.activity.config import activity_config
    from pipeline.activity.run import segment_tracks
    from pipeline.laser.run import read_tracks

    entries = doc.get("segments") or []
    tracks_file = run / paths.TRACKS_GROUND
    if not entries:
        return "the run has no activity segments."
    if not tracks_file.is_file():
        return f"the run has no {paths.TRACKS_GROUND}."
    try:
        cfg = activity_config(_tuples_as_lists(doc.get("config") or {}))
    except VigilError as exc:
        return f"the run's activity config cannot be read again ({exc.message})."
    segs, _ = segment_tracks(read_tracks(tracks_file), cfg)
    same = len(segs) == len(entries) and all(
        s.track == e["track"] and abs(s.t_start - e["t_start"]) < 1e-6
        for s, e in zip(segs, entries, strict=True)
    )
    if not same:
        return (
            f"segmenting {paths.TRACKS_GROUND} again gives {len(segs)} segments, not the "
            f"{len(entries)} of {paths.ACTIVITY}."
        )
    return LaserSegments(
        track=[int(e["track"]) for e in entries],
        span=[(float(e["t_start"]), float(e["t_end"])) for e in entries],
        label=[int(e["label"]) for e in entries],
        entropy=[float(e["entropy_bits"]) for e in entries],
        xy=[s.xy for s in segs],
        distribution=[s.distribution for s in segs],
    )


def _tuples_as_lists(d: Any) -> Any:
    return {k: _tuples_as_lists(v) for k, v in d.items()} if isinstance(d, dict) else d


def fig2_track(segs: LaserSegments) -> int | None:
    """The track Fig. 2 shows: most segments up to :data:`FIG2_MAX_SEGMENTS` (then the
    most overall), at least :data:`MIN_SEGMENTS_FIG2`; ties → longest path, lowest id."""
    count: dict[int, int] = {}
    length: dict[int, float] = {}
    for tr, xy in zip(segs.track, segs.xy, strict=True):
        count[tr] = count.get(tr, 0) + 1
        length[tr] = length.get(tr, 0.0) + float(np.hypot(*np.diff(xy, axis=0).T).sum())
    ok = [t for t, n in count.items() if n >= MIN_SEGMENTS_FIG2]
    if not ok:
        return None
    capped = [t for t in ok if count[t] <= FIG2_MAX_SEGMENTS] or ok
    return min(capped, key=lambda t: (-count[t], -length[t], t))


def fig2(cell: str, segs: LaserSegments, fig_dir: Path) -> Plot:
    title = f"{cell}: a track split into segments (Fig. 2)"
    tr = fig2_track(segs)
    if tr is None:
        return Shortfall(title, f"no track has {MIN_SEGMENTS_FIG2} or more segments.")
    idx = [i for i, t in enumerate(segs.track) if t == tr]
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.2), sharex=True, sharey=True, layout="constrained")
    whole = np.concatenate([segs.xy[i] for i in idx])
    axes[0].plot(whole[:, 0], whole[:, 1], "-", color="black", lw=1)
    axes[0].plot(*whole[0], "o", color="black", ms=5)
    t_first, t_last = segs.span[idx[0]][0], segs.span[idx[-1]][1]
    axes[0].set_title(f"(a) track {tr}, {t_first:.0f}–{t_last:.0f} s")
    for k, i in enumerate(idx):
        xy = segs.xy[i]
        a, b = segs.span[i]
        axes[1].plot(
            xy[:, 0],
            xy[:, 1],
            "-",
            color=f"C{k % 10}",
            lw=2,
            label=f"{k + 1}: {a:.0f}–{b:.0f} s, cluster {segs.label[i]}, "
            f"H={segs.entropy[i]:.2f} bits",
        )
        axes[1].plot(*xy[0], "o", color=f"C{k % 10}", ms=5)
    axes[1].set_title("(b) its segments (start of each: dot)")
    axes[1].legend(fontsize=6, loc="best")
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("y (m)")
    fig.suptitle(title)
    return save(fig, fig_dir, safe_name(f"{cell}_fig2_segments"), title)


def cluster_distributions(segs: LaserSegments) -> dict[int, tuple[np.ndarray, int]]:
    """cluster label → (mean symbol distribution (9,), number of segments)."""
    out: dict[int, list[np.ndarray]] = {}
    for lab, p in zip(segs.label, segs.distribution, strict=True):
        out.setdefault(lab, []).append(p)
    return {k: (np.mean(v, axis=0), len(v)) for k, v in sorted(out.items())}


def fig4(cell: str, segs: LaserSegments, fig_dir: Path) -> Plot:
    title = f"{cell}: displacement distribution of each cluster (Fig. 4)"
    dists = cluster_distributions(segs)
    if len(dists) < MIN_CLUSTERS:
        return Shortfall(title, f"{len(dists)} cluster(s); the figure needs {MIN_CLUSTERS}.")
    plt = pyplot()
    n = len(dists)
    ncol = min(5, n)
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(2.0 * ncol, 1.6 * nrow + 0.6), sharey=True, squeeze=False
    )
    for ax, (lab, (p, m)) in zip(axes.flat, dists.items(), strict=False):
        ax.bar(np.arange(p.size), p, color="#567", width=0.8)
        ax.set_title(f"cluster {lab} ({m} seg.)", fontsize=8)
        ax.set_xticks(range(p.size))
        ax.tick_params(labelsize=6)
        ax.set_ylim(0, 1)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.supxlabel("canonical displacement (0 = stationary, 1–8 = direction sector)", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, fig_dir, safe_name(f"{cell}_fig4_clusters"), title)


def entropy_grid(
    xy: np.ndarray, values: np.ndarray, cell_m: float = MAP_CELL_M
) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """Mean of ``values`` per floor cell of ``cell_m`` over positions ``xy`` (N, 2); NaN
    in empty cells. Returns (grid (ny, nx), extent (x0, x1, y0, y1))."""
    x0, y0 = np.floor(xy.min(axis=0) / cell_m) * cell_m
    x1, y1 = (np.floor(xy.max(axis=0) / cell_m) + 1) * cell_m
    nx, ny = round((x1 - x0) / cell_m), round((y1 - y0) / cell_m)
    ix = np.clip(((xy[:, 0] - x0) / cell_m).astype(int), 0, nx - 1)
    iy = np.clip(((xy[:, 1] - y0) / cell_m).astype(int), 0, ny - 1)
    s = np.zeros((ny, nx))
    c = np.zeros((ny, nx))
    np.add.at(s, (iy, ix), values)
    np.add.at(c, (iy, ix), 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(c > 0, s / c, np.nan), (float(x0), float(x1), float(y0), float(y1))


def _interaction_points(segs: LaserSegments, doc: dict[str, Any]) -> np.ndarray:
    """Positions of both tracks of every ranked (non-stationary) interaction pair during
    its candidate intervals, from the segments' resampled positions (0.5 s apart)."""
    inter = doc.get("interactions") or {}
    pts = []
    for pair in inter.get("ranked_pairs") or []:
        for a, b in pair.get("intervals") or []:
            for i, tr in enumerate(segs.track):
                if tr not in pair["ids"]:
                    continue
                s0, s1 = segs.span[i]
                xy = segs.xy[i]
                t = np.linspace(s0, s1, len(xy))
                m = (t >= a) & (t <= b)
                if m.any():
                    pts.append(xy[m])
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def fig5(cell: str, segs: LaserSegments, doc: dict[str, Any], fig_dir: Path) -> Plot:
    title = f"{cell}: spatial maps of track entropy and of interactions (Fig. 5)"
    xy = np.concatenate(segs.xy)
    if len(xy) < MIN_MAP_POINTS:
        return Shortfall(title, f"{len(xy)} positions; a map needs {MIN_MAP_POINTS}.")
    ent = np.concatenate([np.full(len(p), h) for p, h in zip(segs.xy, segs.entropy, strict=True)])
    grid, ext = entropy_grid(xy, ent)
    ip = _interaction_points(segs, doc)
    plt = pyplot()
    fig, axes = plt.subplots(
        1, 2, figsize=(10, 4.4), sharex=True, sharey=True, layout="constrained"
    )
    im = axes[0].imshow(grid, origin="lower", extent=ext, cmap="Greys", interpolation="nearest")
    fig.colorbar(im, ax=axes[0], label="mean segment entropy (bits)", shrink=0.85)
    axes[0].set_title("(a) tracks: darker = higher mean entropy")
    if len(ip) >= MIN_MAP_POINTS:
        counts = np.histogram2d(
            ip[:, 1], ip[:, 0], bins=grid.shape, range=[[ext[2], ext[3]], [ext[0], ext[1]]]
        )[0]
        im2 = axes[1].imshow(
            np.where(counts > 0, counts * 0.5, np.nan),
            origin="lower",
            extent=ext,
            cmap="Reds",
            interpolation="nearest",
        )
        fig.colorbar(im2, ax=axes[1], label="time in interactions (s per cell)", shrink=0.85)
        axes[1].set_title(f"(b) interactions: {len(ip)} positions of interacting tracks")
    else:
        axes[1].text(
            0.5,
            0.5,
            f"fewer than {MIN_MAP_POINTS} positions in\ndetected interactions ({len(ip)})",
            ha="center",
            va="center",
            transform=axes[1].transAxes,
        )
        axes[1].set_title("(b) interactions")
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    fig.suptitle(title)
    return save(fig, fig_dir, safe_name(f"{cell}_fig5_maps"), title)


def cluster_paths(segs: LaserSegments) -> dict[int, tuple[np.ndarray, int]]:
    """cluster label → (mean path (PATH_POINTS, 2) of its segments resampled by arc
    length, number of segments); segments that do not move are left out."""
    from pipeline.activity.clustering import resample_track_arclength

    out: dict[int, list[np.ndarray]] = {}
    for lab, xy in zip(segs.label, segs.xy, strict=True):
        if len(xy) < 2 or float(np.hypot(*np.diff(xy, axis=0).T).sum()) <= 1e-6:
            continue
        out.setdefault(lab, []).append(resample_track_arclength(xy, PATH_POINTS))
    return {k: (np.mean(v, axis=0), len(v)) for k, v in sorted(out.items())}


def fig7b(cell: str, segs: LaserSegments, fig_dir: Path) -> Plot:
    title = f"{cell}: the clusters of activity (Fig. 7b)"
    paths_ = cluster_paths(segs)
    if len(paths_) < MIN_CLUSTERS:
        return Shortfall(
            title, f"{len(paths_)} moving cluster(s); the figure needs {MIN_CLUSTERS}."
        )
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    top = max(n for _, n in paths_.values())
    for k, (lab, (p, n)) in enumerate(paths_.items()):
        c = f"C{k % 10}"
        ax.plot(p[:, 0], p[:, 1], "-", color=c, lw=0.8 + 3.0 * n / top, label=f"{lab} ({n})")
        ax.annotate("", xy=p[-1], xytext=p[-2], arrowprops={"arrowstyle": "->", "color": c})
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(title="cluster (segments)", fontsize=6, ncol=2, loc="best")
    ax.grid(alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    return save(fig, fig_dir, safe_name(f"{cell}_fig7b_paths"), title)


def prediction_points(by_history: list[dict[str, Any]], key: str) -> list[tuple[int, float]]:
    """``(history length, recall|precision)`` of the rows with at least
    :data:`MIN_PREDICTION_INSTANCES` instances behind the value."""
    need = ("tp", "fn") if key == "recall" else ("tp", "fp")
    out = []
    for b in by_history:
        v = b.get(key)
        if v is None or sum(int(b.get(k) or 0) for k in need) < MIN_PREDICTION_INSTANCES:
            continue
        out.append((int(b["history_length"]), float(v)))
    return sorted(out)


def fig6(records: list[dict[str, Any]], fig_dir: Path) -> Plot | None:
    """Fig. 6 over every laser cell with a prediction block (None: no such cell)."""
    title = "next-interaction prediction against history length (Fig. 6)"
    rows = []
    for r in records:
        p = (r["scores"].get("laser") or {}).get("prediction") or {}
        if p.get("by_history"):
            rows.append((r, p["by_history"]))
    if not rows:
        return None
    curves = {
        (r["cell"], key): prediction_points(bh, key)
        for r, bh in rows
        for key in ("recall", "precision")
    }
    curves = {k: v for k, v in curves.items() if len(v) >= MIN_HISTORY_POINTS}
    if not curves:
        return Shortfall(
            title,
            f"no history length has {MIN_PREDICTION_INSTANCES} or more test "
            f"instances at {MIN_HISTORY_POINTS} or more lengths (too few "
            "interactions in the session).",
        )
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), sharex=True)
    for ax, key, tag in zip(axes, ("recall", "precision"), ("(a)", "(b)"), strict=True):
        for (cell, k), pts in sorted(curves.items()):
            if k == key:
                ax.plot(*zip(*pts, strict=True), "o-", label=cell)
        ax.set_title(f"{tag} {key}")
        ax.set_xlabel("history length (activities)")
        ax.margins(y=0.15)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=6)
    fig.suptitle(f"{title}; points with ≥ {MIN_PREDICTION_INSTANCES} instances")
    fig.tight_layout()
    return save(fig, fig_dir, "laser_fig6_prediction", title)


def window_bars(
    windows: list[dict[str, Any]],
) -> tuple[list[float], list[float], list[int], list[bool]]:
    """Fig. 8 bars: left edge = window start (min), width = window length (min), the
    activity count, flagged or not. Bars span their window (``align="edge"``)."""
    return (
        [w["t_start"] / 60 for w in windows],
        [(w["t_end"] - w["t_start"]) / 60 for w in windows],
        [int(w["total"]) for w in windows],
        [bool(w.get("flagged_clusters")) for w in windows],
    )


def fig8(cell: str, doc: dict[str, Any], fig_dir: Path) -> Plot | None:
    """Activities per window with the flagged windows (None: the run has no anomaly block)."""
    an = doc.get("anomaly")
    if not isinstance(an, dict):
        return None
    title = f"{cell}: activities per window and anomaly flags (Fig. 8)"
    windows = an.get("windows") or []
    if len(windows) < MIN_WINDOWS:
        return Shortfall(
            title,
            f"{len(windows)} window(s) of {an.get('window_s', 300):g} s; "
            f"the figure needs {MIN_WINDOWS}.",
        )
    t0, width, totals, flagged = window_bars(windows)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.bar(
        t0,
        totals,
        width=width,
        align="edge",
        color=["#d33" if f else "#89a" for f in flagged],
        ec="white",
        lw=0.5,
    )
    ax.set_xlim(t0[0], t0[-1] + width[-1])
    ax.set_xlabel("time (min)")
    ax.set_ylabel(f"activities per {an.get('window_s', 300) / 60:g} min")
    ax.set_title(f"{title}: red = flagged ({sum(flagged)} of {len(windows)})")
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return save(fig, fig_dir, safe_name(f"{cell}_fig8_anomaly"), title)


def laser_cell_plots(record: dict[str, Any], bench_dir: Path, fig_dir: Path) -> list[Plot]:
    """Figs. 2, 4, 5, (7b outdoors) and 8 of one laser cell; [] for other cells."""
    run = bench_dir / "cells" / record["cell"] / "run"
    doc = _activity_doc(run)
    if doc is None:
        return []
    cell = record["cell"]
    plots: list[Plot] = []
    segs = reproduce_segments(run, doc)
    if isinstance(segs, str):
        plots.append(Shortfall(f"{cell}: Figs. 2, 4, 5, 7b", segs))
    else:
        plots += [fig2(cell, segs, fig_dir), fig4(cell, segs, fig_dir)]
        plots.append(fig5(cell, segs, doc, fig_dir))
        if doc.get("environment") == "outdoor":
            plots.append(fig7b(cell, segs, fig_dir))
    f8 = fig8(cell, doc, fig_dir)
    if f8 is not None:
        plots.append(f8)
    return plots
