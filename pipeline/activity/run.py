"""Activity modelling of a set of person tracks, end to end (paper §4–6): → ``activity.json``.

:func:`run_activity` takes tracks ``{id: (t (N,) s, xy (N, 2) world m)}`` — from the laser
tracker, or the truth trajectories as an upper bound (:func:`truth_tracks`) — and runs:

1. **resample** every track longer than ``min_track_s`` at 0.5 s (3-point LSQ lines),
   **symbols** (nine canonical displacements), **segmentation** (recursive JS with the
   Bernaola-Galván stop at ``segmentation.confidence``, segments ≥
   ``segmentation.min_symbols``). With ``segmentation.method="auto"`` (default) a track
   longer than ``segmentation.sliding_window`` symbols is segmented with the paper's
   sliding-window variant instead (at ``segmentation.sliding_confidence``), because on
   long tracks that alternate between activities the first recursive split is masked
   (:func:`.segmentation.segment_sliding`);
   ``"offline"`` / ``"sliding"`` force one method for every track;
   (field names: :class:`.config.ActivityConfig`, nested by stage);
2. **clustering** of all segments: indoors by symmetric KL of their Witten–Bell
   distributions (``clustering.indoor_clusters``, paper: 15), outdoors by mean point
   distance of 20-point spline resamples of the segment's positions
   (``clustering.outdoor_clusters``, paper: 20);
3. **Markov models**: one per track (its sequence of segment labels, start → … → end);
4. **interactions**: concurrent segments of different tracks with symmetric KL below
   ``interactions.kl_bits``, ranked by mean entropy. A candidate whose two segments are
   both stationary (``p(0) ≥ stationary_p0``) is kept but marked
   ``"stationary_pair": true`` — the paper's known false positive (two people sitting
   are "similar"), and left out of the ranking unless
   ``interactions.stationary_filter`` is off. Per track pair the non-stationary
   candidates are pooled:
   ``score`` = overlap-weighted mean entropy; pairs with at least
   ``interactions.min_pair_overlap_s`` of candidate overlap are ranked by it.
   The paper's second case, people moving the same way (following, side by side), is
   found from the tracks themselves (``interactions.co_moving``,
   :func:`.interactions.detect_co_moving`): aligned velocities, the follower on the
   leader's path a few seconds later;
5. **prediction** of the next interaction (indoors, paper §7.3): one Markov model per
   activity sequence (track) of the first ``prediction.train_fraction`` of the session
   (the paper learned its models in one session and tested them on another); in the
   rest, for every pair of *persons* the label sequences are aligned at every activity
   change of either and each history of length ``h`` = 7 … 13 predicts whether the
   next labels are equal; recall / precision, per pair of persons its counts
   (``pairs``) and bootstrap intervals over pairs (``bootstrap``,
   ``prediction.bootstrap_*``); with ``prediction.folds = 2`` (default) the two
   periods then swap roles (2-fold cross-validation). A person is a track
   (``prediction.sequences="track"``, the paper; also a truth trajectory, whose id is kept across
   visits) or, by default (``"place"``), the tracks re-identified by the desk where
   they sit (:func:`place_identities`), since a tracker loses people who leave the
   room; ``prediction_by_track`` then gives the per-track result as well;
6. **anomaly** (paper §6): per cluster, activity counts in 5-minute windows; a window
   is flagged when some cluster's upper-tail probability ``P(X ≥ n)`` is below
   ``anomaly.threshold`` (1e-4). ``anomaly.model="poisson"`` is the paper's model
   (every segment start an activity, Poisson rate = mean count per window over the
   session); the default ``"compound"`` counts an activity once per run of
   same-cluster segments of a track and models people who arrive together: parties
   (same cluster, starts within ``anomaly.group_gap_s`` s and
   ``anomaly.group_radius_m`` m) are Poisson (rate over the session, as the paper) and
   each brings a number of activities from the session's party-size distribution
   (:class:`.anomaly.CompoundPoissonActivityModel`). The paper's model's flags are
   listed too (``poisson_segments_flagged_t_start``).

Times in the output are seconds on the dataset clock.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Hashable, Iterable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.compute as pc
from numpy.typing import NDArray

from contracts import paths
from contracts.io import open_table, read_json, read_row_group

from .anomaly import (
    CompoundPoissonActivityModel,
    PoissonActivityModel,
    group_parties,
    window_counts,
)
from .clustering import (
    assign_distributions,
    assign_tracks,
    cluster_distributions,
    cluster_tracks,
)
from .config import ActivityConfig
from .distributions import entropy
from .interactions import (
    ActivitySegment,
    TrackGrid,
    align_activity_sequences,
    bootstrap_prediction,
    bootstrap_rows,
    co_moving_block,
    collect_track_grids,
    detect_interactions,
    evaluate_interaction_prediction,
    pair_clusters,
)
from .markov import fit_markov_model
from .resample import resample_trajectory
from .segmentation import (
    Segmentation,
    segment,
    segment_sliding,
    segmentation_from_change_points,
)
from .symbols import motion_symbols, trajectory_symbols

__all__ = [
    "ActivityConfig",
    "environment_kind",
    "iter_truth_tracks",
    "place_identities",
    "run_activity",
    "run_activity_stream",
    "segment_track",
    "segment_tracks",
    "truth_tracks",
]

Tracks = dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]]


def environment_kind(dataset_dir: str | Path, config: ActivityConfig) -> str:
    """``"indoor"`` or ``"outdoor"``: the config's choice, or for ``"auto"`` outdoor iff
    the dataset's ``spec.json`` environment name mentions a courtyard or outdoor."""
    if config.environment != "auto":
        return config.environment
    p = Path(dataset_dir) / paths.SPEC
    name = ""
    if p.is_file():
        env = read_json(p).get("environment", {})
        name = str(env.get("name", "")) if isinstance(env, dict) else ""
    return "outdoor" if any(k in name.lower() for k in ("courtyard", "outdoor")) else "indoor"


