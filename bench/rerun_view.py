"""Write a rerun recording (.rrd) of a dataset, and of a run directory's outputs if given.

Entity layout (one entity per track — rerun has no track-id component):

* ``world`` — z-up world frame; ``world/env`` floor outline and props (static).
* ``world/<cam>`` — the calibrated camera (Transform3D + Pinhole, static);
  ``world/<cam>/image`` the JPEG frames, ``…/image/truth/<id>`` truth boxes (visible
  extent) and ``…/image/pipeline/<id>`` pipeline boxes, coloured by class through an
  AnnotationContext (1 person, 2 luggage).
* ``world/truth/<id>`` ground-plane positions over time and ``world/truth_paths/<id>``
  each whole path; ``world/pipeline/<id>`` the pipeline's ground tracks.
* ``world/luggage/<id>/rings`` the 2 m and 3 m rings around a left bag;
  ``plots/owner_distance/<id>`` the owner's distance to it (scalar plot);
  ``plots/<model>/<pair>`` pipeline drop-off and abandon probabilities when present.
* ``events`` — truth (and pipeline) warnings/alarms and activity segments as text logs.

Bulk data (positions, scalars, frames) goes through ``rr.send_columns``.
Timelines: ``frame`` (camera frame index) and ``time`` (seconds).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from contracts import paths, progress
from contracts.errors import VigilError
from contracts.io import read_json, read_model, read_table, read_trajectories
from contracts.models import (
    Activities,
    Calibration,
    EventsReport,
    LaserMeta,
    RunDoc,
    SpecFile,
    TruthEvents,
)

#: spec.json fields the viewer needs (the floor outline)
_SPEC_NEEDED = ("environment", "floor", "x_min", "x_max", "y_min", "y_max")

CLASS_PERSON, CLASS_LUGGAGE = 1, 2
#: the first bytes of a rerun recording file (``RRF2`` since rerun 0.10)
RRD_MAGIC = (b"RRF2", b"RRF0", b"RRIS")


def _is_rrd(path: Path) -> bool:
    """True if ``path`` starts with a rerun recording's magic bytes."""
    from contracts.safe_open import open_dataset_file

    try:
        with open_dataset_file(path) as f:
            return f.read(4) in RRD_MAGIC
    except (OSError, VigilError):
        return False


def check_rrd_target(rrd: str | Path) -> Path:
    """Check ``--rrd`` before any work: a file name in an existing, writable directory,
    and, if the file exists, a rerun recording (never overwrite anything else).

    Raises:
        VigilError: one line naming the path (exit status 2).
    """
    from contracts.outputs import check_output

    return check_output(rrd, "file", accept_file=_is_rrd)


def _json(
    path: Path, root: Path, model: Any = None, needed: tuple[str, ...] | None = None
) -> dict[str, Any]:
    """A JSON object file of ``root`` (only a regular file inside it), validated against
    ``model`` (only the fields present and ``needed`` when ``needed`` is given)."""
    if model is None:
        return read_json(path, root)
    return read_model(path, model, partial=needed is not None, needed=needed or (), root=root)


def _parquet(path: Path, root: Path, fmt: str) -> Any:
    """A parquet file of ``root`` of format ``fmt`` (:data:`contracts.schemas.TABLES`) as a
    pandas frame (only a regular file inside ``root``; schema checked)."""
    return read_table(path, fmt, root=root).to_pandas()


_COLORS = {CLASS_PERSON: (60, 140, 255), CLASS_LUGGAGE: (255, 170, 30)}


def _circle(center: tuple[float, float], r: float, n: int = 72) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, n)
    return np.stack([center[0] + r * np.cos(a), center[1] + r * np.sin(a), np.zeros(n)], axis=1)


def _blueprint(cams: list[str], has_plots: bool) -> Any:
    import rerun.blueprint as rrb

    left = [rrb.Spatial2DView(origin=f"world/{c}/image", name=c) for c in cams]
    right: list[Any] = [rrb.Spatial3DView(origin="world", name="world (3D)")]
    if has_plots:
        right.append(rrb.TimeSeriesView(origin="plots", name="distances and probabilities"))
    right.append(rrb.TextLogView(origin="events", name="events"))
    if left:
        return rrb.Blueprint(
            rrb.Horizontal(rrb.Vertical(*left), rrb.Vertical(*right)), collapse_panels=True
        )
    return rrb.Blueprint(rrb.Vertical(*right), collapse_panels=True)


