"""Laser poses from the scans alone (paper §3: lasers in one frame by mesh relaxation).

No pose prior: the stored poses of ``meta.json`` never enter the estimate; they are
read only to report its error and, for the anchor laser alone, to place the whole rig
in the world frame (the gauge, below).

1. **Data** (:func:`read_windows`): ``n_windows`` windows of ``window_s`` seconds spread
   evenly over the session (the same windows for every laser).
2. **People seen by two lasers at once** (:mod:`.registration_people`): per laser,
   person centres per scan and unambiguous tracklets in its own frame; per pair of
   lasers, tracklet pairs that move rigidly together give transform hypotheses, and the
   one that explains the most tracklet pairs wins. A walker is one trajectory in the
   world, so this does not depend on the room's shape: the mirror image of a
   symmetric yard explains no walker.
3. **Pair refinement** (:mod:`.registration_refine`): from the people's transform,
   background walls (point-to-line) and people (with their line-of-sight offset)
   are fitted jointly; its information matrix weighs the pair in step 4. A pair that
   shares no people falls back to background-only matching
   (:mod:`.registration_background`) and is never *confident*.
4. **Relaxation over all lasers** (:mod:`.registration_relax`, Howard et al. 2001):
   constraints relaxed to poses relative to the anchor (laser 0), inconsistent
   constraints set aside.

**Confidence** (what tracking trusts, :func:`choose_poses`): a pair is *confident*
when its people consensus holds at least ``min_support`` tracklet pairs and at least
twice as many as the best alternative, and the refined pose still explains the people
samples (RMS ≤ ``max_people_rms_m``). The estimate is confident when every laser reaches
the anchor through confident pairs, no confident pair was set aside, and every used
pair agrees with the relaxed poses within ``0.15 m`` / ``1.5°``. Otherwise tracking
falls back to the stored poses; ``registration.json`` says so (``confident: false``,
``fallback``: the reason, ``used_for_tracking: "stored"``).

**Gauge**: scans fix the lasers relative to each other, not the world. Estimates are
poses relative to the anchor laser; the errors reported are those of the relative
poses (``inv(stored₀) ∘ stored_k`` is the truth), so they do not depend on where the
world frame is. For tracking, the rig is placed in the world by the anchor's stored
pose (world_k = stored₀ ∘ relative_k): the world frame of a session is a convention of
its metadata, as the paper's room coordinates are; only the anchor's pose is used, and
only for that.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .background import BackgroundModel
from .registration_background import match_scans, pose_error
from .registration_people import consensus, link_tracklets, pair_hypotheses, scan_centres
from .registration_refine import refine_pair
from .registration_relax import Constraint, relax
from .scans import LaserInfo, Pose2D, ScanGap, compose, invert, iter_chunks

__all__ = ["choose_poses", "pose_error", "read_windows", "register_lasers", "static_points"]

PAIR_TOL_M = 0.15
"""A used pair must agree with the relaxed poses within this translation, metres."""
PAIR_TOL_DEG = 1.5
"""… and this yaw, degrees."""


def _windows(infos: Sequence[LaserInfo], n_windows: int, window_s: float) -> list[list[float]]:
    """``n_windows`` windows ``[t0, t1]`` (s) spread evenly over the span of the lasers'
    chunk times (from ``meta.json``); [] when the metadata holds no times."""
    t_lo, t_hi = np.inf, -np.inf
    for info in infos:
        for c in info.chunk_info:
            if c.t_first is not None and c.t_last is not None:
                t_lo, t_hi = min(t_lo, c.t_first), max(t_hi, c.t_last)
    if not np.isfinite(t_lo) or t_hi <= t_lo:
        return []
    w = min(window_s, t_hi - t_lo)
    k = max(1, min(n_windows, int((t_hi - t_lo) // w) if w > 0 else 1))
    starts = np.linspace(t_lo, t_hi - w, k) if k > 1 else np.array([t_lo])
    return [[float(s), float(s + w)] for s in starts]


def read_windows(
    info: LaserInfo, windows: Sequence[Sequence[float]]
) -> list[tuple[NDArray[np.float64], NDArray[np.float32]]]:
    """``(t (S,), ranges (S, B))`` of one laser's scans inside ``windows`` (one entry per
    readable chunk overlapping a window; unreadable chunks are skipped — the tracking
    pass reports them). Empty ``windows``: every chunk."""
    keep = []
    for k, c in enumerate(info.chunk_info or ()):
        unknown = c.t_first is None or c.t_last is None
        if not windows or unknown or any(c.t_first <= w[1] and c.t_last >= w[0] for w in windows):
            keep.append(k)
    if not info.chunk_info:
        keep = list(range(len(info.chunks)))
    sub = dataclasses.replace(
        info,
        chunks=tuple(info.chunks[k] for k in keep),
        chunk_info=tuple(info.chunk_info[k] for k in keep) if info.chunk_info else (),
    )
    out = []
    gaps: list[ScanGap] = []
    for t, r in iter_chunks(sub, gaps):
        if windows:
            m = np.zeros(t.size, dtype=bool)
            for w in windows:
                m |= (t >= w[0]) & (t <= w[1])
            t, r = t[m], r[m]
        if t.size:
            out.append((t, r))
    return out


def static_points(
    scans: Sequence[NDArray[np.float32]], background: BackgroundModel, bearings: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Laser-frame points ``(M, 2)`` of the static background, in beam order, metres.

    Per beam, the median of the readings of ``scans`` (each ``(S, B)``) within the
    foreground margin of the background range (on either side: not a person in front
    of the background, nor the wall behind a person the background absorbed). The background
    model's own ranges are a high percentile (90th) of the readings, so that a person
    standing in a beam now and then does not enter the background; against σ = 1 cm
    range noise that is 1.3 cm long on every beam, and two lasers facing each other
    then disagree by ~1 cm along their line of sight (courtyard seed 7: 0.9 cm with the
    90th percentile, 0.1 cm with the median). Beams without a static reading (or
    ``scans`` empty): the model's range, where finite.
    """
    ranges = background.ranges.copy()
    if scans:
        r = np.concatenate([np.asarray(x, dtype=np.float64) for x in scans])
        with np.errstate(invalid="ignore"):
            static = np.abs(r - background.ranges) < background.margin_m
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN beams
            med = np.nanmedian(np.where(static, r, np.nan), axis=0)
        ranges = np.where(np.isfinite(med), med, ranges)
    ok = np.isfinite(ranges)
    b = np.asarray(bearings, dtype=np.float64)[ok]
    return np.stack([ranges[ok] * np.cos(b), ranges[ok] * np.sin(b)], axis=1)


