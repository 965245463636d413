"""Score co-moving interactions (following / walking side by side) against the truth.

``interactions.co_moving`` of ``activity.json`` (:func:`pipeline.activity.interactions.
detect_co_moving`) lists ``{ids: [leader, follower], kind, t_start, t_end}`` per track
pair; ``truth/interactions.json`` lists ``{ids, kind, intervals}``.

Matching rule: a detection maps to the person pair of its two tracks *during the
detection*: each track is the truth person closest to it over ``[t_start, t_end]``
(median distance on a 0.5-s grid ≤ :data:`PERSON_RADIUS_M`, present most of that time;
:func:`interval_persons`) —
a track whose identity switched between two people is the person it was at that time.
(``majority_mapping`` repeats recall / precision with the whole-track map of the other
activity blocks: the person a track is matched to most often.) A detection with an
unmapped track, or whose two tracks are one person, matches nothing. It *matches* a
truth interaction of kind ``following`` or
``walking_together`` of the same unordered person pair whose interval overlaps
``[t_start, t_end]`` (intersection > 0 s). Several detections may match one truth
interaction (a person split over two tracks). Recall of a kind = truth interactions of
that kind matched by at least one detection (of any kind) / truth interactions of that
kind; precision = matching detections / detections, also per detected kind;
``kind_agrees`` counts matching detections whose kind equals the truth's.

People walking in opposite directions: from the truth trajectories, every *passing* —
two persons within :data:`PASS_RADIUS_M` of each other while both move
(≥ :data:`PASS_MIN_SPEED`) with velocity cosine ≤ :data:`PASS_MAX_COS` — is listed, and
``opposite_found`` counts the passings overlapped by a detection of the same person pair
(the goal is 0).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = [
    "CO_MOVING_KINDS",
    "PASS_MAX_COS",
    "PASS_MIN_SPEED",
    "PASS_RADIUS_M",
    "PERSON_RADIUS_M",
    "co_moving_scores",
    "interval_persons",
    "opposite_passings",
    "score_co_moving",
]

CO_MOVING_KINDS = ("following", "walking_together")
PASS_RADIUS_M = 1.5
PERSON_RADIUS_M = 0.5
PASS_MIN_SPEED = 0.3
PASS_MAX_COS = -0.5
_STEP_S = 0.5


def _overlap(a0: float, a1: float, b0: float, b1: float) -> float:
    return min(a1, b1) - max(a0, b0)


def opposite_passings(
    tracks: Mapping[int, tuple[np.ndarray, np.ndarray]],
) -> list[tuple[int, int, float, float]]:
    """Opposite-direction passings among truth trajectories ``{id: (t (N,), xy (N, 2))}``:
    ``(id_a, id_b, t_start, t_end)`` (s), one per run of 0.5-s grid times at which the
    two are within :data:`PASS_RADIUS_M`, both move and their velocities (2-s central
    differences) have cosine ≤ :data:`PASS_MAX_COS`."""
    grids: dict[int, tuple[int, np.ndarray, np.ndarray]] = {}
    for pid, (t, xy) in tracks.items():
        t = np.asarray(t, float)
        if t.size < 2:
            continue
        k0, k1 = int(np.ceil(t[0] / _STEP_S)), int(np.floor(t[-1] / _STEP_S)) + 1
        if k1 - k0 < 5:
            continue
        tg = np.arange(k0, k1) * _STEP_S
        g = np.stack([np.interp(tg, t, xy[:, 0]), np.interp(tg, t, xy[:, 1])], axis=1)
        j = np.clip(np.searchsorted(t, tg), 1, t.size - 1)
        g[(t[j] - t[j - 1]) > 5.0] = np.nan  # not across a visit gap
        v = np.full_like(g, np.nan)
        v[2:-2] = (g[4:] - g[:-4]) / (4 * _STEP_S)
        grids[int(pid)] = (k0, g, v)
    out = []
    order = sorted(grids, key=lambda i: (grids[i][0], i))
    for x, a in enumerate(order):
        for b in order[x + 1 :]:
            ka, ga, va = grids[a]
            kb, gb, vb = grids[b]
            if kb >= ka + ga.shape[0]:
                break
            lo, hi = max(ka, kb), min(ka + ga.shape[0], kb + gb.shape[0])
            if hi - lo < 1:
                continue
            pa, pb = ga[lo - ka : hi - ka], gb[lo - kb : hi - kb]
            ua, ub = va[lo - ka : hi - ka], vb[lo - kb : hi - kb]
            with np.errstate(invalid="ignore"):
                d = np.hypot(*(pa - pb).T)
                sa, sb = np.hypot(*ua.T), np.hypot(*ub.T)
                cos = np.einsum("ij,ij->i", ua, ub) / (sa * sb)
                hit = (
                    (d <= PASS_RADIUS_M)
                    & (np.fmin(sa, sb) >= PASS_MIN_SPEED)
                    & (cos <= PASS_MAX_COS)
                )
            idx = np.flatnonzero(hit)
            if idx.size == 0:
                continue
            brk = np.flatnonzero(np.diff(idx) > 1)
            for s, e in zip(
                np.concatenate([[idx[0]], idx[brk + 1]]),
                np.concatenate([idx[brk], [idx[-1]]]),
                strict=True,
            ):
                out.append((a, b, float((lo + s) * _STEP_S), float((lo + e) * _STEP_S)))
    return out


def _on_grid(t: np.ndarray, xy: np.ndarray, tg: np.ndarray) -> np.ndarray:
    """Positions at times ``tg`` (linear), NaN outside the track or across gaps > 5 s."""
    t = np.asarray(t, float)
    out = np.full((tg.size, 2), np.nan)
    if t.size < 2:
        return out
    ok = (tg >= t[0]) & (tg <= t[-1])
    j = np.clip(np.searchsorted(t, tg), 1, t.size - 1)
    ok &= (t[j] - t[j - 1]) <= 5.0
    out[ok, 0] = np.interp(tg[ok], t, xy[:, 0])
    out[ok, 1] = np.interp(tg[ok], t, xy[:, 1])
    return out


def interval_persons(
    dets: Sequence[Mapping[str, Any]],
    tracks: Mapping[int, tuple[np.ndarray, np.ndarray]],
    truth: Mapping[int, tuple[np.ndarray, np.ndarray]],
) -> list[tuple[int | None, int | None]]:
    """Per detection, the truth persons its two tracks were during ``[t_start, t_end]``:
    the person with the smallest median distance to the track on a 0.5-s grid, if
    ≤ :data:`PERSON_RADIUS_M`, among the persons present at more than half of the
    track's grid times there (else ``None``). ``tracks``/``truth``: ``{id: (t, xy)}``."""
    spans = {pid: (float(t[0]), float(t[-1])) for pid, (t, _) in truth.items() if len(t)}
    out = []
    for d in dets:
        t0, t1 = float(d["t_start"]), float(d["t_end"])
        tg = np.arange(t0, t1 + 1e-9, _STEP_S)
        alive = [p for p, (a, b) in spans.items() if a <= t1 and t0 <= b]
        pair = []
        for tid in d["ids"]:
            if int(tid) not in tracks:
                pair.append(None)
                continue
            q = _on_grid(*tracks[int(tid)], tg)
            n_q = int(np.isfinite(q[:, 0]).sum())
            best, best_d = None, PERSON_RADIUS_M
            for pid in alive:
                dd = np.hypot(*(q - _on_grid(*truth[pid], tg)).T)
                if 2 * int(np.isfinite(dd).sum()) > n_q:  # present most of the time
                    m = float(np.nanmedian(dd))
                    if m <= best_d:
                        best, best_d = pid, m
            pair.append(best)
        out.append((pair[0], pair[1]))
    return out


