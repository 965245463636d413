"""Score a laser run against its dataset's truth: ``score_laser_run(RUNDIR)`` → ``scores["laser"]``.

Reads ``RUNDIR/run.json`` (→ the dataset), ``RUNDIR/tracks_ground.parquet``,
``RUNDIR/activity.json``, ``RUNDIR/registration.json`` and the dataset's truth
(``truth/trajectories.parquet``, ``truth/activities.json``, ``truth/interactions.json``,
``truth/anomalies.json``, and the per-beam ``hit_id`` of the scans for visibility).

Blocks of the result (times in seconds, distances in metres):

* ``tracking`` — CLEAR-MOT / identity metrics (motmetrics, own Euclidean distance
  matrices; a pair matches within :data:`TRACK_RADIUS_M` = 0.5 m) over every scan step.
  Truth objects per step: the persons present in ``truth/trajectories.parquet`` at that
  time; a person hit by fewer than :data:`MIN_VISIBLE_BEAMS` beams of all lasers together
  is *don't-care* (hypotheses on it are neither credited nor penalised). A person who
  leaves and comes back keeps its truth id, so a new track on re-entry is an identity
  switch; ``per_visit`` repeats MOTA / IDF1 / IDSW with one truth identity per visit.
  Movers (cyclists, trolleys, pushchairs) are no persons: hypotheses assigned to one
  (jointly with the persons) are removed and counted as ``tracks_on_movers`` per class
  (:mod:`bench.movers`; the block is absent in datasets without movers).
* ``segmentation`` — change points of the activity segmentation vs truth activity
  changes (:func:`truth_change_points`). Primary truth: changes of *motion class*
  (:data:`MOTION_CLASSES`: moving / stationary / playing — labels such as ``walk`` and
  ``leave`` give the same displacement distribution and no method on positions can
  separate them); a stretch of interior activities each shorter than
  :data:`MIN_ACTIVITY_S` (the segmenter's minimum segment, 10 symbols = 5 s: a 2-s walk
  to a rest spot, a 2-s serve) is a transition, not an activity: it joins the activity
  after it, so the change is dated at the end of the activity before it, and vanishes
  if the activities on both sides are of the same class — unless the stretch lasts at
  least :data:`MIN_ACTIVITY_S` in total (a 3-s walk back to the table and the 2-s
  serve after a rest): then it is a segment of its own, with a change at each end. A
  first or last activity of a visit shorter than :data:`MIN_EDGE_ACTIVITY_S` (1 s: the
  corridor's 0.6-s step out of the door after a wait) is no change: the track ends
  with it. ``session_previous_truth_rule`` scores against the earlier rule (short
  stretches always dissolved, edges kept). Every time is the simulator's
  own script time. ``*_raw_labels`` blocks use every change of the raw label instead.
  ``session.by_type`` and ``pingpong.by_type`` report per activity type what is found:
  per change type (``"play→fetch"``: the raw labels that last longest either side)
  truth / hit / missed, and the unmatched predicted changes by the truth activity they
  fall in (``"play"``, ``"wait (<5 s)"`` for a pause shorter than the minimum segment,
  ``"unmapped track"``).
  Each pipeline track is mapped to the truth person it is matched to most often
  (per-step Hungarian matching within 0.5 m); a track's change points are attributed
  to its person, those of unmapped tracks are all false positives. Only truth change
  points inside the spans covered by that person's tracks can be found; the others are
  reported as ``uncovered`` and not counted. Matching is one-to-one within
  :data:`BOUNDARY_TOLERANCE_S` = ±5 s (10 resampled steps, the minimum segment).
  Reported for whole sessions and for the ping-pong stretch (the two players, inside
  the truth ``pingpong`` intervals: the games with their fetches and rests), per person
  (the paper's Table 1: hand-segmented = TP + FN) and pooled: TP, FP, FN, precision,
  recall, F1.
* ``interactions`` — ranked (non-stationary) interacting track pairs mapped to person
  pairs: a detected pair is correct if the truth has an interaction of those persons
  overlapping a detected interval; precision over detected pairs, recall over truth
  interaction entries; whether the top-ranked pair is the ping-pong pair; count of
  stationary-pair candidates (the paper's known false positives). ``co_moving``: the
  paper's second case, following / walking side by side, scored per kind
  (:mod:`bench.score_co_moving`: same person pair, time overlap > 0 s; opposite-direction
  passings found).
* ``anomaly`` — flagged 5-minute windows vs truth anomalous windows: ``hits`` (truth
  windows overlapped by a flagged window), ``false_flags`` (flagged windows
  overlapping none), ``false_flags_per_hour``.
* ``prediction`` — the run's next-interaction recall/precision per history length.
* ``registration`` — per-laser pose errors of the registration from the scans
  (relative to the anchor laser), its confidence and the poses tracking used.

The same segmentation / interaction / anomaly blocks are computed for the truth-input
upper bound (``activity.json["truth"]``) under ``upper_bound``; there every truth person
maps to itself.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from bench.metrics import tracking_metrics
from bench.movers import frames_of_movers
from bench.score_co_moving import co_moving_scores, opposite_passings
from contracts import paths
from contracts.errors import VigilError
from contracts.io import read_json as _read_json
from contracts.io import read_npz, read_run, read_table, read_trajectories
from pipeline.activity.run import truth_tracks
from pipeline.laser.run import read_tracks
from pipeline.laser.scans import laser_infos
from scenarios.models import activity_classes
from scenarios.movers import MOVER_CLASSES

__all__ = [
    "BOUNDARY_TOLERANCE_S",
    "MIN_VISIBLE_BEAMS",
    "TRACK_RADIUS_M",
    "laser_tracking",
    "match_boundaries",
    "prf",
    "scan_time_span",
    "score_laser_run",
    "truth_change_points",
]

TRACK_RADIUS_M = 0.5
BOUNDARY_TOLERANCE_S = 5.0
MIN_VISIBLE_BEAMS = 3


def prf(tp: int, fp: int, fn: int) -> dict[str, Any]:
    """Counts with precision, recall and F1 (None when undefined)."""
    p = tp / (tp + fp) if tp + fp else None
    r = tp / (tp + fn) if tp + fn else None
    f = 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else None
    return {"TP": tp, "FP": fp, "FN": fn, "precision": p, "recall": r, "F1": f}


def match_pairs(
    truth: Sequence[float], pred: Sequence[float], tol: float = BOUNDARY_TOLERANCE_S
) -> list[tuple[int, int]]:
    """One-to-one matching of change times within ``±tol`` s (max matches, then min error).

    Returns:
        ``[(i, j)]``: ``truth[i]`` is matched to ``pred[j]``.
    """
    a = np.asarray(truth, dtype=float)
    b = np.asarray(pred, dtype=float)
    if a.size == 0 or b.size == 0:
        return []
    d = np.abs(a[:, None] - b[None, :])
    cost = np.where(d <= tol, d, 1e6)
    r, c = linear_sum_assignment(cost)
    return [(int(i), int(j)) for i, j in zip(r, c, strict=True) if d[i, j] <= tol]


def match_boundaries(
    truth: Sequence[float], pred: Sequence[float], tol: float = BOUNDARY_TOLERANCE_S
) -> tuple[int, int, int]:
    """One-to-one matching of change times within ``±tol`` s (:func:`match_pairs`).

    Returns:
        ``(TP, FP, FN)``.
    """
    tp = len(match_pairs(truth, pred, tol))
    return tp, len(pred) - tp, len(truth) - tp


MOTION_CLASSES: dict[str, str] = activity_classes()
"""Truth activity label → motion class (labels a displacement distribution can tell apart),
as the behaviours declare them (:func:`scenarios.spec.activity_classes`)."""

MIN_ACTIVITY_S = 5.0
"""Interior truth activities shorter than this are transitions (= the segmenter's 10-symbol
minimum segment); see :func:`truth_change_points`."""


MIN_EDGE_ACTIVITY_S = 1.0
"""A first or last activity of a visit shorter than this (two 0.5-s resampled steps: at
most one displacement symbol) is no activity of its own; see :func:`truth_change_points`
(``edge_duration_s``). Example: the corridor's 0.6-s ``leave`` through the door a waiting
person stands beside — the track ends with it, so no method can date that change."""


def truth_change_points(
    activities: Sequence[Mapping[str, Any]],
    *,
    classes: Mapping[str, str] | None = None,
    min_duration_s: float = 0.0,
    edge_duration_s: float = 0.0,
    long_transitions: bool = False,
) -> dict[int, list[float]]:
    """Per person, the times at which the truth activity changes.

    Args:
        activities: ``truth/activities.json`` entries ``{id, label, t_start, t_end}``.
        classes: optional label → class map (a label missing from it is an error, not a
            new class);
            contiguous activities of the same class are one.
        min_duration_s: every maximal stretch of consecutive *interior* activities
            (not the first or last of a contiguous run: those are cut short by the
            person entering or leaving) each shorter than this is a transition and
            joins the activity after it (the change is dated at the end of the one
            before);
            if the activities on both sides have the same class, all three become one
            (no change). Contiguous equal classes are then merged again.
        edge_duration_s: the first (last) activity of a contiguous run shorter than this
            joins the one after (before) it: a change less than this after the person
            appears or before they disappear (a 0.6-s ``leave`` through the door after a
            wait, a 3-s walk in from the door) is no change inside a track, because no
            segment that short exists on either side of it.
        long_transitions: a stretch of short interior activities that lasts at least
            ``min_duration_s`` *in total* (a 3-s walk back to the table and the 2-s serve
            after a rest) is an activity of its own (class ``"transition"``, a change at
            each end) rather than a change at its start: it is as long as the shortest
            segment and moves unlike both neighbours, so a segmenter that finds where
            it ends is right.

    Returns:
        ``{person id: [change times]}`` — the start of every activity but the first of
        each contiguous run of activities.
    """
    typed = truth_change_types(
        activities,
        classes=classes,
        min_duration_s=min_duration_s,
        edge_duration_s=edge_duration_s,
        long_transitions=long_transitions,
    )
    return {pid: [t for t, _ in v] for pid, v in typed.items()}


def truth_change_types(
    activities: Sequence[Mapping[str, Any]],
    *,
    classes: Mapping[str, str] | None = None,
    min_duration_s: float = 0.0,
    edge_duration_s: float = 0.0,
    long_transitions: bool = False,
) -> dict[int, list[tuple[float, str]]]:
    """:func:`truth_change_points` with the type of every change, ``"A→B"``: ``A`` and
    ``B`` are the raw labels that last longest in the (merged) activities before and
    after it (``"play→fetch"``, ``"fetch→play"``, ``"walk→sit"``; a 2-s serve wait that
    joined the play after it does not name the change)."""
    by: dict[int, list[Mapping[str, Any]]] = {}
    for a in activities:
        by.setdefault(int(a["id"]), []).append(a)
    out: dict[int, list[tuple[float, str]]] = {}
    for pid, acts in by.items():
        acts = sorted(acts, key=lambda a: a["t_start"])
        cps: list[tuple[float, str]] = []
        # contiguous runs of [t_start, t_end, class, {raw label: duration}]
        runs: list[list[list[Any]]] = []
        for a in acts:
            lab = a["label"]
            if classes is not None:
                if lab not in classes:
                    raise ValueError(f"activity label {lab!r} is not in the class map")
                lab = classes[lab]
            t0, t1 = float(a["t_start"]), float(a["t_end"])
            item = [t0, t1, lab, {str(a["label"]): t1 - t0}]
            if runs and abs(runs[-1][-1][1] - item[0]) < 1e-3:
                runs[-1].append(item)
            else:
                runs.append([item])
        for run in runs:
            segs = _drop_short_edges(
                _dissolve_short(_merge_same(run), min_duration_s, long_transitions),
                edge_duration_s,
            )
            cps.extend(
                (s[0], f"{_dominant(prev[3])}→{_dominant(s[3])}")
                for prev, s in itertools.pairwise(segs)
            )
        out[pid] = cps
    return out


def _dominant(durations: Mapping[str, float]) -> str:
    """The raw label with the longest total duration (ties: alphabetical)."""
    return min(durations, key=lambda k: (-durations[k], k))


def _add_durations(a: Mapping[str, float], b: Mapping[str, float]) -> dict[str, float]:
    out = dict(a)
    for k, v in b.items():
        out[k] = out.get(k, 0.0) + v
    return out


def _dissolve_short(
    segs: list[list[Any]], min_s: float, long_transitions: bool = False
) -> list[list[Any]]:
    """Dissolve every maximal stretch of consecutive *interior* segments shorter than
    ``min_s`` (a transition: walking 2 s to a rest spot, a 2-s serve): it joins the
    segment after it, so the change is dated at the end of the activity before the
    transition; if the activities on both sides have the same class the stretch and
    both sides become one segment (no change). With ``long_transitions`` a stretch
    lasting at least ``min_s`` in total becomes one segment of class ``"transition"``
    instead. Segments are ``[t_start, t_end, class, {raw label: duration}]``."""
    if len(segs) <= 2 or min_s <= 0:
        return segs
    short = [0 < i < len(segs) - 1 and s[1] - s[0] < min_s for i, s in enumerate(segs)]
    out: list[list[Any]] = []
    i = 0
    while i < len(segs):
        if not short[i]:
            out.append(list(segs[i]))
            i += 1
            continue
        j = i
        while short[j]:
            j += 1
        durs: dict[str, float] = {}
        if long_transitions and segs[j - 1][1] - segs[i][0] >= min_s:
            for s in segs[i:j]:
                durs = _add_durations(durs, s[3])
            out.append([segs[i][0], segs[j - 1][1], "transition", durs])
            i = j
            continue
        # segs[i:j] are short, out[-1] is the long segment before, segs[j] the one after:
        # the stretch joins segs[j], so the change is at the end of out[-1]
        for s in segs[i : j + 1]:
            durs = _add_durations(durs, s[3])
        out.append([segs[i][0], segs[j][1], segs[j][2], durs])
        i = j + 1
    return _merge_same(out)


def _drop_short_edges(segs: list[list[Any]], min_s: float) -> list[list[Any]]:
    """Join a first (last) segment shorter than ``min_s`` to the one after (before) it,
    repeatedly, keeping the neighbour's class."""
    out = [list(s) for s in segs]
    while len(out) >= 2 and out[0][1] - out[0][0] < min_s:
        first = out.pop(0)
        out[0] = [first[0], out[0][1], out[0][2], _add_durations(first[3], out[0][3])]
    while len(out) >= 2 and out[-1][1] - out[-1][0] < min_s:
        last = out.pop()
        out[-1] = [out[-1][0], last[1], out[-1][2], _add_durations(out[-1][3], last[3])]
    return out