def truth_tracks(dataset_dir: str | Path) -> Tracks:
    """Truth person trajectories of a dataset (``truth/trajectories.parquet``) as tracks
    ``{id: (t (N,) s, xy (N, 2) world m)}``, ids ascending (all at once; see
    :func:`iter_truth_tracks`).

    This is the *oracle* input (upper bound of the activity stage), not sensor data.
    """
    return dict(sorted(iter_truth_tracks(dataset_dir), key=lambda item: item[0]))


def iter_truth_tracks(
    dataset_dir: str | Path,
) -> Iterator[tuple[int, tuple[NDArray[np.float64], NDArray[np.float64]]]]:
    """The truth person trajectories one at a time, ``(id, (t, xy))`` in time order (rows
    with a non-finite time or position left out), each as soon as the last row group
    holding it has been read (a first pass over the ``id`` column finds it): memory is
    one row group plus the persons that span it, not the session. Oracle input."""
    path = Path(dataset_dir) / paths.TRAJECTORIES
    pf = open_table(path, "trajectories", dataset_dir)
    n_groups = pf.metadata.num_row_groups
    last_group: dict[int, int] = {}
    for g in range(n_groups):
        for i in np.unique(read_row_group(pf, path, g, ["id"]).column("id").to_numpy()).tolist():
            last_group[int(i)] = g
    parts: dict[int, list[tuple[NDArray[np.float64], NDArray[np.float64]]]] = {}
    for g in range(n_groups):
        table = read_row_group(pf, path, g, ["t", "id", "type", "x", "y"])
        person = pc.fill_null(pc.equal(table.column("type"), "person"), False).to_numpy(
            zero_copy_only=False
        )
        t = table.column("t").to_numpy()
        ids = table.column("id").to_numpy()
        xy = np.stack([table.column("x").to_numpy(), table.column("y").to_numpy()], axis=1)
        sel = np.flatnonzero(person & np.isfinite(xy).all(axis=1) & np.isfinite(t))
        order = sel[np.argsort(ids[sel], kind="stable")]
        cuts = np.flatnonzero(np.diff(ids[order])) + 1
        for seg in np.split(order, cuts) if order.size else []:
            parts.setdefault(int(ids[seg[0]]), []).append((t[seg], xy[seg]))
        del table, t, xy, ids
        for i in sorted(k for k in parts if last_group[k] == g):
            got = parts.pop(i)
            tt = np.concatenate([q[0] for q in got])
            pp = np.concatenate([q[1] for q in got])
            o = np.argsort(tt, kind="stable")
            yield i, (tt[o], pp[o])