def score_co_moving(
    block: Mapping[str, Any] | None,
    mapping: Mapping[int, int],
    truth: Sequence[Mapping[str, Any]],
    passings: Sequence[tuple[int, int, float, float]] = (),
    persons: Sequence[tuple[int | None, int | None]] | None = None,
) -> dict[str, Any] | None:
    """Recall per truth kind, precision per detected kind, opposite-direction passings
    found (see module doc). ``block`` is ``activity.json["…"]["interactions"]
    ["co_moving"]``; ``None`` when the run has none. ``persons``: per detection its two
    persons (:func:`interval_persons`); default from ``mapping`` (track → person)."""
    if block is None:
        return None
    dets = block.get("interactions", [])
    persons_given = persons is not None
    if persons is None:
        persons = [tuple(mapping.get(int(i)) for i in d["ids"]) for d in dets]
    want = [(k, e) for k, e in enumerate(truth) if e.get("kind") in CO_MOVING_KINDS]
    by_pair: dict[tuple[int, int], list[tuple[int, Mapping[str, Any]]]] = {}
    for k, e in want:
        a, b = sorted(int(i) for i in e["ids"])
        by_pair.setdefault((a, b), []).append((k, e))
    found: set[int] = set()
    per_det = {kind: [0, 0, 0] for kind in CO_MOVING_KINDS}  # n, correct, kind agrees
    pair_of = []
    for d, (pa, pb) in zip(dets, persons, strict=True):
        pair = tuple(sorted((pa, pb))) if pa is not None and pb is not None and pa != pb else None
        pair_of.append(pair)
        hit, agrees = False, False
        for k, e in by_pair.get(pair, []) if pair else []:
            if any(_overlap(d["t_start"], d["t_end"], x0, x1) > 0 for x0, x1 in e["intervals"]):
                hit = True
                agrees = agrees or e["kind"] == d["kind"]
                found.add(k)
        row = per_det.setdefault(d["kind"], [0, 0, 0])
        row[0] += 1
        row[1] += hit
        row[2] += agrees
    recall = {}
    for kind in CO_MOVING_KINDS:
        ks = [k for k, e in want if e["kind"] == kind]
        n_found = sum(k in found for k in ks)
        recall[kind] = {
            "truth": len(ks),
            "found": n_found,
            "recall": n_found / len(ks) if ks else None,
        }
    n_det = len(dets)
    n_ok = sum(r[1] for r in per_det.values())
    opp_found = 0
    for a, b, t0, t1 in passings:
        if any(
            pair == (a, b) and _overlap(d["t_start"], d["t_end"], t0, t1) > 0
            for d, pair in zip(dets, pair_of, strict=True)
        ):
            opp_found += 1
    n_truth = len(want)
    return {
        "matching": "same person pair (each track: the truth person nearest it during the "
        "detection), time overlap > 0 s (many detections may match one)"
        if persons_given
        else "same person pair (whole-track map), time overlap > 0 s",
        "n_truth": n_truth,
        "n_detected": n_det,
        "recall": len(found) / n_truth if n_truth else None,
        "precision": n_ok / n_det if n_det else None,
        "by_truth_kind": recall,
        "by_detected_kind": {
            kind: {
                "detected": r[0],
                "correct": r[1],
                "kind_agrees": r[2],
                "precision": r[1] / r[0] if r[0] else None,
            }
            for kind, r in per_det.items()
        },
        "opposite_passings": len(passings),
        "opposite_found": opp_found,
        "missed": [
            {"ids": e["ids"], "kind": e["kind"], "intervals": e["intervals"]}
            for k, e in want
            if k not in found
        ][:30],
    }


def co_moving_scores(
    block: Mapping[str, Any] | None,
    mapping: Mapping[int, int],
    interactions: Sequence[Mapping[str, Any]],
    truth: Mapping[int, tuple[np.ndarray, np.ndarray]],
    passings: Sequence[tuple[int, int, float, float]],
    tracks: Mapping[int, tuple[np.ndarray, np.ndarray]] | None = None,
) -> dict[str, Any] | None:
    """The ``co_moving`` score block: with pipeline ``tracks``, detections are mapped to
    persons per interval (:func:`interval_persons`) and the whole-track ``mapping``
    result is added as ``majority_mapping``; without (truth input) ``mapping`` is used."""
    if block is None:
        return None
    if tracks is None:
        return score_co_moving(block, mapping, interactions, passings)
    persons = interval_persons(block.get("interactions", []), tracks, truth)
    out = score_co_moving(block, mapping, interactions, passings, persons)
    maj = score_co_moving(block, mapping, interactions, passings)
    if out is not None and maj is not None:
        out["majority_mapping"] = {k: maj[k] for k in ("recall", "precision", "by_truth_kind")}
    return out