def write_recording(
    path: str | Path, rrd: str | Path, stride: int = 1, max_frames: int | None = None
) -> dict[str, Any]:
    """Write ``rrd`` for a dataset directory or a run directory (``run.json`` names its dataset).

    Args:
        stride: log every ``stride``-th camera frame image (boxes and tracks: every frame).
        max_frames: stop logging images after this many.

    Returns:
        a summary: entity paths logged and counts.
    """
    import rerun as rr

    from contracts.io import read_manifest

    rrd = check_rrd_target(rrd)
    root = Path(path)
    run_dir: Path | None = None
    if os.path.lexists(root / paths.RUN):
        run_dir = root
        info = _json(root / paths.RUN, root, RunDoc)
        root = Path(str(info.get("dataset", "")))
    manifest = read_manifest(root)
    cams = [s["name"] for s in manifest["sensors"] if s.get("type") == "camera"]
    lasers = [s for s in manifest["sensors"] if s.get("type") == "laser"]
    cam_fps = [float(s["fps"]) for s in manifest["sensors"] if s.get("type") == "camera"]
    fps = cam_fps[0] if cam_fps else float(manifest.get("tick_hz", 25.0))
    rec = rr.RecordingStream("vigil", recording_id=f"{manifest['scenario']}-{manifest['seed']}")
    summary: dict[str, Any] = {"entities": [], "frames_logged": 0}

    def note(entity: str) -> None:
        if entity not in summary["entities"]:
            summary["entities"].append(entity)

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log(
        "/",
        rr.AnnotationContext(
            [
                (CLASS_PERSON, "person", _COLORS[CLASS_PERSON]),
                (CLASS_LUGGAGE, "luggage", _COLORS[CLASS_LUGGAGE]),
            ]
        ),
        static=True,
    )
    spec = _json(root / paths.SPEC, root, SpecFile, _SPEC_NEEDED)
    _log_environment(rec, spec)
    note("world/env")

    # --- cameras -----------------------------------------------------------------------
    for cam in cams:
        _log_camera(rec, root, cam, fps, stride, max_frames, run_dir, summary, note)

    # --- lasers ----------------------------------------------------------------------------
    for las in lasers:
        n = _log_laser(rec, root, las, fps, max_scans=3000 if max_frames is None else max_frames)
        summary.setdefault("scans_logged", 0)
        summary["scans_logged"] += n
        note(f"world/lasers/{las['name']}")

    # --- ground-plane truth --------------------------------------------------------------
    traj = read_trajectories(root).to_pandas()
    _log_ground_truth(rec, traj)
    note("world/truth")

    # --- luggage rings, owner distance, events --------------------------------------------
    has_plots = _log_truth_events(rec, root, traj, fps, note)
    note("events")
    if run_dir is not None:
        has_plots |= _log_run(rec, run_dir, fps, note)
    try:
        rec.save(str(rrd), default_blueprint=_blueprint(cams, has_plots))
    except (RuntimeError, OSError) as exc:
        raise VigilError(f"cannot write the recording ({exc})", file=rrd) from None
    summary["rrd"] = str(rrd)
    return summary


def _log_camera(
    rec: Any,
    root: Path,
    cam: str,
    fps: float,
    stride: int,
    max_frames: int | None,
    run_dir: Path | None,
    summary: dict[str, Any],
    note: Any,
) -> None:
    """Log camera ``cam``: its pose and intrinsics, every ``stride``-th image (at most
    ``max_frames``), the truth boxes and, with a run directory, the pipeline's tracks;
    counts logged images in ``summary["frames_logged"]``."""
    import rerun as rr

    from contracts.safe_open import read_dataset_bytes

    calib = _json(root / paths.calibration(cam), root, Calibration, ("R", "center_world"))
    R = np.asarray(calib["R"])
    rec.log(
        f"world/{cam}",
        rr.Transform3D(translation=calib["center_world"], mat3x3=R.T),
        static=True,
    )
    rec.log(
        f"world/{cam}",
        rr.Pinhole(
            image_from_camera=calib["K"],
            resolution=[calib["width"], calib["height"]],
            camera_xyz=rr.ViewCoordinates.RDF,
            image_plane_distance=1.5,
        ),
        static=True,
    )
    note(f"world/{cam}")
    frames = sorted((root / paths.frames_dir(cam)).glob("*.jpg"))[::stride]
    if max_frames is not None:
        frames = frames[:max_frames]
    if frames:
        idx = [int(f.stem) for f in frames]
        logged = progress.iterate(frames, f"view {cam}: images", len(frames), "frame")
        rec.send_columns(
            f"world/{cam}/image",
            indexes=[
                rr.TimeColumn("frame", sequence=idx),
                rr.TimeColumn("time", duration=np.asarray(idx) / fps),
            ],
            columns=rr.EncodedImage.columns(
                blob=[read_dataset_bytes(f, root) for f in logged],
                media_type=["image/jpeg"] * len(frames),
            ),
        )
        summary["frames_logged"] += len(frames)
        note(f"world/{cam}/image")
    boxes = root / paths.boxes(cam)
    if boxes.is_file():
        t = _parquet(boxes, root, "boxes")
        t = t[t.visible_px > 0]
        for oid, g in t.groupby("id"):
            cls = CLASS_PERSON if g["type"].iloc[0] == "person" else CLASS_LUGGAGE
            _send_boxes(
                rec,
                f"world/{cam}/image/truth/{oid}",
                g.frame.to_numpy(),
                fps,
                g[["vis_x0", "vis_y0", "vis_x1", "vis_y1"]].to_numpy(float),
                cls,
            )
        note(f"world/{cam}/image/truth")
    mot = run_dir / paths.mot_tracks(cam) if run_dir is not None else None
    if mot is not None and mot.is_file():
        _log_mot(rec, mot, f"world/{cam}/image/pipeline", fps, run_dir)
        note(f"world/{cam}/image/pipeline")


