"""Activity modelling of a set of person tracks, end to end (paper §4–6): → ``activity.json``.

:func:`run_activity` takes tracks ``{id: (t (N,) s, xy (N, 2) world m)}`` — from the laser
tracker, or the truth trajectories as an upper bound (:func:`truth_tracks`) — and runs:

1. **resample** every track longer than ``min_track_s`` at 0.5 s (3-point LSQ lines),
   **symbols** (nine canonical displacements), **segmentation** (recursive JS with the
   Bernaola-Galván stop at ``confidence``, segments ≥ ``min_segment_symbols``). With
   ``segmentation="auto"`` (default) a track longer than ``sliding_window`` symbols is
   segmented with the paper's sliding-window variant instead (at
   ``sliding_confidence``), because on long tracks that alternate between activities
   the first recursive split is masked (:func:`.segmentation.segment_sliding`);
   ``"offline"`` / ``"sliding"`` force one method for every track;
2. **clustering** of all segments: indoors by symmetric KL of their Witten–Bell
   distributions (``indoor_clusters``, paper: 15), outdoors by mean point distance of
   20-point spline resamples of the segment's positions (``outdoor_clusters``, paper: 20);
3. **Markov models**: one per track (its sequence of segment labels, start → … → end);
4. **interactions**: concurrent segments of different tracks with symmetric KL below
   ``interaction_kl_bits``, ranked by mean entropy. A candidate whose two segments are
   both stationary (``p(0) ≥ stationary_p0``) is kept but marked
   ``"stationary_pair": true`` — the paper's known false positive (two people sitting
   are "similar"). Per track pair the non-stationary candidates are pooled:
   ``score`` = overlap-weighted mean entropy; pairs with at least
   ``min_pair_overlap_s`` of candidate overlap are ranked by it;
5. **prediction** of the next interaction (indoors, paper §7.3): for every pair of
   concurrent tracks, the label sequences are aligned at every activity change and
   each history of length ``h`` = 7 … 13 predicts whether the next labels are equal,
   with models learned from all *other* tracks (leave-pair-out); recall / precision;
6. **anomaly** (paper §6): per cluster, activity counts (segment starts) in 5-minute
   windows, Poisson rate = mean count per window over the session, a window is flagged
   when some cluster's upper-tail probability ``P(X ≥ n)`` is below
   ``anomaly_threshold``.

Times in the output are seconds on the dataset clock.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .anomaly import WINDOW_S, PoissonActivityModel, window_counts
from .clustering import cluster_distributions, cluster_tracks
from .distributions import entropy
from .interactions import (
    ActivitySegment,
    align_activity_sequences,
    detect_interactions,
    evaluate_interaction_prediction,
)
from .markov import fit_markov_model
from .resample import RESAMPLE_STEP_S, resample_trajectory
from .segmentation import Segmentation, segment, segment_sliding
from .symbols import STATIONARY_THRESHOLD_M, trajectory_symbols

__all__ = [
    "ActivityConfig",
    "activity_config",
    "environment_kind",
    "run_activity",
    "segment_tracks",
    "truth_tracks",
]

Tracks = dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]]


@dataclass(frozen=True)
class ActivityConfig:
    """Parameters of the activity stage (seconds, metres, bits)."""

    environment: Literal["auto", "indoor", "outdoor"] = "auto"
    resample_s: float = RESAMPLE_STEP_S
    stationary_m: float = STATIONARY_THRESHOLD_M
    min_track_s: float = 3.0
    confidence: float = 0.9
    min_segment_symbols: int = 10
    segmentation: Literal["auto", "offline", "sliding"] = "auto"
    sliding_window: int = 400
    sliding_confidence: float = 0.999
    indoor_clusters: int = 15
    outdoor_clusters: int = 20
    interaction_kl_bits: float = 0.5
    stationary_p0: float = 0.8
    min_overlap_s: float = 5.0
    min_pair_overlap_s: float = 30.0
    history_lengths: tuple[int, ...] = (7, 8, 9, 10, 11, 12, 13)
    prediction_max_tracks: int = 200
    anomaly_window_s: float = WINDOW_S
    anomaly_threshold: float = 1e-4
    max_candidates_listed: int = 50


def activity_config(changes: dict[str, Any] | ActivityConfig | None = None) -> ActivityConfig:
    """An :class:`ActivityConfig` from overrides (dict) or as is."""
    if isinstance(changes, ActivityConfig):
        return changes
    if not changes:
        return ActivityConfig()
    from pipeline.config import override

    return override(ActivityConfig(), changes, "activity")


def environment_kind(dataset_dir: str | Path, config: ActivityConfig) -> str:
    """``"indoor"`` or ``"outdoor"``: the config's choice, or for ``"auto"`` outdoor iff
    the dataset's ``spec.json`` environment name mentions a courtyard or outdoor."""
    if config.environment != "auto":
        return config.environment
    import json

    p = Path(dataset_dir) / "spec.json"
    name = ""
    if p.is_file():
        name = str(json.loads(p.read_text()).get("environment", {}).get("name", ""))
    return "outdoor" if any(k in name.lower() for k in ("courtyard", "outdoor")) else "indoor"