def _merge_same(segs: list[list[Any]]) -> list[list[Any]]:
    out: list[list[Any]] = []
    for a, b, lab, durs in segs:
        if out and out[-1][2] == lab:
            out[-1][1] = b
            out[-1][3] = _add_durations(out[-1][3], durs)
        else:
            out.append([a, b, lab, dict(durs)])
    return out


# ---------------------------------------------------------------------------- truth input


def _truth_table(dataset: Path, kinds: tuple[str, ...] = ("person",)) -> dict[str, np.ndarray]:
    """Trajectory rows of the classes ``kinds``: t, id, x, y and ``type`` (N,) each."""
    table = read_trajectories(dataset, columns=["t", "id", "type", "x", "y"])
    typ = np.asarray(table.column("type").to_pylist())
    sel = np.isin(typ, kinds)
    out = {k: table.column(k).to_numpy()[sel] for k in ("t", "id", "x", "y")}
    out["type"] = typ[sel]
    return out


def _mover_steps(
    dataset: Path, step_of: Mapping[float, int]
) -> tuple[dict[int, tuple[np.ndarray, np.ndarray]] | None, dict[int, str]]:
    """Per scan step the truth movers (ids, xy (K, 2)) and mover id → class; ``None``
    when the dataset has no movers (:mod:`bench.movers`)."""
    mt = _truth_table(dataset, MOVER_CLASSES)
    if mt["t"].size == 0:
        return None, {}
    steps = np.array([step_of.get(float(k), -1) for k in np.round(mt["t"], 6).tolist()])
    ok = steps >= 0
    xy = np.stack([mt["x"], mt["y"]], axis=1)
    frames, classes = frames_of_movers(steps[ok], mt["id"][ok], mt["type"][ok], xy[ok])
    return frames, classes