def _log_ground_truth(rec: Any, traj: Any) -> None:
    """Log the ground-plane truth: per object its position over time (frame and time
    indexes) and its whole path; luggage only while not carried."""
    import rerun as rr

    for oid, g in traj.groupby("id"):
        kind = g["type"].iloc[0]
        if kind == "luggage":
            g = g[g.carried_by.isna()]
            if g.empty:
                continue
        cls = CLASS_PERSON if kind == "person" else CLASS_LUGGAGE
        pos = np.stack([g.x, g.y, np.full(len(g), 0.05)], axis=1)
        rec.send_columns(
            f"world/truth/{oid}",
            indexes=[
                rr.TimeColumn("frame", sequence=g.frame.to_numpy()),
                rr.TimeColumn("time", duration=g.t.to_numpy()),
            ],
            columns=[
                *rr.Points3D.columns(positions=pos).partition([1] * len(pos)),
                *rr.Points3D.columns(class_ids=np.full(len(pos), cls)),
                *rr.Points3D.columns(radii=np.full(len(pos), 0.18 if cls == 1 else 0.25)),
            ],
        )
        rec.log(
            f"world/truth_paths/{oid}",
            rr.LineStrips3D([pos], class_ids=[cls], radii=0.02),
            static=True,
        )


def _log_truth_events(rec: Any, root: Path, traj: Any, fps: float, note: Any) -> bool:
    """Log luggage rings (2 m warning, 3 m alarm), owner distances, truth events and
    scripted activities; returns whether an owner-distance plot was logged."""
    import rerun as rr

    events = _json(root / paths.TRUTH_EVENTS, root, TruthEvents)
    has_plots = False
    persons = traj[traj.type == "person"]
    for lug in events.get("luggage", []):
        lid, xy, owner = lug["id"], tuple(lug["xy"]), lug.get("owner_id")
        drop = int(lug.get("drop_frame") or 0)
        rec.set_time("frame", sequence=drop)
        rec.log(
            f"world/luggage/{lid}/rings",
            rr.LineStrips3D(
                [_circle(xy, 2.0), _circle(xy, 3.0)],
                colors=[(255, 200, 0), (255, 60, 40)],
                labels=["2 m warning", "3 m alarm"],
                radii=0.03,
            ),
        )
        note(f"world/luggage/{lid}/rings")
        if owner is not None:
            o = persons[(persons.id == owner) & (persons.frame >= drop)]
            if not o.empty:
                d = np.hypot(o.x.to_numpy() - xy[0], o.y.to_numpy() - xy[1])
                rec.send_columns(
                    f"plots/owner_distance/{lid}",
                    indexes=[rr.TimeColumn("frame", sequence=o.frame.to_numpy())],
                    columns=rr.Scalars.columns(scalars=d),
                )
                has_plots = True
                note(f"plots/owner_distance/{lid}")
    for ev in events.get("events", []):
        rec.set_time("frame", sequence=int(ev["frame"]))
        rec.log(
            "events",
            rr.TextLog(
                f"truth {ev['type']}: luggage {ev['luggage_id']} (owner {ev['owner_id']})",
                level="WARN",
            ),
        )
    acts = root / paths.ACTIVITIES
    if acts.is_file():
        for a in _json(acts, root, Activities).get("activities", []):
            rec.set_time("frame", sequence=round(a["t_start"] * fps))
            rec.log(
                "events",
                rr.TextLog(
                    f"person {a['id']}: {a['label']} {a['t_start']:.1f}–{a['t_end']:.1f} s",
                    level="INFO",
                ),
            )
    return has_plots


