"""Multi-view fusion of per-camera ground-plane tracks (beyond the left-luggage paper).

The paper tracks in one camera (PETS camera 3); a person hidden behind a group in
that view is lost for the event layer. With several synchronised, calibrated cameras
every camera's tracks are already on the common ground plane (world metres, each
camera's own ground-plane model), so tracks of one object in different views lie
close together on the frames they share. :func:`fuse_ground_tracks` associates them:

1. every **person** track of every camera is a node; two tracks of *different*
   cameras are linked if they share at least ``min_overlap_frames`` frames and the
   median ground distance over those frames is at most ``gate_m``;
2. links are taken greedily, closest first, into groups (objects); a link is refused
   if the merged group would hold two tracks of one camera that overlap in time (one
   camera sees one object once per frame) or two linked-view tracks farther apart than
   ``gate_m`` (a group is consistent, not a chain of neighbours);
3. a group's position on a frame is that of the **reference camera** (the event
   layer's ``ground_camera``, cam3 in PETS scenes) when one of its tracks covers the
   frame, else the mean over the other cameras of their positions corrected by the
   camera's median offset from the reference on the frames both saw the object (so the
   fused track does not jump when the reference view loses it); such a position is
   dropped when reaching it from the group's previous position would take more than
   ``max_speed_mps`` (plus ``gate_m`` of slack): a view's track that slid onto someone
   else once the person left would otherwise put the person back, say, beside their bag;
4. a group the reference camera never saw is kept only if ``min_views`` cameras saw it
   (a false track of one camera does not become a person); groups of the reference
   camera are always kept, so with a single camera the fusion returns its tracks.

**Luggage** comes from the reference camera only (``luggage: reference``), or from
every camera with the same grouping (``luggage: fused``): the other views' luggage
detections are smaller or nearer the camera and, unconfirmed, would add bags.

All tracks are ``GroundTracks`` (frame, t, id, kind, x, y; metres, world frame) on the
same frame axis and ``fps``. Output ids are 1…K in order of first frame.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from pipeline.config_model import NonNegInt, PosFloat, PosInt, config_dataclass
from pipeline.events.tracks import GroundTracks

__all__ = ["FusionConfig", "FusionReport", "fuse_ground_tracks"]


@config_dataclass
class FusionConfig:
    """Multi-view fusion of ground-plane tracks (:mod:`pipeline.video.fusion`).

    Attributes:
        enabled: fuse the ground tracks of every tracked camera into the tracks the
            event layer reads (off: the ``ground_camera``'s tracks alone, as in the
            paper). On, the pipeline tracks every camera unless ``cameras`` is set.
        gate_m: largest median ground distance, m, of two views' tracks of one object
            (feet on different cameras' ground models differ by up to about 0.5 m).
        min_overlap_frames: frames two tracks must share to be compared.
        min_views: cameras that must see an object the reference camera never saw.
        luggage: ``reference`` (luggage tracks of the reference camera only) or
            ``fused`` (grouped across cameras like people).
        max_speed_mps: fastest ground speed, m/s, from a group's previous position to a
            position of the other views (frames the reference camera does not see): a
            farther one is dropped (module docstring, step 3); 3 m/s, a run, as the laser
            tracker's limit.
    """

    enabled: bool = False
    gate_m: PosFloat = 1.0
    min_overlap_frames: PosInt = 10
    min_views: PosInt = 2
    luggage: Literal["reference", "fused"] = "reference"
    #: minimum length (frames) of a kept group
    min_frames: NonNegInt = 10
    max_speed_mps: PosFloat = 3.0


@dataclass
class FusionReport:
    """What :func:`fuse_ground_tracks` did: input tracks per camera, output groups, how
    many groups hold several views, and how many the reference camera never saw."""

    tracks_in: dict[str, int]
    groups: int
    multi_view: int
    unseen_by_reference: int
    dropped_single_view: int


@dataclass
class _Track:
    cam: str
    tid: int
    kind: str
    frames: np.ndarray  # (n,) sorted int frames
    xy: np.ndarray  # (n, 2) m


def _tracks_of(cam: str, g: GroundTracks) -> list[_Track]:
    out = []
    for tid in np.unique(g.id):
        sel = g.id == tid
        order = np.argsort(g.frame[sel], kind="stable")
        frames = g.frame[sel][order]
        xy = np.stack([g.x[sel][order], g.y[sel][order]], axis=1)
        out.append(_Track(cam, int(tid), str(g.kind[sel][0]), frames, xy))
    return out


def _pair_distance(a: _Track, b: _Track, min_overlap: int) -> float | None:
    """Median ground distance (m) over the shared frames, None if they share fewer than
    ``min_overlap``."""
    _, ia, ib = np.intersect1d(a.frames, b.frames, assume_unique=True, return_indices=True)
    if ia.size < min_overlap:
        return None
    return float(np.median(np.linalg.norm(a.xy[ia] - b.xy[ib], axis=1)))


def _overlaps(a: _Track, b: _Track) -> bool:
    return bool(a.frames[0] <= b.frames[-1] and b.frames[0] <= a.frames[-1]) and bool(
        np.intersect1d(a.frames, b.frames, assume_unique=True).size
    )


def _group(tracks: list[_Track], cfg: FusionConfig) -> list[list[int]]:
    """Greedy consistent grouping (module docstring, steps 1–2): lists of indices."""
    n = len(tracks)
    dist: dict[tuple[int, int], float] = {}
    for i in range(n):
        for j in range(i + 1, n):
            if tracks[i].cam == tracks[j].cam or tracks[i].kind != tracks[j].kind:
                continue
            d = _pair_distance(tracks[i], tracks[j], cfg.min_overlap_frames)
            if d is not None:
                dist[(i, j)] = d
    group_of = list(range(n))
    members: dict[int, list[int]] = {i: [i] for i in range(n)}
    for (i, j), d in sorted(dist.items(), key=lambda kv: (kv[1], kv[0])):
        if d > cfg.gate_m:
            break
        gi, gj = group_of[i], group_of[j]
        if gi == gj:
            continue
        ok = True
        for a in members[gi]:
            for b in members[gj]:
                ta, tb = tracks[a], tracks[b]
                if ta.cam == tb.cam:
                    ok = not _overlaps(ta, tb)
                else:
                    dab = dist.get((min(a, b), max(a, b)))
                    ok = dab is None or dab <= cfg.gate_m
                if not ok:
                    break
            if not ok:
                break
        if not ok:
            continue
        for b in members[gj]:
            group_of[b] = gi
        members[gi].extend(members.pop(gj))
    return [sorted(m) for _, m in sorted(members.items())]


def _fused_path(
    group: list[_Track], reference: str, fps: float, max_speed_mps: float, slack_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Frames (n,) and positions (n, 2) m of one group (module docstring, step 3): the
    other views' positions that the group could not reach from its previous position at
    ``max_speed_mps`` (m/s, frames at ``fps``) plus ``slack_m`` are left out."""
    ref = [t for t in group if t.cam == reference]
    others = [t for t in group if t.cam != reference]
    ref_pos: dict[int, np.ndarray] = {}
    for t in ref:
        for f, p in zip(t.frames.tolist(), t.xy, strict=True):
            ref_pos[f] = p
    # per other camera: its median offset from the reference on shared frames
    offset: dict[str, np.ndarray] = {}
    for cam in sorted({t.cam for t in others}):
        diffs = [
            ref_pos[f] - p
            for t in others
            if t.cam == cam
            for f, p in zip(t.frames.tolist(), t.xy, strict=True)
            if f in ref_pos
        ]
        offset[cam] = np.median(np.asarray(diffs), axis=0) if diffs else np.zeros(2)
    sums: dict[int, list[np.ndarray]] = {}
    for t in others:
        for f, p in zip(t.frames.tolist(), t.xy, strict=True):
            if f not in ref_pos:
                sums.setdefault(f, []).append(p + offset[t.cam])
    kept_f: list[int] = []
    kept_xy: list[np.ndarray] = []
    for f in sorted(set(ref_pos) | set(sums)):
        p = ref_pos[f] if f in ref_pos else np.mean(sums[f], axis=0)
        if f not in ref_pos and kept_f:
            reach = max_speed_mps * (f - kept_f[-1]) / fps + slack_m
            if float(np.linalg.norm(p - kept_xy[-1])) > reach:
                continue
        kept_f.append(f)
        kept_xy.append(p)
    return np.asarray(kept_f, dtype=np.int64), np.asarray(kept_xy, dtype=float).reshape(-1, 2)


def fuse_ground_tracks(
    per_camera: Mapping[str, GroundTracks],
    reference: str,
    config: FusionConfig | None = None,
) -> tuple[GroundTracks, FusionReport]:
    """Fuse the ground tracks of several cameras into one set (module docstring).

    Args:
        per_camera: camera name → its ground tracks (same frame axis and fps).
        reference: the camera whose positions are used where it sees the object, and
            whose groups are kept without confirmation (``ground_camera``).
        config: fusion thresholds (defaults: :class:`FusionConfig`).

    Returns:
        ``(fused tracks, report)``.

    Raises:
        ValueError: ``reference`` is not among the cameras, or the cameras' fps differ.
    """
    cfg = config or FusionConfig()
    if reference not in per_camera:
        raise ValueError(f"reference camera {reference!r} not among {sorted(per_camera)}")
    fps_set = {g.fps for g in per_camera.values()}
    if len(fps_set) > 1:
        raise ValueError(f"cameras have different fps {sorted(fps_set)}")
    fps = per_camera[reference].fps
    tracks: list[_Track] = []
    for cam in sorted(per_camera):
        tracks.extend(_tracks_of(cam, per_camera[cam]))
    fused_kinds = {"human"} if cfg.luggage == "reference" else {"human", "luggage"}
    candidates = [t for t in tracks if t.kind in fused_kinds]
    groups = [[candidates[i] for i in g] for g in _group(candidates, cfg)]
    groups += [[t] for t in tracks if t.kind not in fused_kinds and t.cam == reference]
    kept: list[tuple[list[_Track], np.ndarray, np.ndarray]] = []
    multi = unseen = dropped = 0
    for g in groups:
        cams = {t.cam for t in g}
        if reference not in cams and len(cams) < cfg.min_views:
            dropped += 1
            continue
        frames, xy = _fused_path(g, reference, fps, cfg.max_speed_mps, cfg.gate_m)
        if frames.size < max(cfg.min_frames, 1):
            dropped += 1
            continue
        multi += len(cams) > 1
        unseen += reference not in cams
        kept.append((g, frames, xy))
    kept.sort(key=lambda k: (int(k[1][0]), min((t.cam, t.tid) for t in k[0])))
    cols: dict[str, list] = {k: [] for k in ("frame", "id", "kind", "x", "y")}
    for new_id, (g, frames, xy) in enumerate(kept, start=1):
        cols["frame"].extend(frames.tolist())
        cols["id"].extend([new_id] * frames.size)
        cols["kind"].extend([g[0].kind] * frames.size)
        cols["x"].extend(xy[:, 0].tolist())
        cols["y"].extend(xy[:, 1].tolist())
    frame = np.asarray(cols["frame"], dtype=np.int64)
    out = GroundTracks(
        frame=frame,
        t=frame / fps,
        id=np.asarray(cols["id"], dtype=np.int64),
        kind=np.asarray(cols["kind"], dtype=str),
        x=np.asarray(cols["x"], dtype=float),
        y=np.asarray(cols["y"], dtype=float),
        fps=fps,
    )
    report = FusionReport(
        tracks_in={cam: int(np.unique(g.id).size) for cam, g in sorted(per_camera.items())},
        groups=len(kept),
        multi_view=multi,
        unseen_by_reference=unseen,
        dropped_single_view=dropped,
    )
    return out, report