def _visibility(dataset: Path) -> tuple[np.ndarray, dict[int, dict[int, int]]]:
    """Scan step times and, per step index, {person id: beams hitting it}."""
    infos = laser_infos(dataset)
    hits: dict[float, dict[int, int]] = {}
    for info in infos:
        for name in info.chunks:
            try:
                z = read_npz(info.root / name, ("t", "hit_id"))
            except VigilError:
                continue  # a lost chunk (listed in run.json): its beams show nobody
            t, h = z["t"], z["hit_id"]
            if h.ndim != 2 or h.shape[0] != t.shape[0]:
                continue
            fin = np.isfinite(t)  # scans with a broken time stamp are lost too
            t, h = t[fin], h[fin]
            si, bi = np.nonzero(h > 0)
            if si.size == 0:
                for tt in t.tolist():
                    hits.setdefault(round(tt, 6), {})
                continue
            key = si.astype(np.int64) * (int(h.max()) + 1) + h[si, bi]
            u, c = np.unique(key, return_counts=True)
            s_of, id_of = np.divmod(u, int(h.max()) + 1)
            for tt in t.tolist():
                hits.setdefault(round(tt, 6), {})
            for s, pid, n in zip(s_of.tolist(), id_of.tolist(), c.tolist(), strict=True):
                d = hits[round(float(t[s]), 6)]
                d[pid] = d.get(pid, 0) + n
    times = np.array(sorted(hits))
    return times, {i: hits[round(float(tt), 6)] for i, tt in enumerate(times)}