def _label_colors(hit: np.ndarray) -> np.ndarray:
    """(N,) hit ids → (N, 3) uint8: background grey, nothing dark, each person its own hue."""
    out = np.empty((len(hit), 3), np.uint8)
    out[:] = (150, 150, 150)
    people = hit > 0
    hue = (hit[people].astype(np.int64) * 0.618034) % 1.0
    import colorsys

    lut = {h: colorsys.hsv_to_rgb(h, 0.85, 1.0) for h in np.unique(hue)}
    out[people] = np.array([lut[h] for h in hue]) * 255 if people.any() else out[people]
    return out


def _log_laser(rec: Any, root: Path, las: dict[str, Any], fps: float, max_scans: int) -> int:
    """Scans in the world frame, coloured by the per-beam truth label (subsampled in time so a
    3.5-h session stays a manageable recording); returns the number of scans logged."""
    import rerun as rr

    meta = _json(root / las.get("meta", paths.laser_meta(las["name"])), root, LaserMeta)
    pose = meta["pose"]
    n_total = int(meta.get("scans", las.get("scans", 0)) or 0)
    step = max(1, int(np.ceil(n_total / max_scans))) if n_total else 1
    angles = meta["angle_min"] + meta["angle_increment"] * np.arange(meta["n_beams"])
    c, s_ = np.cos(angles + pose["yaw"]), np.sin(angles + pose["yaw"])
    ts, pts, cols, lens = [], [], [], []
    k = 0
    from contracts.errors import VigilError
    from contracts.io import read_npz

    for chunk in meta["chunks"]:
        path = root / las["name"] / chunk["file"]
        try:
            z = read_npz(path, ("t", "ranges"), root=root)
        except VigilError:
            continue  # a missing or corrupt chunk (`vigil run` lists it): show the rest
        t, ranges = z["t"], z["ranges"]
        try:
            hit = read_npz(path, ("hit_id",), root=root)["hit_id"]
        except VigilError:
            hit = np.zeros(ranges.shape, np.int32)
        for i in range(len(t)):
            if (k + i) % step:
                continue
            r = ranges[i]
            ok = np.isfinite(r)
            xy = np.stack(
                [
                    pose["x"] + r[ok] * c[ok],
                    pose["y"] + r[ok] * s_[ok],
                    np.full(int(ok.sum()), pose["z"]),
                ],
                axis=1,
            )
            ts.append(float(t[i]))
            pts.append(xy)
            cols.append(_label_colors(hit[i][ok]))
            lens.append(len(xy))
        k += len(t)
    if not ts:
        return 0
    tt = np.asarray(ts)
    rec.log(
        f"world/lasers/{las['name']}/device",
        rr.Points3D(
            [[pose["x"], pose["y"], pose["z"]]],
            radii=0.08,
            colors=[(255, 0, 255)],
            labels=[las["name"]],
        ),
        static=True,
    )
    rec.send_columns(
        f"world/lasers/{las['name']}/scan",
        indexes=[
            rr.TimeColumn("frame", sequence=np.round(tt * fps).astype(np.int64)),
            rr.TimeColumn("time", duration=tt),
        ],
        columns=[
            *rr.Points3D.columns(
                positions=np.concatenate(pts), colors=np.concatenate(cols)
            ).partition(lens)
        ],
    )
    return len(ts)


def _send_boxes(
    rec: Any, entity: str, frames: np.ndarray, fps: float, xyxy: np.ndarray, cls: int
) -> None:
    import rerun as rr

    centers = (xyxy[:, :2] + xyxy[:, 2:]) / 2
    half = (xyxy[:, 2:] - xyxy[:, :2]) / 2
    rec.send_columns(
        entity,
        indexes=[
            rr.TimeColumn("frame", sequence=frames),
            rr.TimeColumn("time", duration=frames / fps),
        ],
        columns=rr.Boxes2D.columns(
            centers=centers, half_sizes=half, class_ids=np.full(len(frames), cls)
        ),
    )