@dataclass(frozen=True)
class _Seg:
    track: int
    t_start: float
    t_end: float
    counts: NDArray[np.int64]
    distribution: NDArray[np.float64]
    xy: NDArray[np.float64]
    piece: int = 0


def _pieces(t: NDArray[np.float64], max_gap_s: float) -> list[slice]:
    """Index ranges of ``t`` between time gaps longer than ``max_gap_s``."""
    cuts = (np.flatnonzero(np.diff(t) > max_gap_s) + 1).tolist()
    edges = [0, *cuts, t.size]
    return [slice(a, b) for a, b in itertools.pairwise(edges)]


def _segment(sym: NDArray[np.int64], config: ActivityConfig) -> Segmentation:
    method = config.segmentation.method
    if method == "offline" or (method == "auto" and sym.size <= config.segmentation.sliding_window):
        return segment(
            sym,
            confidence=config.segmentation.confidence,
            min_len=config.segmentation.min_symbols,
            min_first=config.segmentation.min_edge_symbols,
            min_last=config.segmentation.min_edge_symbols,
        )
    if method not in ("auto", "sliding"):
        raise ValueError(f"segmentation must be auto, offline or sliding, got {method!r}")
    return segment_sliding(
        sym,
        config.segmentation.sliding_window,
        min_len=config.segmentation.min_symbols,
        confidence=config.segmentation.sliding_confidence,
        min_edge=config.segmentation.min_edge_symbols,
    )


def segment_track(
    tid: int, t_all: NDArray[np.float64], xy_all: NDArray[np.float64], config: ActivityConfig
) -> tuple[list[_Seg], dict[str, Any] | None]:
    """Resample, symbolise and segment one track ``tid`` (``t (N,)`` s, ``xy (N, 2)``
    world m; see :func:`segment_tracks`): its segments in time order and its info
    (None when no piece is long enough)."""
    segs: list[_Seg] = []
    dt = config.resample_s
    keep = np.concatenate([[True], np.diff(t_all) > 0]) if t_all.size else t_all > 0
    t_all, xy_all = t_all[keep], xy_all[keep]
    visits: list[list[float]] = []
    changes: list[float] = []
    n_sym = 0
    for sl in _pieces(t_all, config.max_gap_s):
        t, xy = t_all[sl], xy_all[sl]
        if t.size < 3 or t[-1] - t[0] < config.min_track_s:
            continue
        tr, pr = resample_trajectory(t, xy, dt)
        sym = trajectory_symbols(pr, config.stationary_m)
        if sym.size == 0:
            continue
        seg = _segment_symbols(sym, pr, config)
        for (a, b), c, p in zip(seg.bounds, seg.counts, seg.distributions, strict=True):
            segs.append(
                _Seg(tid, float(tr[a]), float(tr[b]), c, p, pr[a : b + 1].copy(), len(visits))
            )
        visits.append([float(tr[0]), float(tr[-1])])
        changes += [float(tr[i]) for i in seg.change_points]
        n_sym += int(sym.size)
    if not visits:
        return segs, None
    info = {
        "t_start": visits[0][0],
        "t_end": visits[-1][1],
        "n_symbols": n_sym,
        "change_times": changes,
        "visits": visits,
    }
    return segs, info


def _segment_symbols(
    sym: NDArray[np.int64], xy: NDArray[np.float64], config: ActivityConfig
) -> Segmentation:
    """Segmentation of one resampled piece: change points on the configured alphabet
    (``segmentation.symbols``), distributions of the canonical displacements ``sym``."""
    if config.segmentation.symbols == "displacement":
        return _segment(sym, config)
    sc = config.segmentation
    moves = motion_symbols(xy, config.stationary_m, sc.fast_m, sc.still_m)
    return segmentation_from_change_points(sym, _segment(moves, config).change_points)