def _dist(max_d: float):
    def f(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1))
        d[d > max_d] = np.nan
        return d

    return f


def scan_time_span(dataset: str | Path) -> tuple[float, float] | None:
    """First and last scan time of a dataset's lasers (s, from ``meta.json``) widened by
    half a scan period; None without lasers or chunk times."""
    t0, t1, half = math.inf, -math.inf, 0.0
    for info in laser_infos(dataset):
        half = max(half, 0.5 / info.rate_hz)
        for c in info.chunk_info:
            if c.t_first is not None and c.t_last is not None:
                t0, t1 = min(t0, c.t_first), max(t1, c.t_last)
    return (t0 - half, t1 + half) if t0 <= t1 else None


def _tracking(run: Path, dataset: Path) -> tuple[dict[str, Any], dict[int, int], dict]:
    """Tracking metrics, track → person map, and per-person covered spans of a run."""
    table = read_table(run / paths.TRACKS_GROUND, "tracks_ground")
    h_xy = np.stack([table.column("x").to_numpy(), table.column("y").to_numpy()], axis=1)
    return laser_tracking(
        dataset, table.column("t").to_numpy(), table.column("id").to_numpy(), h_xy
    )


def laser_tracking(
    dataset: Path, t: np.ndarray, ids: np.ndarray, xy: np.ndarray, snap: bool = False
) -> tuple[dict[str, Any], dict[int, int], dict]:
    """Tracking metrics of laser tracks (``t`` (N,) s, ``ids`` (N,), ``xy`` (N, 2) m) against
    the dataset's truth, the track → person map and per-person covered spans.

    ``snap``: move every time to the nearest scan time (external tracks); otherwise a row
    counts only at a scan time equal to its own to 1e-6 s (vigil's own runs).
    """
    times, vis = _visibility(dataset)
    t = np.asarray(t, dtype=float)
    if snap and times.size > 1 and t.size:
        k = np.clip(np.searchsorted(times, t), 1, times.size - 1)
        t = times[np.where(np.abs(times[k - 1] - t) <= np.abs(times[k] - t), k - 1, k)]
    elif snap and times.size == 1:
        t = np.full(t.shape, times[0])
    tt = _truth_table(dataset)
    step_of = {float(k): i for i, k in enumerate(times.tolist())}
    truth, ignored = _truth_steps(tt, step_of, vis)
    h_t = np.round(t, 6)
    h_id = np.asarray(ids).astype(np.int64)
    h_xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    h_step = np.array([step_of.get(float(k), -1) for k in h_t.tolist()], dtype=np.int64)
    hyp: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    if h_step.size:
        order = np.argsort(h_step, kind="stable")
        hs = h_step[order]
        for seg in np.split(order, np.flatnonzero(np.diff(hs)) + 1):
            hyp[int(h_step[seg[0]])] = (h_id[seg], h_xy[seg])
    dist = _dist(TRACK_RADIUS_M)
    movers, mover_class = _mover_steps(dataset, step_of)
    metrics = tracking_metrics(truth, hyp, range(times.size), dist, ignored, movers, mover_class)
    metrics["threshold_m"] = TRACK_RADIUS_M
    metrics["min_visible_beams"] = MIN_VISIBLE_BEAMS
    starts = _visit_starts(tt["t"], tt["id"])
    if starts:
        # people who leave and come back keep their truth id; a tracker without
        # re-identification cannot, so the same metrics with one identity per visit too
        def per_visit(d: dict[int, tuple[np.ndarray, np.ndarray]]) -> dict:
            out = {}
            for s_, (ids, xy) in d.items():
                t_s = float(times[s_])
                v = [int(np.searchsorted(starts[i], t_s, side="right")) if i in starts else 0
                     for i in ids.tolist()]  # fmt: skip
                out[s_] = (ids + (np.asarray(v, dtype=np.int64) << 20), xy)
            return out

        pv = tracking_metrics(
            per_visit(truth), hyp, range(times.size), dist, per_visit(ignored), movers, mover_class
        )
        metrics["per_visit"] = {k: pv[k] for k in ("MOTA", "IDF1", "IDSW", "GT") if k in pv}
    mapping, spans = _track_persons(truth, ignored, hyp, h_t, h_id, dist)
    metrics["n_tracks_mapped_to_persons"] = len(mapping)
    return metrics, mapping, spans


