"""People seen by two lasers at once: rigid correspondences between laser frames.

A person walking through the area two lasers share is one trajectory in the world, seen
in two laser frames. Matched over time, the two sightings give point correspondences
``p_i(t) ≈ T_ij · p_j(t)`` (``T_ij``: laser j's frame → laser i's frame) that do not
depend on the shape of the room, so they break the symmetries that defeat background
matching (two lasers in opposite corners of a square yard, or at the two ends of a
corridor, see the same scan).

No pose is assumed. The steps, each on one laser in its own frame:

1. :func:`scan_centres`: person centres per scan (the background model's foreground
   test, readings segmented along the scan, pushed back by a body radius).
2. :func:`link_tracklets`: blob centres linked scan to scan while the link is
   unambiguous (one blob within the gate of a constant-velocity prediction, and no
   other); a tracklet ends at any doubt. Short or nearly stationary tracklets are
   dropped: they cannot fix a rotation.

Then, for one pair of lasers:

3. :func:`pair_hypotheses`: every pair of tracklets (one per laser) that overlap in time
   is a candidate correspondence; the rigid-motion invariant (distance of each sample to
   the centroid of the samples) must agree before a least-squares rigid fit (2-D Kabsch)
   is tried, and the fit must leave a small RMS. Wrong pairings (two different people at
   the same time) almost never move rigidly together.
4. :func:`consensus`: each hypothesis is scored by the samples of all the others it
   explains (mapped within ``tol_m`` RMS per hypothesis); the best one is re-fitted on
   all the samples it explains. The runner-up (the best hypothesis that does not explain
   the winner's samples) is reported: a symmetric alternative has no people support.

Frames: laser frames as in :mod:`.scans` (x along the central beam, y left, metres).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .background import BackgroundModel
from .scans import Pose2D

__all__ = [
    "Consensus",
    "Hypothesis",
    "Tracklet",
    "consensus",
    "fit_rigid",
    "link_tracklets",
    "pair_hypotheses",
    "scan_centres",
]


@dataclass(frozen=True)
class Tracklet:
    """An unambiguous run of blob centres of one laser (laser frame).

    Attributes:
        t: ``(n,)`` scan times, s, increasing.
        xy: ``(n, 2)`` blob centres, metres, laser frame.
    """

    t: NDArray[np.float64]
    xy: NDArray[np.float64]


@dataclass(frozen=True)
class Hypothesis:
    """A rigid transform from one tracklet pair.

    Attributes:
        pose: laser j's frame → laser i's frame.
        a: ``(n, 2)`` samples in laser i's frame.
        b: ``(n, 2)`` the same instants in laser j's frame.
        rms_m: RMS of ``a − pose(b)``, metres.
    """

    pose: Pose2D
    a: NDArray[np.float64]
    b: NDArray[np.float64]
    rms_m: float


@dataclass(frozen=True)
class Consensus:
    """Result of :func:`consensus`.

    Attributes:
        pose: laser j → laser i, fitted on every sample of the supporting hypotheses;
            None without any hypothesis.
        a, b: ``(N, 2)`` the supporting samples (laser i / laser j frame).
        n_hypotheses: hypotheses tried.
        n_support: hypotheses explained by ``pose``.
        runner_up_support: support of the best hypothesis not explained by ``pose``
            (0 = no alternative has any people support).
        rms_m: RMS of the supporting samples under ``pose``, metres.
    """

    pose: Pose2D | None
    a: NDArray[np.float64]
    b: NDArray[np.float64]
    n_hypotheses: int
    n_support: int
    runner_up_support: int
    rms_m: float


def scan_centres(
    ranges: ArrayLike,
    bearings: ArrayLike,
    background: BackgroundModel,
    *,
    jump_m: float = 0.3,
    body_radius_m: float = 0.12,
    merge_m: float = 0.5,
) -> list[NDArray[np.float64]]:
    """Person centres ``(k, 2)`` (laser frame, metres) of each scan of ``ranges (S, B)``.

    Foreground readings (``background.foreground``) are segmented along the scan: a
    segment is a run of foreground beams with at most one beam missing between
    neighbours and a range step below ``jump_m``. Segmenting by beam adjacency rather
    than by a fixed 10-cm gap keeps a person whole at any range (at 0.5° per beam the
    readings of a person 15 m away are 13 cm apart).

    A segment's centre lies on the middle bearing of the segment, ``body_radius_m``
    beyond its nearest reading (the apex of the body facing the laser). A body seen
    from the front and from the back has the same depth behind its apex, so two lasers
    facing each other along a corridor agree on the centre: the mean of the readings
    pushed back by a radius (:func:`.blobs.make_blobs`) overshoots for the simulated
    pelvis (an ellipse of 0.12 × 0.175 m half-axes) seen from the front, and two facing
    lasers disagreed by 10 cm on corridor seed 1, against 1–2 cm with the apex. Any
    offset left along the lines of sight is estimated in the pair refinement
    (:mod:`.registration_refine`).

    Neighbouring segments of a scan whose centres lie closer than ``merge_m`` (an arm
    beside a torso, a person cut by a dropout, the two legs of a person scanned at leg
    height) are merged (point-weighted mean): a
    person must give one centre per scan for the tracklets to stay unambiguous.
    """
    r = np.asarray(ranges)
    b = np.asarray(bearings, dtype=np.float64)
    n_scans = r.shape[0]
    si, bi = np.nonzero(background.foreground(r))
    if si.size == 0:
        return [np.zeros((0, 2)) for _ in range(n_scans)]
    rr = r[si, bi].astype(np.float64)
    brk = (np.diff(si) != 0) | (np.diff(bi) > 2) | (np.abs(np.diff(rr)) >= jump_m)
    start = np.concatenate([[0], np.flatnonzero(brk) + 1])  # first reading per segment
    end = np.concatenate([start[1:], [si.size]]) - 1
    reach = np.minimum.reduceat(rr, start) + body_radius_m
    mid = 0.5 * (b[bi[start]] + b[bi[end]])
    c = np.stack([reach * np.cos(mid), reach * np.sin(mid)], axis=1)
    w = (end - start + 1).astype(np.float64)
    scan = si[start]
    # merge neighbouring segments of one scan (chains) whose centres are close
    near = (np.diff(scan) == 0) & (np.hypot(*np.diff(c, axis=0).T) < merge_m)
    lab = np.concatenate([[0], np.cumsum(~near)])
    m = int(lab[-1]) + 1
    ws = np.bincount(lab, w, m)
    c = np.stack([np.bincount(lab, w * c[:, d], m) / ws for d in (0, 1)], axis=1)
    scan = scan[np.searchsorted(lab, np.arange(m))]
    cuts = np.searchsorted(scan, np.arange(n_scans + 1))
    return [c[cuts[s] : cuts[s + 1]] for s in range(n_scans)]


def link_tracklets(
    t: ArrayLike,
    centres: Sequence[NDArray[np.float64]],
    *,
    gate_m: float = 0.3,
    max_gap_s: float = 0.35,
    min_samples: int = 10,
    min_extent_m: float = 0.8,
) -> list[Tracklet]:
    """Link blob centres of consecutive scans into unambiguous tracklets.

    A live tracklet takes the one centre within ``gate_m`` of its constant-velocity
    prediction; it ends when there are two candidates, when its centre is also the
    best candidate of another tracklet, or after ``max_gap_s`` without one. Centres
    not taken start new tracklets.

    Args:
        t: ``(S,)`` scan times, s, increasing.
        centres: per scan ``(k, 2)`` centres, laser frame, metres.
        min_samples: shorter tracklets are dropped.
        min_extent_m: tracklets whose samples span less (bounding-box diagonal) are
            dropped (nearly stationary: no rotation information).
    """
    tt = np.asarray(t, dtype=np.float64)
    done: list[tuple[list[float], list[NDArray[np.float64]]]] = []
    live: list[tuple[list[float], list[NDArray[np.float64]]]] = []
    for s, c in enumerate(centres):
        ts = float(tt[s])
        keep = []
        for tr in live:
            (done if ts - tr[0][-1] > max_gap_s else keep).append(tr)
        live = keep
        taken = np.zeros(c.shape[0], dtype=bool)
        if live and c.shape[0]:
            pred = np.array([_predict(tr, ts) for tr in live])  # (L, 2)
            d = np.hypot(pred[:, None, 0] - c[None, :, 0], pred[:, None, 1] - c[None, :, 1])
            inside = d < gate_m
            n_cand = inside.sum(axis=1)  # per tracklet
            n_claim = inside.sum(axis=0)  # per centre
            ended = []
            for m, tr in enumerate(live):
                if n_cand[m] == 0:
                    continue
                j = int(np.argmin(d[m]))
                if n_cand[m] == 1 and n_claim[j] == 1:
                    tr[0].append(ts)
                    tr[1].append(c[j])
                    taken[j] = True
                else:
                    ended.append(m)  # ambiguous: end it here
                    taken |= inside[m]
            for m in reversed(ended):
                done.append(live.pop(m))
        for j in np.flatnonzero(~taken):
            live.append(([ts], [c[j]]))
    done.extend(live)
    out = []
    for times, pts in done:
        if len(times) < min_samples:
            continue
        xy = np.array(pts)
        if np.hypot(*(xy.max(axis=0) - xy.min(axis=0))) < min_extent_m:
            continue
        out.append(Tracklet(np.array(times), xy))
    out.sort(key=lambda tr: (tr.t[0], tr.xy[0, 0], tr.xy[0, 1]))
    return out


def _predict(tr: tuple[list[float], list[NDArray[np.float64]]], ts: float) -> NDArray[np.float64]:
    times, pts = tr
    if len(times) < 2:
        return pts[-1]
    dt = times[-1] - times[-2]
    v = (pts[-1] - pts[-2]) / dt if dt > 0 else 0.0
    return pts[-1] + v * (ts - times[-1])


def fit_rigid(a: ArrayLike, b: ArrayLike) -> Pose2D:
    """Least-squares rigid transform ``T`` with ``a ≈ T(b)`` (2-D Kabsch, no scale).

    Args:
        a, b: ``(n, 2)`` corresponding points, n ≥ 2 and not all equal.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    da, db = a - ca, b - cb
    s = float(np.sum(db[:, 0] * da[:, 1] - db[:, 1] * da[:, 0]))
    c = float(np.sum(db[:, 0] * da[:, 0] + db[:, 1] * da[:, 1]))
    yaw = float(np.arctan2(s, c))
    co, si = np.cos(yaw), np.sin(yaw)
    tx = ca[0] - (co * cb[0] - si * cb[1])
    ty = ca[1] - (si * cb[0] + co * cb[1])
    return Pose2D(float(tx), float(ty), yaw)


