"""Write a rerun recording (.rrd) of a dataset, and of a run directory's outputs if given.

Entity layout (one entity per track — rerun has no track-id component):

* ``world`` — z-up world frame; ``world/env`` floor outline and props (static).
* ``world/<cam>`` — the calibrated camera (Transform3D + Pinhole, static);
  ``world/<cam>/image`` the JPEG frames, ``…/image/mask`` the instance mask (a
  SegmentationImage; class id = object id, labels and colours from an AnnotationContext),
  ``…/image/truth/<id>`` truth boxes (visible extent) and ``…/image/pipeline/<id>``
  pipeline boxes. Images, masks and boxes are all logged on the same frames (every
  ``stride``-th, at most ``max_frames``).
* ``world/truth/<id>`` and ``world/pipeline/<id>``: per track ``…/pos`` its position
  (labelled point) and ``…/path`` the path so far (a line strip that grows with time).
* ``world/lasers/<name>/truth`` and ``…/pipeline`` the scans coloured by truth id and by
  pipeline track (:mod:`bench.rerun_laser`); ``…/device`` the laser (static).
* ``world/luggage/<id>/rings``, ``plots/posteriors/…``, ``plots/distances/…``, ``events/…``:
  :mod:`bench.rerun_events`.

Every track entity is cleared (recursive ``rr.Clear``) at the first frame of its grid
after each of its segments, so ended tracks leave nothing on screen
(:mod:`bench.rerun_tracks`). Colours and labels: :mod:`bench.rerun_style` (truth ids bright,
pipeline tracks darker, a pipeline bag matched to a truth bag in that bag's colour and
labelled with its id). Default blueprint: :mod:`bench.rerun_blueprint`.

Timelines: ``frame`` (sequence; camera frames at the camera's fps, or simulation ticks at
``tick_hz`` for laser datasets) and ``time`` (duration, s). Bulk data goes through
``rr.send_columns``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from bench.rerun_events import log_activities, log_events, log_posteriors, log_truth_luggage
from bench.rerun_style import Ties, id_color, pipeline_label, truth_label
from bench.rerun_tracks import indexes, send_boxes, send_ground_track
from contracts import paths, progress
from contracts.errors import VigilError
from contracts.io import read_json, read_model, read_table, read_trajectories
from contracts.models import (
    Activities,
    Calibration,
    EventsReport,
    RunDoc,
    SpecFile,
    TruthEvents,
)

__all__ = ["RRD_MAGIC", "check_rrd_target", "write_recording"]

#: spec.json fields the viewer needs (the floor outline)
_SPEC_NEEDED = ("environment", "floor", "x_min", "x_max", "y_min", "y_max")

#: the first bytes of a rerun recording file (``RRF2`` since rerun 0.10)
RRD_MAGIC = (b"RRF2", b"RRF0", b"RRIS")
#: images and masks are sent to the recording in batches of this many frames
_BATCH = 64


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


class _Run:
    """What the recording needs of a run directory (all optional but ``dir``)."""

    def __init__(self, run_dir: Path, truth_events: dict[str, Any], fps: float):
        self.dir = run_dir
        g = run_dir / paths.TRACKS_GROUND
        self.ground = _parquet(g, run_dir, "tracks_ground") if g.is_file() else None
        if self.ground is not None:
            # the laser pipeline's steps run at the scan rate: index everything by time
            self.ground["frame"] = np.round(self.ground.t.to_numpy(float) * fps).astype(np.int64)
        ev = run_dir / paths.EVENTS
        self.events = _json(ev, run_dir, EventsReport) if ev.is_file() else None
        p = run_dir / paths.POSTERIORS
        self.posteriors = _parquet(p, run_dir, "posteriors") if p.is_file() else None
        self.ties = Ties.from_reports(self.events, truth_events)
        self.kinds: dict[int, str] = {}
        if self.ground is not None:
            self.kinds = {
                int(i): "luggage" if str(k) == "luggage" else "person"
                for i, k in zip(self.ground["id"], self.ground["type"], strict=True)
            }


class _Summary(dict):
    """The summary :func:`write_recording` returns (a plain dict, JSON-able)."""

    def note(self, entity: str) -> None:
        if entity not in self["entities"]:
            self["entities"].append(entity)

    def cleared(self, entity: str, frames: list[int]) -> None:
        self["clears"].setdefault(entity, []).extend(frames)


def write_recording(
    path: str | Path, rrd: str | Path, stride: int = 1, max_frames: int | None = None
) -> dict[str, Any]:
    """Write ``rrd`` for a dataset directory or a run directory (``run.json`` names its dataset).

    Args:
        stride: log every ``stride``-th camera frame: image, mask and boxes alike.
        max_frames: stop logging camera frames after this many (lasers: at most this
            many scans each, else 3000).

    Returns:
        a summary: ``entities`` (groups logged), ``frames_logged`` (images),
        ``image_frames`` / ``box_frames`` per camera (frame indices), ``clears`` (entity →
        frames at which it was cleared), ``scans_logged`` (lasers), ``rrd``.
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
    rec = rr.RecordingStream("vigil", recording_id=f"{manifest['scenario']}-{manifest['seed']}")
    # stream to a hidden partial file (a recording held in memory until the end would
    # hold every decoded mask: gigabytes for a 2-minute clip), renamed when complete
    from contracts.outputs import clean_stale_siblings

    clean_stale_siblings(rrd, ("partial",))
    partial = rrd.parent / f".{rrd.name}.partial-{os.getpid()}"
    try:
        rec.save(str(partial))
        summary = _log_everything(rec, root, run_dir, manifest, stride, max_frames)
        rec.flush()
        rec.disconnect()  # closes the file sink (writes the footer)
        os.replace(partial, rrd)
    except (RuntimeError, OSError) as exc:
        partial.unlink(missing_ok=True)
        raise VigilError(f"cannot write the recording ({exc})", file=rrd) from None
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    summary["rrd"] = str(rrd)
    return summary