def segment_tracks(tracks: Tracks, config: ActivityConfig) -> tuple[list[_Seg], dict[int, Any]]:
    """Resample, symbolise and segment every long-enough track.

    A track with time gaps longer than ``max_gap_s`` (a person who left and came back,
    e.g. a truth trajectory) is cut into *pieces* (visits), each resampled and segmented
    on its own; the start of a piece is no change point.

    Returns:
        ``(segments in track/time order, per-track info {id: {t_start, t_end,
        n_symbols, change_times, visits}})``.
    """
    segs, info, _, _ = _segment_stream(((k, tracks[k]) for k in sorted(tracks)), config)
    return segs, info


def _segment_stream(
    tracks: Iterable[tuple[int, tuple[NDArray[np.float64], NDArray[np.float64]]]],
    config: ActivityConfig,
) -> tuple[list[_Seg], dict[int, Any], int, tuple[float, float] | None]:
    """:func:`segment_track` of tracks that arrive one at a time, in any id order (each
    track's samples are dropped once segmented). Returns ``(segments in track/time
    order, info by id (ascending), number of tracks, (first, last) sample time or
    None)``."""
    by_id: dict[int, tuple[list[_Seg], dict[str, Any] | None]] = {}
    t0, t1 = np.inf, -np.inf
    for tid, (t, xy) in tracks:
        if tid in by_id:
            raise ValueError(f"track {tid} given twice")
        if t.size:
            t0, t1 = min(t0, float(t[0])), max(t1, float(t[-1]))
        by_id[tid] = segment_track(tid, t, xy, config)
    segs: list[_Seg] = []
    info: dict[int, Any] = {}
    for tid in sorted(by_id):
        s, i = by_id[tid]
        segs += s
        if i is not None:
            info[tid] = i
    return segs, info, len(by_id), ((t0, t1) if t0 <= t1 else None)


def place_identities(
    segs: list[_Seg], config: ActivityConfig
) -> tuple[dict[int, int], list[dict[str, Any]]]:
    """Re-identify tracks of the same person by the place where they sit (indoors).

    A laser tracker cannot keep a person's identity across leaving the room, but lab
    regulars come back to *their* desk. A track's *place* is the mean position of its
    longest stationary segment (``p(0) ≥ stationary_p0``) if that lasts at least
    ``place_min_s``; places within ``place_radius_m`` of each other are one desk
    (greedy, in order of first use). The tracks of a desk, in time order, are chained
    into persons: a track joins the first person of that desk whose last track ended
    before it started, else it starts a new person (two people at one desk at the same
    time stay two). Tracks without a place are persons of their own. Assumption: one
    person per desk per session (true for the lab scene; wrong in a hot-desking office).

    Returns:
        ``({track: person}, [{person, place_xy, tracks}])`` — a person is numbered by its
        first track's id.
    """
    by_track: dict[int, list[_Seg]] = {}
    for sg in segs:
        by_track.setdefault(sg.track, []).append(sg)
    places: list[np.ndarray] = []
    desk_of: dict[int, int] = {}
    for tid in sorted(by_track, key=lambda k: by_track[k][0].t_start):
        still = [
            sg
            for sg in by_track[tid]
            if sg.distribution[0] >= config.stationary_p0
            and sg.t_end - sg.t_start >= config.prediction.place_min_s
        ]
        if not still:
            continue
        best = max(still, key=lambda sg: sg.t_end - sg.t_start)
        xy = best.xy.mean(axis=0)
        for k, q in enumerate(places):
            if float(np.hypot(*(xy - q))) <= config.prediction.place_radius_m:
                desk_of[tid] = k
                break
        else:
            desk_of[tid] = len(places)
            places.append(xy)
    person = {tid: tid for tid in by_track}
    groups: list[dict[str, Any]] = []
    for k, q in enumerate(places):
        tids = sorted(
            (t for t, d in desk_of.items() if d == k), key=lambda t: by_track[t][0].t_start
        )
        chains: list[list[int]] = []
        for tid in tids:
            t0 = by_track[tid][0].t_start
            for ch in chains:
                if by_track[ch[-1]][-1].t_end <= t0:
                    ch.append(tid)
                    break
            else:
                chains.append([tid])
        for ch in chains:
            for tid in ch:
                person[tid] = ch[0]
            groups.append({"person": ch[0], "place_xy": [float(q[0]), float(q[1])], "tracks": ch})
    return person, groups