def _apply(pose: Pose2D, p: NDArray[np.float64]) -> NDArray[np.float64]:
    c, s = np.cos(pose.yaw), np.sin(pose.yaw)
    return np.stack([c * p[:, 0] - s * p[:, 1] + pose.x, s * p[:, 0] + c * p[:, 1] + pose.y], 1)


def _common(
    ta: Tracklet, tb: Tracklet, max_dt_s: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """``(a, b)`` samples at ``ta``'s times inside ``tb``'s span (``tb`` interpolated
    linearly, only where its bracketing samples are at most ``max_dt_s`` apart)."""
    lo, hi = max(ta.t[0], tb.t[0]), min(ta.t[-1], tb.t[-1])
    if hi <= lo:
        return None
    sel = np.flatnonzero((ta.t >= lo) & (ta.t <= hi))
    if sel.size == 0:
        return None
    tq = ta.t[sel]
    k = np.clip(np.searchsorted(tb.t, tq), 1, tb.t.size - 1)
    ok = (tb.t[k] - tb.t[k - 1]) <= max_dt_s
    ok |= np.isclose(tb.t[np.minimum(k, tb.t.size - 1)], tq) | np.isclose(tb.t[k - 1], tq)
    sel, tq = sel[ok], tq[ok]
    if sel.size == 0:
        return None
    bx = np.interp(tq, tb.t, tb.xy[:, 0])
    by = np.interp(tq, tb.t, tb.xy[:, 1])
    return ta.xy[sel], np.stack([bx, by], axis=1)


def pair_hypotheses(
    tracklets_i: Sequence[Tracklet],
    tracklets_j: Sequence[Tracklet],
    *,
    min_samples: int = 10,
    min_extent_m: float = 0.8,
    invariant_tol_m: float = 0.3,
    max_rms_m: float = 0.12,
    max_dt_s: float = 0.25,
) -> list[Hypothesis]:
    """Rigid transforms (laser j → laser i) from tracklet pairs overlapping in time.

    A pair needs ``min_samples`` common instants spanning ``min_extent_m``; the distances
    of its samples to their centroid must agree within ``invariant_tol_m`` in both frames
    (a rigid motion keeps them), and the Kabsch fit must leave an RMS ≤ ``max_rms_m``.
    """
    out: list[Hypothesis] = []
    starts_j = np.array([tr.t[0] for tr in tracklets_j])
    ends_j = np.array([tr.t[-1] for tr in tracklets_j])
    for ta in tracklets_i:
        cand = np.flatnonzero((starts_j < ta.t[-1]) & (ends_j > ta.t[0]))
        for m in cand:
            got = _common(ta, tracklets_j[m], max_dt_s)
            if got is None or got[0].shape[0] < min_samples:
                continue
            a, b = got
            if np.hypot(*(a.max(axis=0) - a.min(axis=0))) < min_extent_m:
                continue
            ra = np.hypot(*(a - a.mean(axis=0)).T)
            rb = np.hypot(*(b - b.mean(axis=0)).T)
            if np.max(np.abs(ra - rb)) > invariant_tol_m:
                continue
            pose = fit_rigid(a, b)
            rms = float(np.sqrt(np.mean(np.sum((a - _apply(pose, b)) ** 2, axis=1))))
            if rms <= max_rms_m:
                out.append(Hypothesis(pose, a, b, rms))
    return out


def consensus(hypotheses: Sequence[Hypothesis], *, tol_m: float = 0.2) -> Consensus:
    """The transform that explains the most tracklet pairs.

    Hypothesis ``G`` supports ``H`` when ``H`` maps ``G``'s laser-j samples within
    ``tol_m`` RMS of its laser-i samples. The best-supported ``H`` (ties: the smaller
    RMS, then the earlier) is re-fitted on the samples of all its supporters, twice
    (supporters re-selected under the refit). ``runner_up_support``: the largest support
    of a competing transform, counted among the hypotheses the winner does not explain.
    """
    n = len(hypotheses)
    empty = np.zeros((0, 2))
    if n == 0:
        return Consensus(None, empty, empty, 0, 0, 0, float("inf"))
    a = np.concatenate([h.a for h in hypotheses])
    b = np.concatenate([h.b for h in hypotheses])
    owner = np.concatenate([np.full(h.a.shape[0], k) for k, h in enumerate(hypotheses)])
    counts = np.bincount(owner, minlength=n)

    def explained(pose: Pose2D) -> NDArray[np.bool_]:
        d2 = np.sum((a - _apply(pose, b)) ** 2, axis=1)
        return np.bincount(owner, d2, minlength=n) / counts <= tol_m * tol_m

    support = np.array([explained(h.pose) for h in hypotheses])  # (H, H): row explains col
    score = support.sum(axis=1)
    rms = np.array([h.rms_m for h in hypotheses])
    best = int(np.lexsort((np.arange(n), rms, -score))[0])
    pose = hypotheses[best].pose
    sup = support[best]
    for _ in range(2):
        m = sup[owner]
        pose = fit_rigid(a[m], b[m])
        sup = explained(pose)
        if not sup.any():
            sup = support[best]
            pose = hypotheses[best].pose
            break
    m = sup[owner]
    res = float(np.sqrt(np.mean(np.sum((a[m] - _apply(pose, b[m])) ** 2, axis=1))))
    # runner-up: the best support, among the hypotheses the winner does not explain,
    # of one of them (a competing transform)
    others = np.flatnonzero(~sup)
    runner = int(support[np.ix_(others, others)].sum(axis=1).max()) if others.size else 0
    return Consensus(pose, a[m], b[m], n, int(sup.sum()), runner, res)
