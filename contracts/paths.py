"""Every file template of a vigil dataset and of a run directory, in one module.

Templates are relative POSIX paths (the form the manifest lists them in); join them to
a directory with ``root / paths.X`` or the helpers below. Frame and mask indices are
0-based and zero-padded to 6 digits, laser chunk indices to 4 digits. The formats of
the files are documented in ``docs/formats.md`` (written by ``python -m contracts.docs``).

Dataset directory (``vigil generate``)::

    manifest.json                 written last; sha256 of every other file
    spec.json                     the resolved scenario spec
    truth/trajectories.parquet    one row per object per tick
    truth/boxes_<cam>.parquet     per frame and object in view of camera <cam>
    truth/objects.json, events.json, activities.json, interactions.json, anomalies.json
    <cam>/calibration.json        pinhole + OpenCV distortion, world → camera
    <cam>/frames/NNNNNN.jpg       frame NNNNNN (0-based)
    <cam>/masks/NNNNNN.png        16-bit instance mask of frame NNNNNN
    <laser>/meta.json             LaserScan-shaped metadata and the chunk list
    <laser>/scans-NNNN.npz        chunk NNNN of scans

Run directory (``vigil run`` / ``vigil score``)::

    run.json, timing.json, scores.json
    tracks_ground.parquet         ground-plane tracks (video and laser pipelines)
    <cam>/tracks.txt              MOTChallenge image tracks of camera <cam>
    events.json, events_no_context.json, posteriors.parquet   (video: event layer)
    registration.json, activity.json                          (laser)

Bench directory (``vigil bench SUITE --out DIR``; only what vigil reads back)::

    results.json                      every cell's record, written when the run ends
    cells/<cell>/scores.json          a finished cell's scores (+ cell block), run/ its run
    datasets/<key>/                   a cached dataset (as above), key = content hash
    datasets/<key>.generation.json    its generation time, beside it (not in it)

External results (``vigil score DATASET --results OUT``)::

    <cam>/tracks.txt, ground.csv, events.json, laser_tracks.csv
"""

from __future__ import annotations

from pathlib import Path

# --- dataset -------------------------------------------------------------------------

MANIFEST = "manifest.json"
SPEC = "spec.json"
TRUTH_DIR = "truth"
TRAJECTORIES = "truth/trajectories.parquet"
OBJECTS = "truth/objects.json"
TRUTH_EVENTS = "truth/events.json"
ACTIVITIES = "truth/activities.json"
INTERACTIONS = "truth/interactions.json"
ANOMALIES = "truth/anomalies.json"
FRAME_DIGITS = 6
CHUNK_DIGITS = 4

# --- run directory ---------------------------------------------------------------------

RUN = "run.json"
#: marker of a run directory being written (before its ``run.json``), for ``--force``
RUN_MARKER = ".vigil-run"
TIMING = "timing.json"
SCORES = "scores.json"
TRACKS_GROUND = "tracks_ground.parquet"
EVENTS = "events.json"
EVENTS_NO_CONTEXT = "events_no_context.json"
POSTERIORS = "posteriors.parquet"
REGISTRATION = "registration.json"
ACTIVITY = "activity.json"

# --- bench directory (``vigil bench --out DIR``) ------------------------------------------

BENCH_RESULTS = "results.json"
BENCH_DATASETS = "datasets"


def bench_dataset(key: str) -> str:
    """``datasets/<key>``: the cached dataset of content hash ``key`` in a bench directory."""
    return f"{BENCH_DATASETS}/{key}"


def generation_record(key: str) -> str:
    """``datasets/<key>.generation.json``: the generation time of cached dataset ``key``,
    beside the dataset (not in it: its manifest stays byte-identical across runs)."""
    return f"{BENCH_DATASETS}/{key}.generation.json"


# --- external results (another method's output, scored against a dataset) ---------------

RESULT_GROUND = "ground.csv"
RESULT_EVENTS = "events.json"
RESULT_LASER_TRACKS = "laser_tracks.csv"


def boxes(camera: str) -> str:
    """``truth/boxes_<camera>.parquet``: box truth of one camera."""
    return f"truth/boxes_{camera}.parquet"


def calibration(camera: str) -> str:
    """``<camera>/calibration.json``."""
    return f"{camera}/calibration.json"


def frames_dir(camera: str) -> str:
    """``<camera>/frames``: the directory of a camera's JPEG frames."""
    return f"{camera}/frames"


def masks_dir(camera: str) -> str:
    """``<camera>/masks``: the directory of a camera's instance masks."""
    return f"{camera}/masks"


def frame_name(index: int) -> str:
    """File name of frame ``index`` (0-based): ``NNNNNN.jpg``."""
    return f"{index:0{FRAME_DIGITS}d}.jpg"


def mask_name(index: int) -> str:
    """File name of the mask of frame ``index`` (0-based): ``NNNNNN.png``."""
    return f"{index:0{FRAME_DIGITS}d}.png"


def frame(camera: str, index: int) -> str:
    """``<camera>/frames/NNNNNN.jpg`` of frame ``index`` (0-based)."""
    return f"{frames_dir(camera)}/{frame_name(index)}"


def mask(camera: str, index: int) -> str:
    """``<camera>/masks/NNNNNN.png`` of frame ``index`` (0-based)."""
    return f"{masks_dir(camera)}/{mask_name(index)}"


def laser_meta(laser: str) -> str:
    """``<laser>/meta.json``."""
    return f"{laser}/meta.json"


def laser_chunk_name(index: int) -> str:
    """File name of scan chunk ``index`` (0-based) inside a laser's directory."""
    return f"scans-{index:0{CHUNK_DIGITS}d}.npz"


def laser_chunk(laser: str, index: int) -> str:
    """``<laser>/scans-NNNN.npz`` of chunk ``index`` (0-based)."""
    return f"{laser}/{laser_chunk_name(index)}"


def mot_tracks(camera: str) -> str:
    """``<camera>/tracks.txt``: MOTChallenge tracks of a camera in a run directory."""
    return f"{camera}/tracks.txt"


def at(root: str | Path, rel: str) -> Path:
    """``root / rel`` as a :class:`~pathlib.Path` (``rel`` is one of the templates)."""
    return Path(root) / rel