def _truth_steps(
    tt: Mapping[str, np.ndarray], step_of: Mapping[float, int], vis: Mapping[int, dict]
) -> tuple[dict[int, tuple], dict[int, tuple]]:
    """Per scan step, the truth persons seen by ≥ MIN_VISIBLE_BEAMS beams and the others
    (don't-care): ``{step: (ids, xy (N, 2))}`` each."""
    truth: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    ignored: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    t_key = np.round(tt["t"], 6)
    steps = np.array([step_of.get(float(k), -1) for k in t_key.tolist()])
    ok = steps >= 0
    order = np.argsort(steps[ok], kind="stable")
    s_ok = steps[ok][order]
    ids_ok = tt["id"][ok][order]
    xy_ok = np.stack([tt["x"][ok][order], tt["y"][ok][order]], axis=1)
    cuts = np.flatnonzero(np.diff(s_ok)) + 1
    for seg in np.split(np.arange(s_ok.size), cuts):
        if seg.size == 0:
            continue
        s = int(s_ok[seg[0]])
        seen = vis.get(s, {})
        v = np.array([seen.get(int(i), 0) >= MIN_VISIBLE_BEAMS for i in ids_ok[seg]])
        truth[s] = (ids_ok[seg][v], xy_ok[seg][v])
        ignored[s] = (ids_ok[seg][~v], xy_ok[seg][~v])
    return truth, ignored


def _track_persons(
    truth: Mapping[int, tuple],
    ignored: Mapping[int, tuple],
    hyp: Mapping[int, tuple],
    h_t: np.ndarray,
    h_id: np.ndarray,
    dist: Any,
) -> tuple[dict[int, int], dict[int, list[tuple[float, float]]]]:
    """Track → person by per-step Hungarian co-occurrence (all present persons; a track
    maps when at least half its rows match that person) and per-person covered spans."""
    co: dict[tuple[int, int], int] = {}
    for s, (hid, hxy) in hyp.items():
        a_ids = np.concatenate([truth.get(s, (np.zeros(0),))[0], ignored.get(s, (np.zeros(0),))[0]])
        a_xy = np.concatenate(
            [truth.get(s, (None, np.zeros((0, 2))))[1], ignored.get(s, (None, np.zeros((0, 2))))[1]]
        )
        if a_ids.size == 0:
            continue
        d = dist(a_xy, hxy)
        cost = np.where(np.isnan(d), 1e6, d)
        r, c = linear_sum_assignment(cost)
        for i, j in zip(r.tolist(), c.tolist(), strict=True):
            if cost[i, j] < 1e6:
                key = (int(hid[j]), int(a_ids[i]))
                co[key] = co.get(key, 0) + 1
    best: dict[int, tuple[int, int]] = {}
    for (tid, pid), n in co.items():
        if n > best.get(tid, (-1, 0))[1]:
            best[tid] = (pid, n)
    track_rows = {int(i): int(n) for i, n in zip(*np.unique(h_id, return_counts=True), strict=True)}
    mapping = {tid: pid for tid, (pid, n) in best.items() if n >= 0.5 * track_rows.get(tid, 1)}
    spans: dict[int, list[tuple[float, float]]] = {}
    for tid in np.unique(h_id).tolist():
        if tid in mapping:
            m = h_id == tid
            spans.setdefault(mapping[tid], []).append((float(h_t[m].min()), float(h_t[m].max())))
    return mapping, spans