def _num(x: float) -> float | None:
    """A report number: None when not finite (no samples), so the JSON stays strict."""
    return float(x) if np.isfinite(x) else None


def _pair(
    i: int,
    j: int,
    tracklets: Sequence[list],
    bg_points: Sequence[NDArray[np.float64]],
    scans: Sequence[tuple[NDArray[np.float64], NDArray[np.float64]]],
    n_starts: int,
    min_support: int,
    max_people_rms_m: float,
) -> tuple[Constraint | None, dict[str, Any]]:
    """The constraint of lasers ``i < j`` (laser j → laser i) and its report entry."""
    cons = consensus(pair_hypotheses(tracklets[i], tracklets[j]))
    entry: dict[str, Any] = {
        "people": {
            "hypotheses": cons.n_hypotheses,
            "support": cons.n_support,
            "runner_up_support": cons.runner_up_support,
            "samples": int(cons.a.shape[0]),
            "consensus_rms_m": _num(cons.rms_m),
        }
    }
    if cons.pose is not None and cons.n_support >= min_support:
        fit = refine_pair(bg_points[j], bg_points[i], cons.pose, people=(cons.a, cons.b))
        source = "people+background"
        confident = (
            cons.n_support >= 2 * cons.runner_up_support and fit.people_rms_m <= max_people_rms_m
        )
        weight = float(cons.n_support)
    else:
        try:
            m = match_scans(bg_points[j], bg_points[i], n_starts=n_starts, target_scan=scans[i])
        except ValueError as exc:
            entry.update(source=None, confident=False, error=str(exc))
            return None, entry
        fit = refine_pair(bg_points[j], bg_points[i], m.pose)
        source = "background"
        confident = False
        weight = float(m.n_inliers)
        entry["background_match"] = {
            "inlier_fraction": m.inlier_fraction,
            "runner_up_inlier_fraction": m.runner_up_fraction,
        }
    cov_sd = np.sqrt(np.clip(np.diag(np.linalg.pinv(fit.information)), 0.0, None))
    entry.update(
        source=source,
        confident=bool(confident),
        estimate=fit.pose.as_dict(),
        people_bias_m=fit.bias_m,
        people_rms_m=_num(fit.people_rms_m),
        n_people_samples=fit.n_people,
        n_background_pairs=fit.n_background,
        background_rms_m=_num(fit.background_rms_m),
        background_inlier_fraction=fit.inlier_fraction,
        sd_x_m=_num(cov_sd[0]),
        sd_y_m=_num(cov_sd[1]),
        sd_yaw_deg=_num(np.degrees(cov_sd[2])),
    )
    return Constraint(i, j, fit.pose, fit.information, bool(confident), weight), entry