def _log_everything(
    rec: Any,
    root: Path,
    run_dir: Path | None,
    manifest: dict[str, Any],
    stride: int,
    max_frames: int | None,
) -> dict[str, Any]:
    """Log the dataset ``root`` (and run ``run_dir``) into ``rec`` and send the default
    blueprint; returns the summary of :func:`write_recording`."""
    import rerun as rr

    cams = [s["name"] for s in manifest["sensors"] if s.get("type") == "camera"]
    lasers = [s for s in manifest["sensors"] if s.get("type") == "laser"]
    cam_fps = [float(s["fps"]) for s in manifest["sensors"] if s.get("type") == "camera"]
    fps = cam_fps[0] if cam_fps else float(manifest.get("tick_hz", 25.0))
    summary = _Summary(
        entities=[], frames_logged=0, image_frames={}, box_frames={}, clears={}, scans_logged=0
    )

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    spec = _json(root / paths.SPEC, root, SpecFile, _SPEC_NEEDED)
    floor = _log_environment(rec, spec)
    summary.note("world/env")
    truth_events = _json(root / paths.TRUTH_EVENTS, root, TruthEvents)
    run = _Run(run_dir, truth_events, fps) if run_dir is not None else None
    traj = read_trajectories(root).to_pandas()

    for cam in cams:
        _log_camera(rec, root, cam, fps, stride, max_frames, run, traj, summary)
    for las in lasers:
        cap = 3000 if max_frames is None else max_frames
        ground = run.ground if run is not None and run.ground is not None else None
        from bench.rerun_laser import log_laser

        summary["scans_logged"] += log_laser(rec, root, las, fps, cap, ground)
        summary.note(f"world/lasers/{las['name']}")

    _log_ground_truth(rec, traj, fps, summary)
    if run is not None:
        _log_pipeline_ground(rec, run, fps, summary)

    plots = log_truth_luggage(rec, truth_events, traj, fps)
    has_distances = any(p.startswith("plots/distances") for p in plots)
    has_posteriors = False
    log_events(rec, truth_events.get("events", []), "truth", fps)
    acts = root / paths.ACTIVITIES
    if acts.is_file():
        log_activities(rec, _json(acts, root, Activities).get("activities", []), fps)
    if run is not None:
        if run.events is not None:
            log_events(rec, run.events.get("events", []), "pipeline", fps, run.ties)
        if run.posteriors is not None and len(run.posteriors):
            more = log_posteriors(rec, run.posteriors, run.ground, run.ties, fps)
            has_posteriors = any(p.startswith("plots/posteriors") for p in more)
            has_distances |= any(p.startswith("plots/distances") for p in more)
            plots += more
    for p in plots:
        summary.note(p)
    summary.note("events")

    from bench.rerun_blueprint import blueprint

    bp = blueprint(
        [c for c in cams if summary["image_frames"].get(c)],  # a truth-only dataset: no 2-D
        [las["name"] for las in lasers],
        floor,
        fps,
        has_run=run is not None,
        has_posteriors=has_posteriors,
        has_distances=has_distances,
    )
    rec.send_blueprint(bp, make_active=True, make_default=True)
    summary["fps"] = fps
    return dict(summary)


def _batches(items: list[Any], n: int = _BATCH) -> Iterator[list[Any]]:
    for i in range(0, len(items), n):
        yield items[i : i + n]