def _log_mot(rec: Any, path: Path, entity: str, fps: float, run_dir: Path) -> None:
    """Pipeline boxes from a MOTChallenge file (1-based frames)."""
    from contracts.safe_open import dataset_file

    try:
        rows = np.loadtxt(dataset_file(path, run_dir), delimiter=",", ndmin=2)
    except ValueError as exc:
        raise VigilError(f"not a MOTChallenge file ({exc})", file=path) from None
    if rows.size == 0:
        return
    kinds: dict[int, int] = {}
    ground = run_dir / paths.TRACKS_GROUND
    if ground.is_file():
        g = _parquet(ground, run_dir, "tracks_ground")
        kinds = {
            int(i): (CLASS_LUGGAGE if str(k) == "luggage" else CLASS_PERSON)
            for i, k in zip(g["id"], g["type"], strict=True)
        }
    for tid in np.unique(rows[:, 1]).astype(int):
        r = rows[rows[:, 1] == tid]
        xyxy = np.stack([r[:, 2], r[:, 3], r[:, 2] + r[:, 4], r[:, 3] + r[:, 5]], axis=1)
        _send_boxes(
            rec, f"{entity}/{tid}", r[:, 0].astype(int) - 1, fps, xyxy, kinds.get(tid, CLASS_PERSON)
        )


def _log_run(rec: Any, run_dir: Path, fps: float, note: Any) -> bool:
    """Pipeline ground tracks, events and probabilities of a run directory."""
    import rerun as rr

    plots = False
    ground = run_dir / paths.TRACKS_GROUND
    if ground.is_file():
        g = _parquet(ground, run_dir, "tracks_ground")
        for tid, tr in g.groupby("id"):
            cls = CLASS_LUGGAGE if str(tr["type"].iloc[0]) == "luggage" else CLASS_PERSON
            pos = np.stack([tr.x, tr.y, np.full(len(tr), 0.1)], axis=1)
            rec.send_columns(
                f"world/pipeline/{tid}",
                indexes=[rr.TimeColumn("frame", sequence=tr.frame.to_numpy())],
                columns=[
                    *rr.Points3D.columns(positions=pos).partition([1] * len(pos)),
                    *rr.Points3D.columns(class_ids=np.full(len(pos), cls)),
                ],
            )
        note("world/pipeline")
    ev_path = run_dir / paths.EVENTS
    if ev_path.is_file():
        for ev in _json(ev_path, run_dir, EventsReport).get("events", []):
            rec.set_time("frame", sequence=int(ev["frame"]))
            rec.log(
                "events",
                rr.TextLog(f"pipeline {ev['type']}: luggage {ev['luggage_id']}", level="ERROR"),
            )
    post = run_dir / paths.POSTERIORS
    if post.is_file():
        t = _parquet(post, run_dir, "posteriors")
        if {"frame", "model", "luggage_id", "human_id", "posterior"} <= set(t.columns):
            for (model, lid, hid), grp in t.groupby(["model", "luggage_id", "human_id"]):
                grp = grp.sort_values("frame")
                rec.send_columns(
                    f"plots/{model}/luggage_{lid}_person_{hid}",
                    indexes=[rr.TimeColumn("frame", sequence=grp.frame.to_numpy())],
                    columns=rr.Scalars.columns(scalars=grp.posterior.to_numpy(float)),
                )
                plots = True
            note("plots")
    return plots


def _log_environment(rec: Any, spec: dict[str, Any]) -> None:
    import rerun as rr

    env = spec.get("environment")
    if not env:
        raise VigilError("spec.json has no environment", field="environment")
    f = env["floor"]
    outline = np.array(
        [
            [f["x_min"], f["y_min"], 0],
            [f["x_max"], f["y_min"], 0],
            [f["x_max"], f["y_max"], 0],
            [f["x_min"], f["y_max"], 0],
            [f["x_min"], f["y_min"], 0],
        ],
        float,
    )
    rec.log("world/env/floor", rr.LineStrips3D([outline], colors=[(150, 150, 150)]), static=True)
    props = env.get("props", [])
    if props:
        centers = [
            [p["center"][0], p["center"][1], p.get("elevation", 0) + p["size"][2] / 2]
            for p in props
        ]
        rec.log(
            "world/env/props",
            rr.Boxes3D(
                centers=centers,
                sizes=[p["size"] for p in props],
                rotation_axis_angles=[
                    rr.RotationAxisAngle(axis=[0, 0, 1], degrees=p.get("yaw_deg", 0.0))
                    for p in props
                ],
                colors=[p.get("color", (170, 170, 170)) for p in props],
                labels=[p["kind"] for p in props],
            ),
            static=True,
        )