def _visit_starts(t: np.ndarray, ids: np.ndarray, gap_s: float = 2.0) -> dict[int, np.ndarray]:
    """Start times of the 2nd, 3rd, … visits of every truth id that leaves and comes
    back (rows more than ``gap_s`` apart); empty when nobody does."""
    o = np.lexsort((t, ids))
    ts, is_ = t[o], ids[o]
    new = (np.diff(ts) > gap_s) & (is_[1:] == is_[:-1])
    out: dict[int, list[float]] = {}
    for i, t0 in zip(is_[1:][new].tolist(), ts[1:][new].tolist(), strict=True):
        out.setdefault(int(i), []).append(float(t0))
    return {i: np.asarray(v) for i, v in out.items()}


# ---------------------------------------------------------------------------- activity


def _inside(t: float, spans: Sequence[tuple[float, float]]) -> bool:
    return any(a <= t <= b for a, b in spans)


def _segmentation(
    act: Mapping[str, Any],
    mapping: Mapping[int, int],
    spans: Mapping[int, list[tuple[float, float]]],
    truth_cps: Mapping[int, list[tuple[float, str]]],
    window: Mapping[int, list[tuple[float, float]]] | None,
    exclude: frozenset[int] = frozenset(),
    activities: Mapping[int, list[tuple[float, float, str]]] | None = None,
) -> dict[str, Any]:
    """Change-point scores; ``truth_cps`` are typed (:func:`truth_change_types`),
    ``window`` restricts to persons and time spans, ``exclude`` leaves persons out (their
    tracks' change points too). With ``activities`` (per person ``(t_start, t_end, raw
    label)``) the result has ``by_type`` (:func:`_by_type`)."""
    pred: dict[int, list[float]] = {}
    unmapped_fp = 0
    for tid, info in act.get("tracks", {}).items():
        cps = [float(c) for c in info.get("change_times", [])]
        pid = mapping.get(int(tid))
        if pid is None:
            if window is None:
                unmapped_fp += len(cps)
            continue
        pred.setdefault(pid, []).extend(cps)
    everyone = (set(truth_cps) | set(pred)) - exclude
    persons = sorted(everyone) if window is None else sorted(window)
    per: dict[str, Any] = {}
    tot = [0, 0, 0]
    uncovered = 0
    hits: list[tuple[str, bool]] = []
    false_at: list[tuple[int, float]] = []
    for pid in persons:
        cov = spans.get(pid, [])
        tc = [c for c in truth_cps.get(pid, []) if _inside(c[0], cov)]
        uncovered += len(truth_cps.get(pid, [])) - len(tc)
        pc = sorted(pred.get(pid, []))
        if window is not None:
            w = window[pid]
            tc = [c for c in tc if _inside(c[0], w)]
            pc = [c for c in pc if _inside(c, w)]
        pairs = match_pairs([c[0] for c in tc], pc)
        tp, fp, fn = len(pairs), len(pc) - len(pairs), len(tc) - len(pairs)
        hit_t = {i for i, _ in pairs}
        hit_p = {j for _, j in pairs}
        hits += [(kind, i in hit_t) for i, (_, kind) in enumerate(tc)]
        false_at += [(pid, c) for j, c in enumerate(pc) if j not in hit_p]
        if tc or pc:
            per[str(pid)] = prf(tp, fp, fn)
        tot[0] += tp
        tot[1] += fp
        tot[2] += fn
    tot[1] += unmapped_fp
    out = prf(*tot)
    out.update(
        tolerance_s=BOUNDARY_TOLERANCE_S,
        unmapped_track_FP=unmapped_fp,
        uncovered_truth=uncovered,
        per_person=per,
    )
    if activities is not None:
        out["by_type"] = _by_type(hits, false_at, activities, unmapped_fp)
    return out


def _by_type(
    hits: Sequence[tuple[str, bool]],
    false_at: Sequence[tuple[int, float]],
    activities: Mapping[int, list[tuple[float, float, str]]],
    unmapped_fp: int,
) -> dict[str, Any]:
    """Per activity type: ``boundaries`` — per change type (``"play→fetch"``) the truth
    count, hits and misses; ``false_boundaries`` — unmatched predicted changes by the raw
    truth activity of the person at that time (``"play"``; ``"wait (<5 s)"`` when that
    activity is shorter than the minimum segment: a pause such as the serve;
    ``"no activity"`` between activities; ``"unmapped track"``)."""
    bounds: dict[str, dict[str, int]] = {}
    for kind, hit in hits:
        b = bounds.setdefault(kind, {"truth": 0, "hit": 0, "missed": 0})
        b["truth"] += 1
        b["hit" if hit else "missed"] += 1
    false: dict[str, int] = {}
    for pid, t in false_at:
        lab = "no activity"
        for a0, a1, raw in activities.get(pid, []):
            if a0 <= t < a1:
                lab = raw if a1 - a0 >= MIN_ACTIVITY_S else f"{raw} (<{MIN_ACTIVITY_S:g} s)"
                break
        false[lab] = false.get(lab, 0) + 1
    if unmapped_fp:
        false["unmapped track"] = unmapped_fp
    return {
        "boundaries": dict(sorted(bounds.items(), key=lambda kv: (-kv[1]["truth"], kv[0]))),
        "false_boundaries": dict(sorted(false.items(), key=lambda kv: (-kv[1], kv[0]))),
    }


def _overlaps(a: Sequence[Sequence[float]], b: Sequence[Sequence[float]]) -> bool:
    return any(x0 < y1 and y0 < x1 for x0, x1 in a for y0, y1 in b)