def truth_tracks(dataset_dir: str | Path) -> Tracks:
    """Truth person trajectories of a dataset (``truth/trajectories.parquet``) as tracks.

    This is the *oracle* input (upper bound of the activity stage), not sensor data.
    """
    import pyarrow.parquet as pq

    table = pq.read_table(Path(dataset_dir) / "truth" / "trajectories.parquet")
    typ = np.asarray(table.column("type").to_pylist())
    t = table.column("t").to_numpy()
    ids = table.column("id").to_numpy()
    xy = np.stack([table.column("x").to_numpy(), table.column("y").to_numpy()], axis=1)
    out: Tracks = {}
    sel = (typ == "person") & np.isfinite(xy).all(axis=1) & np.isfinite(t)
    for i in np.unique(ids[sel]):
        m = sel & (ids == i)
        o = np.argsort(t[m], kind="stable")
        out[int(i)] = (t[m][o], xy[m][o])
    return out


@dataclass(frozen=True)
class _Seg:
    track: int
    t_start: float
    t_end: float
    counts: NDArray[np.int64]
    distribution: NDArray[np.float64]
    xy: NDArray[np.float64]


def _segment(sym: NDArray[np.int64], config: ActivityConfig) -> Segmentation:
    method = config.segmentation
    if method == "offline" or (method == "auto" and sym.size <= config.sliding_window):
        return segment(sym, confidence=config.confidence, min_len=config.min_segment_symbols)
    if method not in ("auto", "sliding"):
        raise ValueError(f"segmentation must be auto, offline or sliding, got {method!r}")
    return segment_sliding(
        sym,
        config.sliding_window,
        min_len=config.min_segment_symbols,
        confidence=config.sliding_confidence,
    )


def segment_tracks(tracks: Tracks, config: ActivityConfig) -> tuple[list[_Seg], dict[int, Any]]:
    """Resample, symbolise and segment every long-enough track.

    Returns:
        ``(segments in track/time order, per-track info {id: {t0, t1, change_times}})``.
    """
    segs: list[_Seg] = []
    info: dict[int, Any] = {}
    dt = config.resample_s
    for tid in sorted(tracks):
        t, xy = tracks[tid]
        if t.size < 3 or t[-1] - t[0] < config.min_track_s:
            continue
        keep = np.concatenate([[True], np.diff(t) > 0])
        tr, pr = resample_trajectory(t[keep], xy[keep], dt)
        sym = trajectory_symbols(pr, config.stationary_m)
        if sym.size == 0:
            continue
        seg = _segment(sym, config)
        for (a, b), c, p in zip(seg.bounds, seg.counts, seg.distributions, strict=True):
            segs.append(_Seg(tid, float(tr[a]), float(tr[b]), c, p, pr[a : b + 1].copy()))
        info[tid] = {
            "t_start": float(tr[0]),
            "t_end": float(tr[-1]),
            "n_symbols": int(sym.size),
            "change_times": [float(tr[i]) for i in seg.change_points],
        }
    return segs, info


