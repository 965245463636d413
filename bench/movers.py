"""Hypotheses on non-person movers: the ``tracks_on_movers`` count of every tracking block.

Person tracking is scored against persons only. A truth mover (a cyclist, a trolley or
pushchair: classes :data:`scenarios.movers.MOVER_CLASSES`) is a *distractor*: per frame
one optimal one-to-one assignment of the hypotheses against the truth persons and the
movers together (MOTChallenge's rule for distractor classes: a hypothesis that fits a
person better keeps its person), and the hypotheses assigned to a mover are removed
before the person metrics — not false positives, but counted here per class. That count
is what failure mode h ("bicycles taken for people") does to a person tracker.

``tracks_on_movers`` per class: ``tracks`` distinct hypothesis ids assigned to a mover
of the class in at least one frame, ``matches`` the (frame, hypothesis) assignments,
``objects`` the movers of the class present in the evaluated frames and
``objects_tracked`` those with at least one hypothesis assigned.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from bench.box_iou import box_iou
from scenarios.movers import MOVER_CLASSES

FrameData = Mapping[int, tuple[np.ndarray, np.ndarray]]
#: one assignment: (frame, hypothesis id, mover id)
Match = tuple[int, int, int]


def assign_to_movers(
    truth: np.ndarray,
    movers: np.ndarray,
    hyp: np.ndarray,
    dist: Callable[[np.ndarray, np.ndarray], np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Joint assignment of hypotheses to persons and movers in one frame.

    Args:
        truth: (N, D) person values; movers: (K, D) mover values; hyp: (M, D).
        dist: (A, D), (M, D) → (A, M) distances, NaN = cannot match.

    Returns:
        ``keep`` bool (M,): hypotheses not assigned to a mover, and ``mover_of`` int (M,):
        the mover row each hypothesis is assigned to (−1: none).
    """
    m = len(hyp)
    keep = np.ones(m, dtype=bool)
    mover_of = np.full(m, -1, dtype=np.int64)
    if len(movers) == 0 or m == 0:
        return keep, mover_of
    objs = np.concatenate([np.asarray(truth, float).reshape(-1, hyp.shape[1]), movers])
    d = dist(objs, hyp)
    cost = np.where(np.isfinite(d), d, 1e6)
    rows, cols = linear_sum_assignment(cost)
    n = len(objs) - len(movers)
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        if cost[r, c] < 1e6 and r >= n:
            keep[c] = False
            mover_of[c] = r - n
    return keep, mover_of


def summarise(
    matches: Iterable[tuple[int, Any, int]],
    present: Mapping[int, str],
    classes: Iterable[str] | None = None,
) -> dict[str, dict[str, int]]:
    """``tracks_on_movers`` per class from the assignments (frame, hypothesis key, mover
    id; the key is any hashable: a camera's hypothesis id, or (camera, id)) and the movers
    present (mover id → class); every class present or given appears, also with zero
    counts."""
    out: dict[str, dict[str, int]] = {}
    names = sorted(set(present.values()) | set(classes or ()))
    tracks: dict[str, set[Any]] = {c: set() for c in names}
    tracked: dict[str, set[int]] = {c: set() for c in names}
    n_match: dict[str, int] = dict.fromkeys(names, 0)
    for _, hid, mid in matches:
        c = present.get(mid, "")
        if c not in tracks:
            continue
        tracks[c].add(hid)
        tracked[c].add(mid)
        n_match[c] += 1
    for c in names:
        out[c] = {
            "tracks": len(tracks[c]),
            "matches": n_match[c],
            "objects": sum(1 for k in present.values() if k == c),
            "objects_tracked": len(tracked[c]),
        }
    return out