def _interactions(
    act: Mapping[str, Any], mapping: Mapping[int, int], truth: Sequence[Mapping[str, Any]]
) -> dict[str, Any]:
    inter = act.get("interactions") or {}
    ranked = inter.get("ranked_pairs", [])
    truth_pairs = {}
    for e in truth:
        truth_pairs.setdefault(tuple(sorted(e["ids"])), []).append(e)
    pp = [e for e in truth if e.get("kind") == "pingpong"]
    pingpong = tuple(sorted(pp[0]["ids"])) if pp else None
    found: set[int] = set()
    correct = 0
    detected = []
    for p in ranked:
        a, b = (mapping.get(int(i)) for i in p["ids"])
        person_pair = tuple(sorted((a, b))) if a is not None and b is not None else None
        ok = False
        if person_pair is not None and a != b:
            for k, e in enumerate(truth):
                if tuple(sorted(e["ids"])) == person_pair and _overlaps(
                    p["intervals"], e["intervals"]
                ):
                    ok = True
                    found.add(k)
        correct += ok
        detected.append(
            {
                "tracks": p["ids"],
                "persons": list(person_pair) if person_pair else None,
                "score_bits": p["score_bits"],
                "correct": ok,
            }
        )
    top = detected[0]["persons"] if detected else None
    return {
        "n_detected_pairs": len(ranked),
        "n_truth": len(truth),
        "precision": correct / len(ranked) if ranked else None,
        "recall": len(found) / len(truth) if truth else None,
        "truth_pingpong_pair": list(pingpong) if pingpong else None,
        "top_pair": top,
        "top_pair_is_pingpong": (
            bool(top is not None and pingpong is not None and tuple(top) == pingpong)
            if pingpong
            else None
        ),
        "stationary_candidates": inter.get("n_stationary_candidates"),
        "stationary_false_positive_pairs": len(inter.get("stationary_false_positive_pairs", [])),
        "detected": detected[:20],
    }


def _anomaly(act: Mapping[str, Any], truth: Sequence[Mapping[str, Any]], hours: float) -> dict:
    an = act.get("anomaly") or {}
    flagged = an.get("flagged", [])
    tw = [(float(a["t_start"]), float(a["t_end"])) for a in truth]
    hits = sum(1 for a in tw if any(f["t_start"] < a[1] and a[0] < f["t_end"] for f in flagged))
    false = [f for f in flagged if not any(f["t_start"] < b and a < f["t_end"] for a, b in tw)]
    out = {
        "model": an.get("model"),
        "threshold": an.get("threshold"),
        "n_windows": len(an.get("windows", [])),
        "n_flagged": len(flagged),
        "truth_windows": len(tw),
        "hits": hits,
        "false_flags": len(false),
        "false_flags_per_hour": len(false) / hours if hours > 0 else None,
        "flagged_t_start": [f["t_start"] for f in flagged],
        "session_hours": hours,
    }
    if "poisson_segments_flagged_t_start" in an:  # the paper's plain Poisson model
        w = float(an.get("window_s", 300.0))
        ps = [(float(t0), float(t0) + w) for t0 in an["poisson_segments_flagged_t_start"]]
        p_false = [f for f in ps if not any(f[0] < b and a < f[1] for a, b in tw)]
        out["paper_poisson"] = {
            "hits": sum(1 for a in tw if any(f[0] < a[1] and a[0] < f[1] for f in ps)),
            "false_flags": len(p_false),
            "false_flags_per_hour": len(p_false) / hours if hours > 0 else None,
            "flagged_t_start": [f[0] for f in ps],
        }
    return out


def _activity_blocks(
    act: Mapping[str, Any],
    mapping: Mapping[int, int],
    spans: Mapping[int, list[tuple[float, float]]],
    dataset: Path,
    hours: float,
) -> dict[str, Any]:
    acts = _read_json(dataset / paths.ACTIVITIES).get("activities", [])
    inter_truth = _read_json(dataset / paths.INTERACTIONS).get("interactions", [])
    anom_path = dataset / paths.ANOMALIES
    anomalies = _read_json(anom_path).get("anomalies", []) if anom_path.is_file() else []
    cps = truth_change_types(
        acts,
        classes=MOTION_CLASSES,
        min_duration_s=MIN_ACTIVITY_S,
        edge_duration_s=MIN_EDGE_ACTIVITY_S,
        long_transitions=True,
    )
    previous = truth_change_types(acts, classes=MOTION_CLASSES, min_duration_s=MIN_ACTIVITY_S)
    raw = truth_change_types(acts)
    by_person: dict[int, list[tuple[float, float, str]]] = {}
    for a in acts:
        by_person.setdefault(int(a["id"]), []).append(
            (float(a["t_start"]), float(a["t_end"]), str(a["label"]))
        )
    pp = [e for e in inter_truth if e.get("kind") == "pingpong"]
    seg: dict[str, Any] = {
        "truth": (
            f"motion-class changes; stretches of interior activities < {MIN_ACTIVITY_S:g} s "
            "are transitions, dated at the end of the activity before them, unless they "
            f"last {MIN_ACTIVITY_S:g} s together (then a segment of their own); a first or "
            f"last activity < {MIN_EDGE_ACTIVITY_S:g} s joins its neighbour"
        ),
        "session": _segmentation(act, mapping, spans, cps, None, activities=by_person),
        "session_previous_truth_rule": _segmentation(act, mapping, spans, previous, None),
        "session_raw_labels": _segmentation(act, mapping, spans, raw, None),
    }
    if pp:
        window = {int(i): [tuple(iv) for iv in pp[0]["intervals"]] for i in pp[0]["ids"]}
        players = frozenset(int(i) for i in pp[0]["ids"])
        seg["pingpong"] = _segmentation(act, mapping, spans, cps, window, activities=by_person)
        seg["pingpong_raw_labels"] = _segmentation(act, mapping, spans, raw, window)
        seg["non_players"] = _segmentation(act, mapping, spans, cps, None, players)
    out: dict[str, Any] = {"segmentation": seg}
    out["interactions"] = _interactions(act, mapping, inter_truth)
    out["anomaly"] = _anomaly(act, anomalies, hours)
    out["prediction"] = act.get("prediction")
    return out