def _interactions(
    segs: list[_Seg], labels: NDArray[np.int64], config: ActivityConfig
) -> dict[str, Any]:
    act = [
        ActivitySegment(s.track, s.t_start, s.t_end, s.distribution, int(lab))
        for s, lab in zip(segs, labels, strict=True)
    ]
    cands = detect_interactions(act, config.interaction_kl_bits, min_overlap_s=config.min_overlap_s)
    listed = []
    pairs: dict[tuple[int, int], dict[str, Any]] = {}
    for c in cands:
        a, b = sorted((int(c.first.person_id), int(c.second.person_id)))
        stationary = bool(
            c.first.distribution[0] >= config.stationary_p0
            and c.second.distribution[0] >= config.stationary_p0
        )
        item = {
            "ids": [a, b],
            "t_start": max(c.first.t_start, c.second.t_start),
            "t_end": min(c.first.t_end, c.second.t_end),
            "symmetric_kl_bits": c.symmetric_kl_bits,
            "entropy_bits": c.entropy_bits,
            "stationary_pair": stationary,
        }
        if len(listed) < config.max_candidates_listed:
            listed.append(item)
        p = pairs.setdefault(
            (a, b),
            {"ids": [a, b], "overlap_s": 0.0, "weighted_entropy": 0.0, "n_candidates": 0,
             "stationary_overlap_s": 0.0, "intervals": []},
        )  # fmt: skip
        if stationary:
            p["stationary_overlap_s"] += c.overlap_s
            continue
        p["overlap_s"] += c.overlap_s
        p["weighted_entropy"] += c.overlap_s * c.entropy_bits
        p["n_candidates"] += 1
        p["intervals"].append([item["t_start"], item["t_end"]])
    ranked, stationary_only = [], []
    for p in pairs.values():
        if p["overlap_s"] > 0:
            p["score_bits"] = p["weighted_entropy"] / p["overlap_s"]
        else:
            p["score_bits"] = None
        del p["weighted_entropy"]
        p["intervals"].sort()
        if p["overlap_s"] >= config.min_pair_overlap_s:
            ranked.append(p)
        elif p["stationary_overlap_s"] > 0 and p["overlap_s"] == 0:
            stationary_only.append(p)
    ranked.sort(key=lambda p: (-p["score_bits"], -p["overlap_s"]))
    return {
        "threshold_bits": config.interaction_kl_bits,
        "n_candidates": len(cands),
        "n_stationary_candidates": sum(
            1
            for c in cands
            if c.first.distribution[0] >= config.stationary_p0
            and c.second.distribution[0] >= config.stationary_p0
        ),
        "candidates": listed,
        "ranked_pairs": ranked,
        "stationary_false_positive_pairs": stationary_only,
    }


def _prediction(
    segs: list[_Seg], labels: NDArray[np.int64], n_clusters: int, config: ActivityConfig
) -> dict[str, Any]:
    by_track: dict[int, list[ActivitySegment]] = {}
    for s, lab in zip(segs, labels, strict=True):
        by_track.setdefault(s.track, []).append(
            ActivitySegment(s.track, s.t_start, s.t_end, s.distribution, int(lab))
        )
    ids = sorted(by_track)[: config.prediction_max_tracks]
    models = {i: fit_markov_model([[s.label for s in by_track[i]]], n_clusters) for i in ids}
    totals = {h: [0, 0, 0, 0] for h in config.history_lengths}
    n_pairs = 0
    for a, b in itertools.combinations(ids, 2):
        la, lb = align_activity_sequences(by_track[a], by_track[b])
        if len(la) <= min(config.history_lengths):
            continue
        others = [models[k] for k in ids if k not in (a, b)]
        if not others:
            continue
        n_pairs += 1
        for sc in evaluate_interaction_prediction(others, [(la, lb)], config.history_lengths):
            tot = totals[sc.history_length]
            tot[0] += sc.tp
            tot[1] += sc.fp
            tot[2] += sc.fn
            tot[3] += sc.tn
    rows = []
    for h, (tp, fp, fn, tn) in totals.items():
        rows.append(
            {
                "history_length": h,
                "tp": tp,
                "fp": fp,
                "fn": fn,
                "tn": tn,
                "recall": tp / (tp + fn) if tp + fn else None,
                "precision": tp / (tp + fp) if tp + fp else None,
            }
        )
    return {"method": "leave-pair-out Markov models", "n_pairs": n_pairs, "by_history": rows}


