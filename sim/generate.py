"""Generate a dataset: simulate a scenario, render its sensors, write exact truth.

Truth written (all from simulator state):

* ``truth/trajectories.parquet`` — one row per object per tick: ``t`` (s), ``frame``
  (camera frame at the first camera's fps, else the tick), ``id``, ``type``
  (``person``/``luggage``), ``x``, ``y``, ``z`` (world m), ``heading`` (rad),
  ``speed`` (m/s), ``posture``, ``activity``, ``carried_by`` and ``owner`` (ids; null
  when not applicable).
* ``truth/objects.json`` — appearance, size, ownership of every object.
* ``truth/events.json`` — PETS left-luggage truth (see :mod:`sim.truth_events`).
* ``truth/boxes_<cam>.parquet`` (rendered runs) — per frame and visible object: the
  full-extent box (projection of the whole body, clipped to the image), the
  visible box and pixel count from the instance mask, and the visible fraction.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from scenarios.spec import ScenarioSpec, spec_to_dict
from sim.camera import PinholeCamera
from sim.dataset import DatasetWriter, software_versions
from sim.simulate import Simulation, TickState
from sim.truth_events import events_document, luggage_truth

ProgressFn = Callable[[int, int], None]


def write_parquet(
    writer: DatasetWriter, rel: str, columns: dict[str, Any], schema: pa.Schema
) -> None:
    table = pa.table(columns, schema=schema)
    pq.write_table(table, writer.path(rel), compression="zstd")


TRAJ_SCHEMA = pa.schema(
    [
        ("t", pa.float64()),
        ("frame", pa.int32()),
        ("id", pa.int32()),
        ("type", pa.string()),
        ("x", pa.float64()),
        ("y", pa.float64()),
        ("z", pa.float64()),
        ("heading", pa.float64()),
        ("speed", pa.float64()),
        ("posture", pa.string()),
        ("activity", pa.string()),
        ("carried_by", pa.int32()),
        ("owner", pa.int32()),
    ]
)

BOX_SCHEMA = pa.schema(
    [
        ("frame", pa.int32()),
        ("id", pa.int32()),
        ("type", pa.string()),
        ("full_x0", pa.float32()),
        ("full_y0", pa.float32()),
        ("full_x1", pa.float32()),
        ("full_y1", pa.float32()),
        ("vis_x0", pa.int32()),
        ("vis_y0", pa.int32()),
        ("vis_x1", pa.int32()),
        ("vis_y1", pa.int32()),
        ("visible_px", pa.int32()),
        ("silhouette_px", pa.int32()),
        ("visible_fraction", pa.float32()),
    ]
)


class _Trajectories:
    def __init__(self) -> None:
        self.cols: dict[str, list[Any]] = {f.name: [] for f in TRAJ_SCHEMA}

    def add(self, state: TickState, frame: int, owner: dict[int, int]) -> None:
        c = self.cols
        for p in state.persons:
            for k, v in (
                ("t", state.t),
                ("frame", frame),
                ("id", p.id),
                ("type", "person"),
                ("x", p.x),
                ("y", p.y),
                ("z", 0.0),
                ("heading", p.heading),
                ("speed", p.speed),
                ("posture", p.posture),
                ("activity", p.activity),
                ("carried_by", None),
                ("owner", None),
            ):
                c[k].append(v)
        for lg in state.luggage:
            T = lg.pose
            yaw = float(np.arctan2(T[1, 0], T[0, 0]))
            for k, v in (
                ("t", state.t),
                ("frame", frame),
                ("id", lg.id),
                ("type", "luggage"),
                ("x", float(T[0, 3])),
                ("y", float(T[1, 3])),
                ("z", float(T[2, 3])),
                ("heading", yaw),
                ("speed", 0.0),
                ("posture", "carried" if lg.carried_by is not None else "on_floor"),
                ("activity", ""),
                ("carried_by", lg.carried_by),
                ("owner", owner.get(lg.id)),
            ):
                c[k].append(v)


def generate(
    spec: ScenarioSpec,
    out: str | Path,
    seed: int = 0,
    duration: float | None = None,
    render: bool = True,
    force: bool = False,
    spec_source: str = "",
    progress: ProgressFn | None = None,
    workers: int = 1,
) -> tuple[Path, dict[str, Any]]:
    """Simulate ``spec`` with ``seed`` and write the dataset to ``out`` atomically.

    ``workers`` camera-rendering processes (1 = in this process); the output does not
    depend on it.

    Returns:
        (dataset path, timing/summary dict).
    """
    t_start = time.perf_counter()
    cams = [PinholeCamera.from_spec(c) for c in spec.sensors.cameras]
    sim = Simulation(spec, seed=seed, duration=duration, pose_people=render)
    fps = cams[0].fps if cams else spec.tick_hz
    timing: dict[str, float] = {"simulate_s": 0.0, "render_s": 0.0, "encode_s": 0.0}
    with DatasetWriter(out, force=force) as w:
        pool = None
        if render and cams:
            from sim.camera_job import CameraPool

            pool = CameraPool(spec, seed, duration, w.tmp, workers=workers)
        traj = _Trajectories()
        owner = sim.compiled.initial_carrier
        n = sim.n_ticks
        t0 = time.perf_counter()
        try:
            for state in sim.ticks():
                frame = round(state.t * fps)
                traj.add(state, frame, owner)
                timing["simulate_s"] += time.perf_counter() - t0
                if pool is not None:
                    pool.submit(state)
                if progress is not None:
                    progress(state.tick + 1, n)
                t0 = time.perf_counter()
            if pool is not None:
                pool.finish()
                timing.update(pool.timing)
        except BaseException:
            if pool is not None:
                pool.abort()
            raise
        box_rows = pool.rows if pool is not None else [{} for _ in cams]
        frames_done = pool.frames_done if pool is not None else [0 for _ in cams]

        cols = traj.cols
        write_parquet(w, "truth/trajectories.parquet", cols, TRAJ_SCHEMA)
        for ci, cam in enumerate(cams):
            w.write_json(f"{cam.name}/calibration.json", cam.to_dict())
            if render:
                write_parquet(w, f"truth/boxes_{cam.name}.parquet", box_rows[ci], BOX_SCHEMA)
        w.write_json("truth/objects.json", {"objects": sim.object_table()})
        w.write_json("truth/activities.json", _activities(sim))
        events = _events(sim, cols, fps)
        w.write_json("truth/events.json", events)
        w.write_json("spec.json", spec_to_dict(spec))
        sensors = [
            {
                "name": c.name,
                "type": "camera",
                "width": c.width,
                "height": c.height,
                "fps": c.fps,
                "frames": frames_done[i] if render else 0,
                "calibration": f"{c.name}/calibration.json",
            }
            for i, c in enumerate(cams)
        ]
        timing["total_s"] = time.perf_counter() - t_start
        manifest = {
            "scenario": spec.name,
            "description": spec.description,
            "seed": int(seed),
            "jittered": sim.jittered,
            "duration_s": sim.duration,
            "tick_hz": spec.tick_hz,
            "ticks": n,
            "rendered": render,
            "sensors": sensors,
            "spec_source": spec_source,
            "software": software_versions(),
        }
        path = w.commit(manifest)
    summary = {"timing": timing, "ticks": n, "frames": frames_done, "events": events}
    return path, summary


def _activities(sim: Simulation) -> dict[str, Any]:
    acts = []
    for aid, track in sorted(sim.compiled.tracks.items()):
        end = min(track.t_exit, sim.duration)
        for t0, t1, label in track.activities:
            if t0 >= end:
                continue
            acts.append(
                {
                    "id": aid,
                    "label": label,
                    "t_start": round(t0, 6),
                    "t_end": round(min(t1, end), 6),
                }
            )
    return {"activities": acts, "units": "seconds from scenario start"}


def _events(sim: Simulation, cols: dict[str, list[Any]], fps: float) -> dict[str, Any]:
    frame = np.asarray(cols["frame"], dtype=np.int64)
    ids = np.asarray(cols["id"], dtype=np.int64)
    types = np.asarray(cols["type"])
    x = np.asarray(cols["x"], dtype=float)
    y = np.asarray(cols["y"], dtype=float)
    carried = np.array([c if c is not None else -1 for c in cols["carried_by"]], dtype=np.int64)
    frames = np.arange(round(sim.duration * fps) + 1)

    def series(sel: np.ndarray) -> np.ndarray:
        out = np.full((len(frames), 2), np.nan)
        f = frame[sel]
        keep = f < len(frames)
        out[f[keep], 0] = x[sel][keep]
        out[f[keep], 1] = y[sel][keep]
        return out

    persons = {
        int(p): series((ids == p) & (types == "person")) for p in np.unique(ids[types == "person"])
    }
    truths = []
    for lid in sorted(sim.luggage_type):
        owner = sim.compiled.initial_carrier.get(lid)
        lug_xy = series((ids == lid) & (types == "luggage") & (carried < 0))
        others = {p: v for p, v in persons.items() if p != owner}
        truths.append(
            luggage_truth(
                lid,
                frames,
                lug_xy,
                owner,
                persons.get(owner) if owner is not None else None,
                others,
                fps,
            )
        )
    targets = sim.spec.targets.model_dump() if sim.spec.targets is not None else None
    doc = events_document(truths, targets)
    doc["fps"] = fps
    doc["seed"] = sim.seed
    return json.loads(json.dumps(doc))
