"""Degradation curves of a stress suite: per knob, every metric against the knob's value.

A suite's variants set difficulty knobs (:mod:`bench.variants`); the ``default`` variant
(no knobs) is the scenario's own value of each knob, read from the default cell's
``spec.json`` (:data:`DEFAULT_FROM_SPEC`) and drawn as a point on the curve, marked by a
hollow ring. One figure per knob, one panel per metric (:data:`METRICS`: ground and image
MOTA / IDF1 / HOTA, each event type's frame error, missed and false events; for laser
cells :data:`LASER_METRICS`: tracking, segmentation and interaction scores), one line
per (scenario, pipeline). Axes fit the data.

Too little data (:data:`MIN_KNOB_VALUES`): a knob whose cells give fewer than two distinct
values with a metric is replaced by a sentence.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from contracts import paths

from .figures import Plot, Shortfall, pyplot, safe_name, save

#: a curve needs this many distinct knob values (the default's included)
MIN_KNOB_VALUES = 2


def _first(values: list[Any]) -> float | None:
    return float(values[0]) if values and isinstance(values[0], int | float) else None


#: knob → its value in a resolved spec (``spec.json``) when no variant sets it
DEFAULT_FROM_SPEC: dict[str, Callable[[dict[str, Any]], float | None]] = {
    "crowd": lambda s: 0.0,
    "clutter": lambda s: 0.0,
    "lighting": lambda s: 1.0,
    "noise_sigma": lambda s: _first([c.get("noise_sigma") for c in _cams(s)]),
    "camera_height": lambda s: _first([c["position"][2] for c in _cams(s) if c.get("position")]),
    "laser_noise": lambda s: _first([la.get("noise_sigma_m") for la in _lasers(s)]),
    "n_lasers": lambda s: float(len(_lasers(s))) if _lasers(s) else None,
    "laser_height": lambda s: _first([la.get("height") for la in _lasers(s)]),
    "shadow_strength": lambda s: _num((s.get("lighting") or {}).get("shadow_strength", 0.45)),
    "meet_distance": lambda s: _first(
        [st["meet"].get("distance", 1.0) for st in _steps(s) if "meet" in st]
    ),
    "seated_owner": lambda s: _seated_default(s),
    "bicycles": lambda s: 0.0,
    # merge_offset: no default (without the knob nobody walks beside the owner)
}


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def _steps(spec: dict[str, Any]) -> list[dict[str, Any]]:
    return [st for a in spec.get("actors") or [] for st in a.get("timeline") or []]


def _seated_default(spec: dict[str, Any]) -> float | None:
    from bench.variants import seated_owner_distance
    from contracts.errors import VigilError

    try:
        return seated_owner_distance(spec)
    except VigilError:
        return None


def _cams(spec: dict[str, Any]) -> list[dict[str, Any]]:
    return list((spec.get("sensors") or {}).get("cameras") or [])


def _lasers(spec: dict[str, Any]) -> list[dict[str, Any]]:
    return list((spec.get("sensors") or {}).get("lasers") or [])


def _path(d: Any, *keys: str) -> float | None:
    for k in keys:
        d = d.get(k) if isinstance(d, dict) else None
    return float(d) if isinstance(d, int | float) and not isinstance(d, bool) else None


def _event_error(etype: str) -> Callable[[dict[str, Any]], float | None]:
    def get(scores: dict[str, Any]) -> float | None:
        errs = [
            m.get("error_frames")
            for m in (scores.get("events") or {}).get("matched", [])
            if m.get("type") == etype and isinstance(m.get("error_frames"), int | float)
        ]
        return float(sum(errs) / len(errs)) if errs else None

    return get


#: metric label → value in a camera cell's ``scores.json`` (None when it has no such block)
METRICS: dict[str, Callable[[dict[str, Any]], float | None]] = {
    "ground MOTA": lambda s: _path(s, "tracking", "ground", "MOTA"),
    "ground IDF1": lambda s: _path(s, "tracking", "ground", "IDF1"),
    "ground HOTA": lambda s: _path(s, "tracking", "ground", "HOTA"),
    "image MOTA": lambda s: _path(s, "tracking", "image", "MOTA"),
    "image IDF1": lambda s: _path(s, "tracking", "image", "IDF1"),
    "image HOTA": lambda s: _path(s, "tracking", "image", "HOTA"),
    "warning error (frames)": _event_error("warning"),
    "alarm error (frames)": _event_error("alarm"),
    "missed events": lambda s: _path(s, "events", "missed"),
    "false events": lambda s: _path(s, "events", "false"),
}
#: the same for a laser cell (``source: laser``; its ``events`` block is an empty stand-in)
LASER_METRICS: dict[str, Callable[[dict[str, Any]], float | None]] = {
    "laser MOTA": lambda s: _path(s, "laser", "tracking", "MOTA"),
    "laser IDF1": lambda s: _path(s, "laser", "tracking", "IDF1"),
    "segmentation F1": lambda s: _path(s, "laser", "segmentation", "session", "F1"),
    "interaction precision": lambda s: _path(s, "laser", "interactions", "precision"),
    "interaction recall": lambda s: _path(s, "laser", "interactions", "recall"),
    # failure mode h: laser tracks on truth bicycles (only in a scene with movers)
    "tracks on bicycles": lambda s: _path(
        s, "laser", "tracking", "tracks_on_movers", "bicycle", "tracks"
    ),
}


#: metrics that count events (integer axis)
COUNT_METRICS = ("missed events", "false events", "tracks on bicycles")


def _metrics_of(scores: dict[str, Any]) -> dict[str, float]:
    """Every metric of :data:`METRICS` (laser cells: :data:`LASER_METRICS`) the cell has,
    plus the frame error of each other event type it matched (``<type> error (frames)``)."""
    if scores.get("source") == "laser":
        return {k: v for k, fn in LASER_METRICS.items() if (v := fn(scores)) is not None}
    out = {k: v for k, fn in METRICS.items() if (v := fn(scores)) is not None}
    for m in (scores.get("events") or {}).get("matched", []):
        label = f"{m.get('type')} error (frames)"
        if label not in out and (v := _event_error(str(m.get("type")))(scores)) is not None:
            out[label] = v
    return out


@dataclass(frozen=True)
class Series:
    """One line of a degradation panel: ``points`` (knob value, metric) sorted by value;
    ``default`` the point of the default variant (also in ``points``), or None."""

    scenario: str
    pipeline: str
    metric: str
    points: tuple[tuple[float, float], ...]
    default: tuple[float, float] | None


def default_value(knob: str, spec: dict[str, Any] | None) -> float | None:
    """The value of ``knob`` in a resolved spec without that knob (None: unknown)."""
    fn = DEFAULT_FROM_SPEC.get(knob)
    if fn is None or spec is None:
        return None
    try:
        v = fn(spec)
    except (KeyError, IndexError, TypeError):
        return None
    return v if v is not None and math.isfinite(v) else None


def _spec_of(record: dict[str, Any]) -> dict[str, Any] | None:
    ds = ((record.get("scores") or {}).get("cell") or {}).get("dataset")
    p = Path(ds) / paths.SPEC if ds else None
    if p is None or not p.is_file():
        return None
    from contracts.errors import VigilError
    from contracts.io import read_model
    from contracts.models import SpecFile

    try:
        return read_model(p, SpecFile, root=p.parent)
    except VigilError:
        return None


def degradation_series(
    records: list[dict[str, Any]],
    defaults: Callable[[str, dict[str, Any]], float | None] | None = None,
) -> dict[str, list[Series]]:
    """knob → series (sorted by scenario, pipeline, metric) from ``results.json`` records.

    A record with knobs contributes its knob values; a record without knobs (the default
    variant) contributes to every knob of its (scenario, pipeline) at the knob's default
    value, ``defaults(knob, record)`` (by default read from the record's ``spec.json``).
    Records with several knobs are left out of the curves (they vary two things).
    """
    if defaults is None:

        def defaults(knob: str, rec: dict[str, Any]) -> float | None:
            return default_value(knob, _spec_of(rec))

    knobs = sorted(
        {k for r in records for k in (r.get("knobs") or {}) if len(r.get("knobs") or {}) == 1}
    )
    out: dict[str, list[Series]] = {}
    for knob in knobs:
        pts: dict[tuple[str, str, str], dict[float, float]] = {}
        dflt: dict[tuple[str, str, str], tuple[float, float]] = {}
        for r in records:
            k = r.get("knobs") or {}
            if k and (len(k) != 1 or knob not in k):
                continue
            x = float(k[knob]) if k else defaults(knob, r)
            if x is None or not math.isfinite(x):
                continue
            for metric, y in _metrics_of(r["scores"]).items():
                key = (r["scenario"], r["pipeline"], metric)
                pts.setdefault(key, {})[x] = y
                if not k:
                    dflt[key] = (x, y)
        out[knob] = [
            Series(sc, pl, metric, tuple(sorted(v.items())), dflt.get((sc, pl, metric)))
            for (sc, pl, metric), v in sorted(pts.items())
        ]
    return out


def y_limits(metric: str, ys: list[float]) -> tuple[float, float]:
    """The y range of a panel: every value of ``ys`` inside, with 12 % of the spread (or
    0.05 when all are equal) either side — never a fixed floor, so a MOTA of −2 shows;
    event counts (:data:`COUNT_METRICS`) get ± half a count."""
    lo, hi = min(ys), max(ys)
    if metric in COUNT_METRICS:
        return lo - 0.5, hi + 0.5
    pad = 0.12 * (hi - lo) if hi > lo else 0.05
    return lo - pad, hi + pad


def degradation_plot(knob: str, series: list[Series], fig_dir: Path) -> Plot:
    """One figure of ``knob``: a panel per metric with at least :data:`MIN_KNOB_VALUES`
    distinct values in some series."""
    title = f"degradation over {knob}"
    usable = [s for s in series if len(s.points) >= MIN_KNOB_VALUES]
    order = [*METRICS, *LASER_METRICS]
    metrics = sorted({s.metric for s in usable},
                     key=lambda m: (order.index(m) if m in order else len(order), m))  # fmt: skip
    if not metrics:
        n = max((len(s.points) for s in series), default=0)
        return Shortfall(
            title,
            f"the cells give {n} value(s) of {knob} with metrics; a curve "
            f"needs {MIN_KNOB_VALUES} (a variant and the default, or two variants).",
        )
    plt = pyplot()
    ncol = min(3, len(metrics))
    nrow = math.ceil(len(metrics) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.7 * nrow + 0.5), squeeze=False)
    lines = sorted({(s.scenario, s.pipeline) for s in usable})
    colours = {ln: f"C{i % 10}" for i, ln in enumerate(lines)}
    for ax, metric in zip(axes.flat, metrics, strict=False):
        for s in (s for s in usable if s.metric == metric):
            xs, ys = zip(*s.points, strict=True)
            c = colours[(s.scenario, s.pipeline)]
            ax.plot(xs, ys, "o-", color=c, ms=4, lw=1.2, label=f"{s.scenario} / {s.pipeline}")
            if s.default is not None:
                ax.plot(*s.default, "o", ms=10, mfc="none", mec="black", mew=1.4)
        ax.set_title(metric)
        ax.set_xlabel(knob)
        ax.margins(x=0.06)
        ax.set_ylim(
            *y_limits(metric, [y for s in usable if s.metric == metric for _, y in s.points])
        )
        if metric in COUNT_METRICS:  # whole numbers: integer ticks
            ax.yaxis.get_major_locator().set_params(integer=True)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(metrics) :]:
        ax.set_visible(False)
    handles = [
        plt.Line2D([], [], marker="o", color=colours[ln], ms=4, label=f"{ln[0]} / {ln[1]}")
        for ln in lines
    ]
    handles.append(
        plt.Line2D(
            [], [], marker="o", ls="", ms=9, mfc="none", mec="black", label="default variant"
        )
    )
    fig.legend(handles=handles, loc="lower center", ncol=min(4, len(handles)), fontsize=7)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.12 / nrow, 1, 1))
    return save(fig, fig_dir, safe_name(f"degradation_{knob}"), title)


def degradation_plots(records: list[dict[str, Any]], fig_dir: Path) -> list[Plot]:
    """One plot (or shortfall sentence) per knob the records vary."""
    return [degradation_plot(k, s, fig_dir) for k, s in degradation_series(records).items()]