def _anomaly(
    segs: list[_Seg], labels: NDArray[np.int64], n_clusters: int, session: tuple[float, float],
    config: ActivityConfig,
) -> dict[str, Any]:  # fmt: skip
    w = config.anomaly_window_s
    t0, t1 = session
    if t1 - t0 < w:
        return {"window_s": w, "windows": [], "flagged": [], "note": "session < one window"}
    times = np.array([s.t_start for s in segs])
    counts, starts = window_counts(times, labels, n_clusters, t0, t1, w)
    model = PoissonActivityModel.fit(counts, w)
    tail = model.tail_probabilities(counts)
    flags = tail < config.anomaly_threshold
    windows = []
    for j in range(counts.shape[0]):
        windows.append(
            {
                "t_start": float(starts[j]),
                "t_end": float(starts[j] + w),
                "total": int(counts[j].sum()),
                "min_tail_probability": float(tail[j].min()),
                "flagged_clusters": np.flatnonzero(flags[j]).tolist(),
            }
        )
    return {
        "window_s": w,
        "threshold": config.anomaly_threshold,
        "rates_per_window": model.rates.tolist(),
        "windows": windows,
        "flagged": [win for win in windows if win["flagged_clusters"]],
    }


def run_activity(
    tracks: Tracks,
    config: ActivityConfig | None = None,
    *,
    environment: str = "indoor",
    session: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """Run the activity stage on tracks (see module docstring).

    Args:
        tracks: ``{id: (t (N,) s, xy (N, 2) world m)}``.
        config: parameters.
        environment: ``"indoor"`` (KL clustering, prediction) or ``"outdoor"`` (spline
            clustering).
        session: ``(t_start, t_end)`` of the observation, seconds (default: the tracks'
            span); the anomaly windows tile it.

    Returns:
        The JSON-ready ``activity.json`` document.
    """
    cfg = config or ActivityConfig()
    if environment not in ("indoor", "outdoor"):
        raise ValueError(f"environment must be indoor or outdoor, got {environment!r}")
    segs, info = segment_tracks(tracks, cfg)
    if session is None:
        ts = [t for t, _ in tracks.values() if t.size]
        session = (min(t[0] for t in ts), max(t[-1] for t in ts)) if ts else (0.0, 0.0)
    doc: dict[str, Any] = {
        "environment": environment,
        "config": asdict(cfg),
        "session": list(session),
        "n_tracks": len(tracks),
        "n_tracks_segmented": len(info),
        "n_segments": len(segs),
        "tracks": {str(k): v for k, v in info.items()},
    }
    if not segs:
        doc.update(segments=[], clusters=None, interactions=None, prediction=None, anomaly=None)
        return doc
    n_clu = cfg.indoor_clusters if environment == "indoor" else cfg.outdoor_clusters
    n_clu = min(n_clu, len(segs))
    if environment == "indoor":
        clu = cluster_distributions(np.stack([s.distribution for s in segs]), n_clusters=n_clu)
    else:
        clu = cluster_tracks([s.xy for s in segs], n_clusters=n_clu)
    labels = clu.labels
    doc["segments"] = [
        {
            "track": s.track,
            "t_start": s.t_start,
            "t_end": s.t_end,
            "label": int(lab),
            "entropy_bits": float(entropy(s.distribution)),
            "p_stationary": float(s.distribution[0]),
        }
        for s, lab in zip(segs, labels, strict=True)
    ]
    doc["clusters"] = {
        "n_clusters": clu.n_clusters,
        "metric": "symmetric KL (bits)" if environment == "indoor" else "mean point distance (m)",
        "sizes": np.bincount(labels, minlength=clu.n_clusters).tolist(),
    }
    by_track: dict[int, list[int]] = {}
    for s, lab in zip(segs, labels, strict=True):
        by_track.setdefault(s.track, []).append(int(lab))
    doc["markov_models"] = len(by_track)
    doc["interactions"] = _interactions(segs, labels, cfg)
    doc["prediction"] = (
        _prediction(segs, labels, clu.n_clusters, cfg) if environment == "indoor" else None
    )
    doc["anomaly"] = _anomaly(segs, labels, clu.n_clusters, session, cfg)
    return doc