def register_lasers(
    infos: Sequence[LaserInfo],
    backgrounds: Sequence[BackgroundModel],
    *,
    n_windows: int = 6,
    window_s: float = 60.0,
    n_starts: int = 12,
    min_support: int = 3,
    max_people_rms_m: float = 0.2,
) -> tuple[list[Pose2D], dict[str, Any]]:
    """Estimate every laser's pose relative to the first from the scans (module doc).

    Args:
        infos: the lasers (the first is the anchor).
        backgrounds: their background models (ranges per beam).
        n_windows, window_s: the scans used (windows spread over the session).
        n_starts: yaw starts of the background-only matching.
        min_support: tracklet pairs a people consensus needs.
        max_people_rms_m: a refined pair must explain its people samples this well.

    Returns:
        ``(relative poses, report)``: laser k's frame → the anchor's frame (the anchor
        itself at the identity; a laser not connected to the anchor also at the
        identity, and not confident), and the ``registration.json`` document (without
        ``used_for_tracking``, which :func:`choose_poses` adds).
    """
    n = len(infos)
    windows = _windows(infos, n_windows, window_s)
    tracklets: list[list] = []
    n_scans: list[int] = []
    bg_points: list[NDArray[np.float64]] = []
    for info, bg in zip(infos, backgrounds, strict=True):
        tl: list = []
        rows = []
        for t, r in read_windows(info, windows):
            tl += link_tracklets(t, scan_centres(r, info.bearings, bg))
            rows.append(r)
        tracklets.append(tl)
        n_scans.append(sum(r.shape[0] for r in rows))
        bg_points.append(static_points(rows, bg, info.bearings))
    scans = [(i.bearings, bg.ranges) for i, bg in zip(infos, backgrounds, strict=True)]
    constraints: list[Constraint] = []
    pairs: list[dict[str, Any]] = []
    for i in range(n):
        for j in range(i + 1, n):
            c, entry = _pair(i, j, tracklets, bg_points, scans, n_starts, min_support,
                             max_people_rms_m)  # fmt: skip
            entry["pair"] = [infos[i].name, infos[j].name]
            entry["_ij"] = (i, j)
            if c is not None:
                entry["constraint"] = len(constraints)
                constraints.append(c)
            pairs.append(entry)
    rel = relax(n, constraints)
    poses = [p if p is not None else Pose2D(0.0, 0.0, 0.0) for p in rel.poses]
    reasons = _fallback_reasons(infos, rel, constraints)
    stored = [i.pose for i in infos]
    for entry in pairs:
        k = entry.get("constraint")
        i, j = entry.pop("_ij")
        truth = compose(invert(stored[i]), stored[j])
        entry["truth"] = truth.as_dict()
        if k is not None:
            dt, dyaw = pose_error(constraints[k].pose, truth)
            entry.update(translation_error_m=dt, yaw_error_deg=float(np.degrees(dyaw)),
                         used=k in rel.used, rejected=k in rel.rejected)  # fmt: skip
    lasers = []
    for k, info in enumerate(infos):
        truth = compose(invert(stored[0]), stored[k])
        dt, dyaw = pose_error(poses[k], truth)
        lasers.append(
            {
                "name": info.name,
                "anchor": k == 0,
                "connected": rel.poses[k] is not None,
                "confident": bool(rel.confident[k] and rel.poses[k] is not None),
                "estimated": poses[k].as_dict(),
                "stored": truth.as_dict(),
                "translation_error_m": dt,
                "yaw_error_deg": float(np.degrees(dyaw)),
                "tracklets": len(tracklets[k]),
                "scans_used": n_scans[k],
            }
        )
    errs = [la["translation_error_m"] for la in lasers[1:]]
    yaws = [la["yaw_error_deg"] for la in lasers[1:]]
    report = {
        "method": "people seen by two lasers at once (tracklet pairs → rigid consensus) + "
        "background walls, refined jointly per pair, relaxed over all lasers "
        "(information-weighted least squares); no pose prior",
        "anchor": infos[0].name if infos else None,
        "gauge": "poses relative to the anchor laser; errors are of the relative poses "
        "(truth: inv(stored anchor) ∘ stored laser); tracking places the rig in the "
        "world by the anchor's stored pose",
        "windows_s": windows,
        "seconds_of_scans": float(sum(w[1] - w[0] for w in windows)) if windows else None,
        "pairs": pairs,
        "lasers": lasers,
        "rejected_constraints": [
            [infos[constraints[k].i].name, infos[constraints[k].j].name] for k in rel.rejected
        ],
        "confident": not reasons,
        "fallback_reasons": reasons,
        "max_translation_error_m": max(errs) if errs else None,
        "max_yaw_error_deg": max(yaws) if yaws else None,
    }
    return poses, report