def frames_of_movers(
    frame: np.ndarray, ids: np.ndarray, kind: np.ndarray, values: np.ndarray
) -> tuple[dict[int, tuple[np.ndarray, np.ndarray]], dict[int, str]]:
    """Mover rows grouped per frame (``{frame: (ids, values)}``) and id → class, from
    per-row arrays (N,) and values (N, D); rows of other classes are left out."""
    sel = np.isin(np.asarray(kind, dtype=str), MOVER_CLASSES)
    f, i, k, v = frame[sel], ids[sel], np.asarray(kind, dtype=str)[sel], values[sel]
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    if f.size:
        order = np.argsort(f, kind="stable")
        f, i, v = f[order], i[order], v[order]
        cuts = np.flatnonzero(np.diff(f)) + 1
        for seg in np.split(np.arange(f.size), cuts):
            out[int(f[seg[0]])] = (i[seg].astype(np.int64), v[seg])
    classes = {int(a): str(b) for a, b in zip(ids[sel].tolist(), k.tolist(), strict=True)}
    return out, classes


def box_movers_block(
    frame: np.ndarray,
    ids: np.ndarray,
    box: np.ndarray,
    kind: np.ndarray,
    hyp_frame: np.ndarray,
    hyp_id: np.ndarray,
    hyp_box: np.ndarray,
    iou_min: float,
) -> dict[str, Any]:
    """``tracks_on_movers`` of image boxes: per frame the assignment of
    :func:`bench.metrics.box_sequence` (all truth boxes, IoU ≥ ``iou_min``, maximal IoU),
    counting hypotheses assigned to mover boxes. Arrays: truth (N,) / (N, 4) (x, y, w, h
    px) with class ``kind``; hypotheses (M,) / (M, 4)."""
    return summarise(*box_mover_matches(frame, ids, box, kind, hyp_frame, hyp_id, hyp_box, iou_min))


def combine_cameras(
    per_camera: Mapping[str, tuple[list[Match], dict[int, str]]],
) -> dict[str, dict[str, int]]:
    """``tracks_on_movers`` over several cameras from each camera's
    (:func:`box_mover_matches`) assignments: ``tracks`` and ``matches`` add up (each
    camera's tracker has its own hypotheses), while ``objects`` and ``objects_tracked``
    count **distinct** movers (a mover seen, or tracked, by two cameras is one mover)."""
    matches: list[tuple[int, Any, int]] = []
    present: dict[int, str] = {}
    for cam, (m, p) in sorted(per_camera.items()):
        matches += [(f, (cam, h), mid) for f, h, mid in m]
        present.update(p)
    return summarise(matches, present)


def box_mover_matches(
    frame: np.ndarray,
    ids: np.ndarray,
    box: np.ndarray,
    kind: np.ndarray,
    hyp_frame: np.ndarray,
    hyp_id: np.ndarray,
    hyp_box: np.ndarray,
    iou_min: float,
) -> tuple[list[Match], dict[int, str]]:
    """The assignments of :func:`box_movers_block` (frame, hypothesis id, mover id) and the
    movers present (id → class), before they are counted."""
    _, present = frames_of_movers(frame, ids, kind, box)
    matches: list[Match] = []
    if present:
        is_mover = np.isin(np.asarray(kind, dtype=str), MOVER_CLASSES)
        # rows sorted by frame once; each frame's rows are then one slice (a mask over
        # every row per frame was O(frames × rows))
        go = np.argsort(frame, kind="stable")
        ho = np.argsort(hyp_frame, kind="stable")
        gf, hf = np.asarray(frame)[go], np.asarray(hyp_frame)[ho]
        for f in np.unique(frame[is_mover]).tolist():
            h = ho[np.searchsorted(hf, f, "left") : np.searchsorted(hf, f, "right")]
            if not h.size:
                continue
            g = go[np.searchsorted(gf, f, "left") : np.searchsorted(gf, f, "right")]
            sim = box_iou(box[g], hyp_box[h])
            score = np.where(sim < iou_min - 1e-9, 0.0, sim)
            rows, cols = linear_sum_assignment(-score)
            gm, gid, hid = is_mover[g], ids[g], hyp_id[h]
            for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
                if score[r, c] > 1e-9 and gm[r]:
                    matches.append((int(f), int(hid[c]), int(gid[r])))
    return matches, present