def _registration(reg: Mapping[str, Any]) -> dict[str, Any]:
    """The ``registration`` block: per laser the error of its pose relative to the anchor
    laser (estimated from the scans alone vs the stored poses; gauge-invariant), whether
    the estimate is confident, and which poses tracking used (with the fallback reason)."""
    keys = ("name", "anchor", "confident", "translation_error_m", "yaw_error_deg")
    pair_keys = ("pair", "source", "confident", "translation_error_m", "yaw_error_deg")
    return {
        "max_translation_error_m": reg.get("max_translation_error_m"),
        "max_yaw_error_deg": reg.get("max_yaw_error_deg"),
        "lasers": [{k: la.get(k) for k in keys} for la in reg.get("lasers", [])],
        "pairs": [
            {k: p.get(k) for k in pair_keys}
            | {"people_support": p.get("people", {}).get("support")}
            for p in reg.get("pairs", [])
        ],
        "confident": reg.get("confident"),
        "seconds_of_scans": reg.get("seconds_of_scans"),
        "used_for_tracking": reg.get("used_for_tracking"),
        "fallback": reg.get("fallback"),
    }


def _add_co_moving(
    out: dict[str, Any],
    act: Mapping[str, Any],
    mapping: Mapping[int, int],
    dataset: Path,
    tracks_file: Path | None,
) -> None:
    """Put the co-moving score (:mod:`bench.score_co_moving`) at
    ``out["interactions"]["co_moving"]``; ``tracks_file``: the run's tracks (detections
    mapped to persons per interval), ``None`` for truth input (ids are persons)."""
    block = (act.get("interactions") or {}).get("co_moving")
    if block is None or "interactions" not in out:
        return
    truth = truth_tracks(dataset)
    inter = _read_json(dataset / paths.INTERACTIONS).get("interactions", [])
    tracks = read_tracks(tracks_file) if tracks_file is not None else None
    out["interactions"]["co_moving"] = co_moving_scores(
        block, mapping, inter, truth, opposite_passings(truth), tracks
    )


def score_laser_run(run_dir: str | Path) -> dict[str, Any]:
    """The ``laser`` block of ``scores.json`` for a laser run directory (see module doc).

    Raises:
        VigilError: not a laser run, dataset or outputs missing.
    """
    run = Path(run_dir)
    doc = read_run(run)
    if doc.get("pipeline") != "laser":
        raise VigilError("not a laser run (run.json pipeline != 'laser')", file=run / paths.RUN)
    dataset = Path(doc.get("dataset", ""))
    if not (dataset / paths.MANIFEST).is_file():
        raise VigilError("dataset of the run not found", file=dataset)
    if not (run / paths.TRACKS_GROUND).is_file():
        raise VigilError("missing tracks", file=run / paths.TRACKS_GROUND)
    tracking, mapping, spans = _tracking(run, dataset)
    span = doc.get("t_span") or [0.0, 0.0]
    hours = (span[1] - span[0]) / 3600.0
    out: dict[str, Any] = {"tracking": tracking}
    act_path = run / paths.ACTIVITY
    if act_path.is_file():
        act = _read_json(act_path)
        if "tracks" in act:
            out.update(_activity_blocks(act["tracks"], mapping, spans, dataset, hours))
            _add_co_moving(out, act["tracks"], mapping, dataset, run / paths.TRACKS_GROUND)
        if "truth" in act:
            ids = {int(k) for k in act["truth"].get("tracks", {})}
            t_map = {i: i for i in ids}
            t_spans = {
                i: [tuple(iv) for iv in v.get("visits", [[v["t_start"], v["t_end"]]])]
                for i, v in ((int(k), v) for k, v in act["truth"]["tracks"].items())
            }
            out["upper_bound"] = _activity_blocks(act["truth"], t_map, t_spans, dataset, hours)
            _add_co_moving(out["upper_bound"], act["truth"], t_map, dataset, None)
    reg_path = run / paths.REGISTRATION
    if reg_path.is_file():
        out["registration"] = _registration(_read_json(reg_path))
    timing_path = run / paths.TIMING
    if timing_path.is_file():
        out["timing"] = _read_json(timing_path)
    return _clean(out)


def _clean(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if isinstance(v, float | np.floating):
        return float(v) if math.isfinite(float(v)) else None
    if isinstance(v, np.integer):
        return int(v)
    return v