def _fallback_reasons(
    infos: Sequence[LaserInfo], rel: Any, constraints: Sequence[Constraint]
) -> list[str]:
    """Why the estimate is not confident (empty: it is); see the module docstring."""
    reasons = []
    for k, info in enumerate(infos[1:], start=1):
        if rel.poses[k] is None:
            reasons.append(f"{info.name}: no constraint connects it to the anchor")
        elif not rel.confident[k]:
            reasons.append(f"{info.name}: reaches the anchor only through pairs without "
                           "enough people seen by both lasers")  # fmt: skip
    for k in rel.rejected:
        c = constraints[k]
        if c.confident:
            reasons.append(f"{infos[c.i].name}-{infos[c.j].name}: people-confirmed pair "
                           "inconsistent with the others")  # fmt: skip
    for k, (dt, dyaw) in zip(rel.used, rel.residuals, strict=True):
        c = constraints[k]
        if dt > PAIR_TOL_M or dyaw > PAIR_TOL_DEG:
            reasons.append(f"{infos[c.i].name}-{infos[c.j].name}: off the relaxed poses by "
                           f"{dt:.3f} m / {dyaw:.2f}°")  # fmt: skip
    return reasons


def choose_poses(
    mode: str, stored: Sequence[Pose2D], relative: Sequence[Pose2D], report: dict[str, Any]
) -> tuple[list[Pose2D], str]:
    """World poses for tracking and what they are (``"estimated"`` or ``"stored"``).

    ``mode="estimated"`` uses the estimate placed in the world by the anchor's stored
    pose (module docstring, gauge) when ``report["confident"]``; otherwise the stored
    poses (the fallback, recorded in ``report["fallback"]``). ``mode="stored"``: the
    stored poses. Adds ``used_for_tracking`` and ``fallback`` to ``report``.
    """
    report["fallback"] = None
    if mode == "estimated" and report.get("confident"):
        used = "estimated"
        poses = [compose(stored[0], p) for p in relative]
    else:
        used = "stored"
        poses = list(stored)
        if mode == "estimated":
            report["fallback"] = "stored poses: " + "; ".join(report.get("fallback_reasons", []))
    report["used_for_tracking"] = used
    return poses, used