def _interactions(
    segs: list[_Seg], labels: NDArray[np.int64], config: ActivityConfig
) -> dict[str, Any]:
    act = [
        ActivitySegment(s.track, s.t_start, s.t_end, s.distribution, int(lab))
        for s, lab in zip(segs, labels, strict=True)
    ]
    cands = detect_interactions(
        act, config.interactions.kl_bits, min_overlap_s=config.interactions.min_overlap_s
    )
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
        if len(listed) < config.interactions.max_candidates_listed:
            listed.append(item)
        p = pairs.setdefault(
            (a, b),
            {"ids": [a, b], "overlap_s": 0.0, "weighted_entropy": 0.0, "n_candidates": 0,
             "stationary_overlap_s": 0.0, "intervals": []},
        )  # fmt: skip
        if stationary:
            p["stationary_overlap_s"] += c.overlap_s
            if config.interactions.stationary_filter:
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
        if p["overlap_s"] >= config.interactions.min_pair_overlap_s:
            ranked.append(p)
        elif p["stationary_overlap_s"] > 0 and p["overlap_s"] == 0:
            stationary_only.append(p)
    ranked.sort(key=lambda p: (-p["score_bits"], -p["overlap_s"]))
    return {
        "threshold_bits": config.interactions.kl_bits,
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


def _split_at(
    segs: list[_Seg],
    labels: NDArray[np.int64],
    t_split: float,
    person: dict[int, int],
    reverse: bool = False,
) -> tuple[
    dict[tuple[int, int], list[int]],
    dict[tuple[int, int], bool],
    dict[int, list[ActivitySegment]],
]:
    """Split the labelled segments at ``t_split`` (s): training before it, test after
    (``reverse``: training after, test before).

    Returns:
        ``(training label sequences by (track, piece), whether each such sequence lies
        wholly in the training period, time-sorted test segments by person)``.
    """
    seq: dict[tuple[int, int], list[int]] = {}
    whole: dict[tuple[int, int], bool] = {}
    by_person: dict[int, list[ActivitySegment]] = {}
    for s, lab in zip(segs, labels, strict=True):
        key = (s.track, s.piece)
        before, after = s.t_end <= t_split, s.t_start >= t_split
        train, test = (after, before) if reverse else (before, after)
        whole[key] = whole.get(key, True) and train
        if train:
            seq.setdefault(key, []).append(int(lab))
        elif test:
            pid = person.get(s.track, s.track)
            by_person.setdefault(pid, []).append(
                ActivitySegment(pid, s.t_start, s.t_end, s.distribution, int(lab))
            )
    for v in by_person.values():
        v.sort(key=lambda sg: sg.t_start)
    return seq, whole, by_person


def _history_rows(totals: dict[int, list[int]]) -> list[dict[str, Any]]:
    """The ``by_history`` rows: confusion counts ``[tp, fp, fn, tn]`` per history length,
    with recall and precision (``None`` when undefined)."""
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
    return rows


def _prediction(
    segs: list[_Seg],
    labels: NDArray[np.int64],
    n_clusters: int,
    config: ActivityConfig,
    session: tuple[float, float],
    person: dict[int, int] | None = None,
) -> dict[str, Any]:
    """Next-interaction prediction (paper §7.3) over pairs of *persons*.

    As in the paper, Markov models are learned in one period and tested in another: the
    models come from the first ``prediction.train_fraction`` of the session (one model
    per activity sequence — a track, or one visit of a truth trajectory with gaps — made
    of its segments that end before the split), the test uses the segments that start
    after it. A person's test sequence is the time order of the segments of all its
    tracks (``person``: track → person; default every track is a person). For every
    pair of persons the label sequences are aligned at every activity change of either
    (:func:`.interactions.align_activity_sequences`, only where both are present;
    changes less than ``prediction_min_interval_s`` apart — the segmentation's minimum
    segment — are one joint change), and each history of ``h`` labels predicts whether
    the next labels are equal. With ``prediction.folds = 2`` the roles of the two
    periods are then swapped (models from the second, test on the first: 2-fold
    cross-validation, twice the test data); a pair is a pair of persons in one fold.
    """
    person = person or {}
    t_split = session[0] + config.prediction.train_fraction * (session[1] - session[0])
    hist = config.prediction.history_lengths
    totals = {h: [0, 0, 0, 0] for h in hist}
    lengths = []
    pair_rows: list[dict[str, Any]] = []
    n_models: list[int] = []
    n_persons: list[int] = []
    for fold in range(config.prediction.folds):
        reverse = fold == 1
        seq, whole, by_person = _split_at(segs, labels, t_split, person, reverse)
        # a sequence cut by the split has not ended (forward fold: no transition to the
        # end state) or not begun (reverse fold: no transition from the start state)
        models = [
            fit_markov_model([v], n_clusters, complete=whole[k] or reverse,
                             begun=whole[k] or not reverse)
            for k, v in seq.items()
        ]  # fmt: skip
        n_models.append(len(models))
        n_persons.append(len(by_person))
        ids = sorted(by_person)[: config.prediction.max_tracks]
        for a, b in itertools.combinations(ids, 2):
            la, lb = align_activity_sequences(
                by_person[a], by_person[b], config.prediction.min_interval_s
            )
            if len(la) <= min(hist) or not models:
                continue
            lengths.append(len(la))
            row = []
            for sc in evaluate_interaction_prediction(models, [(la, lb)], hist, entry=False):
                tot = totals[sc.history_length]
                for k, v in enumerate((sc.tp, sc.fp, sc.fn, sc.tn)):
                    tot[k] += v
                row.append([sc.tp, sc.fp, sc.fn, sc.tn])
            pair_rows.append(
                {"persons": [int(a), int(b)], "fold": fold, "aligned_length": len(la),
                 "counts": row}
            )  # fmt: skip
    rows = _history_rows(totals)
    return {
        "method": "Markov models (one per activity sequence) of the training period",
        "train_until_s": t_split,
        "folds": config.prediction.folds,
        "n_models": n_models[0],
        "n_models_by_fold": n_models,
        "n_persons": n_persons[0],
        "n_persons_by_fold": n_persons,
        "n_pairs": len(pair_rows),
        "aligned_length_median": float(np.median(lengths)) if lengths else None,
        "by_history": rows,
        "bootstrap": _bootstrap(pair_rows, config),
        "pairs": pair_rows,
    }


def _bootstrap(pair_rows: list[dict[str, Any]], config: ActivityConfig) -> dict[str, Any]:
    """Bootstrap intervals over pairs of persons (:func:`.interactions.bootstrap_prediction`)
    of the per-pair ``counts`` ``[tp, fp, fn, tn]`` per history length; the two folds of
    one pair are one resampling unit (:func:`.interactions.pair_clusters`)."""
    pc = config.prediction
    counts = pair_clusters(pair_rows, len(pc.history_lengths))
    b = bootstrap_prediction(
        counts, pc.history_lengths, n_resamples=pc.bootstrap_resamples,
        seed=pc.bootstrap_seed, level=pc.bootstrap_level,
    )  # fmt: skip
    return {
        "unit": "pair of persons (its folds together)",
        "n_units": int(counts.shape[0]),
        "n_resamples": pc.bootstrap_resamples,
        "seed": pc.bootstrap_seed,
        "level": pc.bootstrap_level,
        "by_history": bootstrap_rows(b, counts),
    }


def _activities(segs: list[_Seg], labels: NDArray[np.int64]) -> list[int]:
    """Indices of the segments that start an *activity*: consecutive segments of one
    track with the same cluster label are one activity (a split inside one cluster
    is not a second occurrence)."""
    out = []
    prev: dict[int, tuple[int, float]] = {}
    for i in sorted(range(len(segs)), key=lambda k: (segs[k].track, segs[k].t_start)):
        s, lab = segs[i], int(labels[i])
        last = prev.get(s.track)
        if last is None or last[0] != lab or s.t_start - last[1] > 1e-6:
            out.append(i)
        prev[s.track] = (lab, s.t_end)
    return sorted(out, key=lambda k: segs[k].t_start)


def _anomaly(
    segs: list[_Seg], labels: NDArray[np.int64], n_clusters: int, session: tuple[float, float],
    config: ActivityConfig,
) -> dict[str, Any]:  # fmt: skip
    w = config.anomaly.window_s
    t0, t1 = session
    if t1 - t0 < w:
        return {"window_s": w, "windows": [], "flagged": [], "note": "session < one window"}
    # the paper's model: every segment start is an activity, Poisson per cluster
    times = np.array([s.t_start for s in segs])
    seg_counts, starts = window_counts(times, labels, n_clusters, t0, t1, w)
    poisson = PoissonActivityModel.fit(seg_counts, w)
    poisson_tail = poisson.tail_probabilities(seg_counts)
    # activities (same-cluster runs of a track merged) arriving in parties
    act = _activities(segs, labels)
    a_t = times[act]
    a_lab = labels[act]
    a_xy = np.array([segs[i].xy[0] for i in act]).reshape(-1, 2)
    party = group_parties(
        a_t, a_lab, a_xy, config.anomaly.group_gap_s, config.anomaly.group_radius_m
    )
    counts, _ = window_counts(a_t, a_lab, n_clusters, t0, t1, w)
    n_win = counts.shape[0]
    inside = (a_t >= t0) & (a_t < t0 + n_win * w)
    compound = CompoundPoissonActivityModel.fit(
        a_lab[inside], np.unique(party[inside], return_inverse=True)[1], n_clusters, n_win * w, w
    )
    compound_tail = compound.tail_probabilities(counts)
    if config.anomaly.model == "poisson":
        tail, cnt = poisson_tail, seg_counts
    elif config.anomaly.model == "compound":
        tail, cnt = compound_tail, counts
    else:
        raise ValueError(f"anomaly_model must be compound or poisson, got {config.anomaly.model!r}")
    flags = tail < config.anomaly.threshold
    windows = []
    for j in range(n_win):
        windows.append(
            {
                "t_start": float(starts[j]),
                "t_end": float(starts[j] + w),
                "total": int(cnt[j].sum()),
                "parties": int(np.unique(party[(a_t >= starts[j]) & (a_t < starts[j] + w)]).size),
                "min_tail_probability": float(tail[j].min()),
                "flagged_clusters": np.flatnonzero(flags[j]).tolist(),
            }
        )
    p_flags = poisson_tail < config.anomaly.threshold
    return {
        "window_s": w,
        "model": config.anomaly.model,
        "threshold": config.anomaly.threshold,
        "rates_per_window": (
            compound.mean_counts() if config.anomaly.model == "compound" else poisson.rates
        ).tolist(),
        "party_rates_per_window": compound.party_rates.tolist(),
        "party_size_pmf": compound.size_pmf.tolist(),
        "n_activities": len(act),
        "n_parties": int(np.unique(party).size),
        "windows": windows,
        "flagged": [win for win in windows if win["flagged_clusters"]],
        "poisson_segments_flagged_t_start": [
            float(starts[j]) for j in range(n_win) if p_flags[j].any()
        ],
    }


def _cluster_segments(segs: list[_Seg], cfg: ActivityConfig, environment: str) -> Any:
    """Cluster the segments: KL clustering of their motion-class distributions indoors,
    spline clustering of their paths outdoors (cluster count capped by ``len(segs)``).
    With more than ``clustering.max_segments`` segments, an evenly spread subset of that
    size is clustered and the others are assigned to the nearest prototype (bounded
    memory); the result then carries ``labels`` for all and the subset's tree."""
    n_clu = (
        cfg.clustering.indoor_clusters
        if environment == "indoor"
        else cfg.clustering.outdoor_clusters
    )
    n_clu = min(n_clu, len(segs))
    m = len(segs)
    sub = (
        np.unique(np.linspace(0, m - 1, cfg.clustering.max_segments).round().astype(np.int64))
        if m > cfg.clustering.max_segments
        else None
    )
    part = segs if sub is None else [segs[i] for i in sub.tolist()]
    if environment == "indoor":
        clu = cluster_distributions(np.stack([s.distribution for s in part]), n_clusters=n_clu)
    else:
        clu = cluster_tracks([s.xy for s in part], n_clusters=n_clu)
    if sub is None:
        return clu
    rest = np.setdiff1d(np.arange(m), sub)
    labels = np.empty(m, dtype=np.int64)
    labels[sub] = clu.labels
    for a in range(0, rest.size, 4096):  # assignment in blocks: (block, C) distances
        idx = rest[a : a + 4096]
        if environment == "indoor":
            lab, _ = assign_distributions(
                np.stack([segs[i].distribution for i in idx.tolist()]), clu.prototypes
            )
        else:
            lab, _ = assign_tracks([segs[i].xy for i in idx.tolist()], clu.prototypes)
        labels[idx] = lab
    return dataclasses.replace(clu, labels=labels)


def _segment_entries(segs: list[_Seg], labels: NDArray[np.int64]) -> list[dict[str, Any]]:
    """The ``segments`` entries of ``activity.json``: span (s), cluster label, entropy
    (bits) and stationary probability of each segment."""
    return [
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


def _add_indoor_prediction(
    doc: dict[str, Any],
    segs: list[_Seg],
    labels: NDArray[np.int64],
    n_clusters: int,
    cfg: ActivityConfig,
    session: tuple[float, float],
) -> None:
    """Add ``identities``, ``prediction`` (and with place identities
    ``prediction_by_track``) to ``doc``, in that order."""
    if cfg.prediction.sequences == "place":
        person, groups = place_identities(segs, cfg)
        doc["identities"] = {"method": "place", "persons": groups}
    else:
        person = {}
        doc["identities"] = {"method": "track"}
    doc["prediction"] = _prediction(segs, labels, n_clusters, cfg, session, person)
    doc["prediction"]["sequences"] = cfg.prediction.sequences
    if cfg.prediction.sequences == "place":
        doc["prediction_by_track"] = _prediction(segs, labels, n_clusters, cfg, session)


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
    items = ((k, tracks[k]) for k in sorted(tracks))
    return run_activity_stream(items, config, environment=environment, session=session)


def run_activity_stream(
    tracks: Iterable[tuple[int, tuple[NDArray[np.float64], NDArray[np.float64]]]],
    config: ActivityConfig | None = None,
    *,
    environment: str = "indoor",
    session: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """:func:`run_activity` of tracks ``(id, (t, xy))`` that arrive one at a time, in
    any id order (e.g. :func:`pipeline.laser.track_stream.iter_tracks`): each track is
    segmented as it comes and only its segments are kept; the result is the same as
    :func:`run_activity` of the same tracks."""
    cfg = config or ActivityConfig()
    if environment not in ("indoor", "outdoor"):
        raise ValueError(f"environment must be indoor or outdoor, got {environment!r}")
    grids: dict[Hashable, TrackGrid] = {}  # co-moving pairs need every track's grid
    tracks = collect_track_grids(tracks, cfg.interactions.co_moving, grids)
    segs, info, n_tracks, span = _segment_stream(tracks, cfg)
    if session is None:
        session = span if span is not None else (0.0, 0.0)
    doc: dict[str, Any] = {
        "environment": environment,
        "config": asdict(cfg),
        "session": list(session),
        "n_tracks": n_tracks,
        "n_tracks_segmented": len(info),
        "n_segments": len(segs),
        "tracks": {str(k): v for k, v in info.items()},
    }
    if not segs:
        doc.update(segments=[], clusters=None, interactions=None, prediction=None, anomaly=None)
        return doc
    clu = _cluster_segments(segs, cfg, environment)
    labels = clu.labels
    doc["segments"] = _segment_entries(segs, labels)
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
    doc["interactions"]["co_moving"] = co_moving_block(
        None, cfg.interactions.co_moving, grids=grids
    )
    if environment == "indoor":
        _add_indoor_prediction(doc, segs, labels, clu.n_clusters, cfg, session)
    else:
        doc["prediction"] = None
    doc["anomaly"] = _anomaly(segs, labels, clu.n_clusters, session, cfg)
    return doc