def _log_camera(
    rec: Any,
    root: Path,
    cam: str,
    fps: float,
    stride: int,
    max_frames: int | None,
    run: _Run | None,
    traj: Any,
    summary: _Summary,
) -> None:
    """Log camera ``cam``: pose and intrinsics, and on every ``stride``-th frame (at most
    ``max_frames``) its image, instance mask, truth boxes and, with a run, pipeline boxes."""
    import rerun as rr

    needed = ("R", "center_world", "K", "width", "height")
    calib = _json(root / paths.calibration(cam), root, Calibration, needed)
    rec.log(
        f"world/{cam}",
        rr.Transform3D(translation=calib["center_world"], mat3x3=np.asarray(calib["R"]).T),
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
    summary.note(f"world/{cam}")
    frames = sorted((root / paths.frames_dir(cam)).glob("*.jpg"))[::stride]
    if max_frames is not None:
        frames = frames[:max_frames]
    idx = [int(f.stem) for f in frames]
    summary["image_frames"][cam] = idx
    _log_images(rec, root, cam, frames, fps)
    summary["frames_logged"] += len(frames)
    if frames:
        summary.note(f"world/{cam}/image")
    if _log_masks(rec, root, cam, idx, fps, traj, (int(calib["width"]), int(calib["height"]))):
        summary.note(f"world/{cam}/image/mask")
    keep = set(idx)
    box_frames: set[int] = set()
    boxes = root / paths.boxes(cam)
    if boxes.is_file():
        t = _parquet(boxes, root, "boxes")
        t = t[(t.visible_px > 0) & t.frame.isin(keep)].sort_values("frame")
        for oid, g in t.groupby("id"):
            oid = int(oid)
            ent = f"world/{cam}/image/truth/{oid}"
            f = g.frame.to_numpy()
            box_frames.update(int(x) for x in f)
            xyxy = g[["vis_x0", "vis_y0", "vis_x1", "vis_y1"]].to_numpy(float)
            lab = truth_label(oid, str(g["type"].iloc[0]))
            summary.cleared(ent, send_boxes(rec, ent, f, xyxy, fps, stride, lab, id_color(oid)))
        summary.note(f"world/{cam}/image/truth")
    mot = run.dir / paths.mot_tracks(cam) if run is not None else None
    if run is not None and mot is not None and mot.is_file():
        box_frames |= _log_mot(
            rec, mot, f"world/{cam}/image/pipeline", fps, stride, keep, run, summary
        )
        summary.note(f"world/{cam}/image/pipeline")
    summary["box_frames"][cam] = sorted(box_frames)


def _log_images(rec: Any, root: Path, cam: str, frames: list[Path], fps: float) -> None:
    """The JPEG ``frames`` of camera ``cam``, sent in batches."""
    import rerun as rr

    from contracts.safe_open import read_dataset_bytes

    if not frames:
        return
    with progress.task(f"view {cam}: images", len(frames), "frame") as bar:
        for batch in _batches(frames):
            rec.send_columns(
                f"world/{cam}/image",
                indexes=indexes(np.array([int(f.stem) for f in batch]), fps),
                columns=rr.EncodedImage.columns(
                    blob=[read_dataset_bytes(f, root) for f in batch],
                    media_type=["image/jpeg"] * len(batch),
                ),
            )
            bar.advance(len(batch))


def _log_masks(
    rec: Any, root: Path, cam: str, idx: list[int], fps: float, traj: Any, size: tuple[int, int]
) -> bool:
    """Instance masks of frames ``idx`` (``size`` = (width, height) px) as a
    SegmentationImage (class id = object id), with an AnnotationContext naming and
    colouring every object; False if there are none.

    Raises:
        VigilError: a mask that is not a one-channel PNG of the camera's size.
    """
    import rerun as rr

    have = [i for i in idx if os.path.lexists(root / paths.mask(cam, i))]
    if not have:
        return False
    ent = f"world/{cam}/image/mask"
    objs = traj[["id", "type"]].drop_duplicates("id").sort_values("id")
    rec.log(
        ent,
        rr.AnnotationContext(
            [(0, "background", (0, 0, 0, 0))]
            + [
                (int(i), truth_label(int(i), str(k)), id_color(int(i)))
                for i, k in zip(objs["id"], objs["type"], strict=True)
            ]
        ),
        static=True,
    )
    rec.log(ent, rr.SegmentationImage.from_fields(opacity=0.45), static=True)
    width, height = size
    fmt = rr.components.ImageFormat(width=width, height=height, channel_datatype="U16")
    with progress.task(f"view {cam}: masks", len(have), "frame") as bar:
        for batch in _batches(have):
            masks = [_read_mask(root, cam, i, size) for i in batch]
            rec.send_columns(
                ent,
                indexes=indexes(np.array(batch), fps),
                columns=rr.SegmentationImage.columns(
                    buffer=[m.tobytes() for m in masks], format=[fmt] * len(masks)
                ),
            )
            bar.advance(len(batch))
    return True


def _read_mask(root: Path, cam: str, frame: int, size: tuple[int, int]) -> np.ndarray:
    """The (height, width) uint16 instance mask of ``frame``, checked."""
    import io

    from PIL import Image

    from contracts.safe_open import read_dataset_bytes

    width, height = size
    mpath = root / paths.mask(cam, frame)
    try:
        with Image.open(io.BytesIO(read_dataset_bytes(mpath, root))) as im:
            m = np.asarray(im, dtype=np.uint16)
    except (OSError, ValueError) as exc:  # PIL: UnidentifiedImageError, truncated
        raise VigilError(f"not a PNG instance mask ({exc})", file=mpath) from None
    if m.shape != (height, width):
        raise VigilError(
            f"mask is {m.shape[::-1]} px, expected {width}×{height} (one channel)", file=mpath
        )
    return m


def _log_ground_truth(rec: Any, traj: Any, fps: float, summary: _Summary) -> None:
    """Truth on the floor: per person and per bag (only while not carried) its position and
    growing path, cleared when it leaves (or the bag is picked up)."""
    for oid, g in traj.groupby("id"):
        kind = str(g["type"].iloc[0])
        if kind == "luggage":
            g = g[g.carried_by.isna()]
            if g.empty:
                continue
        g = g.sort_values("frame")
        pos = np.stack([g.x, g.y, np.full(len(g), 0.05)], axis=1)
        ent = f"world/truth/{int(oid)}"
        cleared = send_ground_track(
            rec,
            ent,
            g.frame.to_numpy(),
            pos,
            fps,
            truth_label(int(oid), kind),
            id_color(int(oid)),
            0.18 if kind == "person" else 0.25,
        )
        summary.cleared(ent, cleared)
    summary.note("world/truth")


def _log_pipeline_ground(rec: Any, run: _Run, fps: float, summary: _Summary) -> None:
    """The run's ground tracks, like the truth's (labels and colours: :func:`Ties.color`)."""
    if run.ground is None:
        return
    for tid, tr in run.ground.groupby("id"):
        tid = int(tid)
        kind = run.kinds.get(tid, "person")
        tr = tr.sort_values("frame").drop_duplicates("frame")
        pos = np.stack([tr.x, tr.y, np.full(len(tr), 0.1)], axis=1)
        ent = f"world/pipeline/{tid}"
        cleared = send_ground_track(
            rec,
            ent,
            tr.frame.to_numpy(),
            pos,
            fps,
            pipeline_label(tid, kind, run.ties),
            run.ties.color(tid, kind),
            0.18 if kind == "person" else 0.25,
        )
        summary.cleared(ent, cleared)
    summary.note("world/pipeline")


def _log_mot(
    rec: Any,
    path: Path,
    entity: str,
    fps: float,
    stride: int,
    keep: set[int],
    run: _Run,
    summary: _Summary,
) -> set[int]:
    """Pipeline boxes from a MOTChallenge file (1-based frames) on the frames ``keep``;
    returns the frames with a box."""
    import warnings

    from contracts.safe_open import dataset_file

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # an empty file: no tracks
            rows = np.loadtxt(dataset_file(path, run.dir), delimiter=",", ndmin=2)
    except ValueError as exc:
        raise VigilError(f"not a MOTChallenge file ({exc})", file=path) from None
    if rows.size == 0:
        return set()
    rows = rows[np.isin(rows[:, 0].astype(np.int64) - 1, np.fromiter(keep, np.int64, len(keep)))]
    out: set[int] = set()
    for tid in np.unique(rows[:, 1]).astype(int):
        r = rows[rows[:, 1] == tid]
        r = r[np.argsort(r[:, 0], kind="stable")]
        f = r[:, 0].astype(np.int64) - 1
        out.update(int(x) for x in f)
        xyxy = np.stack([r[:, 2], r[:, 3], r[:, 2] + r[:, 4], r[:, 3] + r[:, 5]], axis=1)
        kind = run.kinds.get(int(tid), "person")
        ent = f"{entity}/{tid}"
        lab = pipeline_label(int(tid), kind, run.ties)
        col = run.ties.color(int(tid), kind)
        summary.cleared(ent, send_boxes(rec, ent, f, xyxy, fps, stride, lab, col))
    return out


def _log_environment(rec: Any, spec: dict[str, Any]) -> dict[str, float]:
    """Floor outline and props (static); returns the floor rectangle (world m)."""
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
    return {k: float(f[k]) for k in ("x_min", "x_max", "y_min", "y_max")}
