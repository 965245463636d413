"""Simulated 2D scanning laser rangefinders (SICK-LMS-like) and their dataset files.

A laser is mounted level at waist height (0.8–1.0 m, as in the laser paper, so
that seated people are still seen) along an edge of the environment. Defaults:
180° field of view in 0.5° steps (361 beams), range 0.05–30 m, Gaussian range
noise σ = 1 cm, a 0.2 % chance per beam of a dropout.

Scan rate: 10 Hz by default. People walk at ≤ 1.5 m/s, i.e. ≤ 15 cm between scans —
a few times finer than the 10 cm blob gap and the 0.5 s resampling of the laser
paper's tracker (5 scans per resampled step), while a 3.5-hour session stays at
126,000 scans per laser (≈ 45 M beams): cheap to cast and to store. A scan is
instantaneous (``time_increment`` = 0): a SICK LMS sweeps its 180° in ~13 ms, in
which a walker moves < 2 cm, below the range noise. ``rate_hz`` must divide the
simulation's ``tick_hz`` so that every scan falls exactly on a tick.

Readings follow ROS REP 117: ``+inf`` no return within ``range_max``, ``-inf`` a
return closer than ``range_min``, ``NaN`` an invalid reading (dropout). Per-beam
truth is stored next to every reading: ``hit_id`` (object id of the surface the
beam really hit: 0 background, a person's or bag's id, −1 nothing within range)
and ``true_range`` (exact distance, ``inf`` for no hit).

Files, per laser ``DIR/<name>/``::

    meta.json          LaserScan-shaped metadata: angle_min, angle_max, angle_increment,
                       time_increment, scan_time, range_min, range_max, noise model,
                       pose in the world frame (x, y, z, yaw), the chunk list
    scans-NNNN.npz     chunks of ``chunk_scans`` scans: t (S,) float64 s, ranges (S, B)
                       float32 m, true_range (S, B) float32 m, hit_id (S, B) int32
                       (``np.load``-able; the noisy ``ranges`` are stored, the rest deflated)

Chunks are written as they fill, so memory stays flat over a 3.5-h session.
Beam ``i`` has bearing ``angle_min + i·angle_increment`` in the laser frame
(x forward = world yaw ``yaw``, counter-clockwise positive).
"""

from __future__ import annotations

import io
import math
import zipfile
from dataclasses import dataclass
from typing import Any

import numpy as np

from contracts import paths
from scenarios.spec import Laser, ScenarioSpec
from sim.dataset import DatasetWriter
from sim.sensors import SensorNeeds

#: scans per chunk file (60 s at 10 Hz)
CHUNK_SCANS = 600
#: spawn key of the lasers' noise streams (independent of cameras)
LASER_STREAM = 0x6C6173


@dataclass(frozen=True)
class LaserModel:
    """Geometry and noise model of one laser (world frame, metres, radians)."""

    name: str
    x: float
    y: float
    z: float
    yaw: float
    angle_min: float
    angle_increment: float
    n_beams: int
    range_min: float
    range_max: float
    rate_hz: float
    noise_sigma: float
    dropout_prob: float

    @classmethod
    def from_spec(cls, s: Laser) -> LaserModel:
        return cls(
            name=s.name,
            x=float(s.position[0]),
            y=float(s.position[1]),
            z=float(s.height),
            yaw=math.radians(s.yaw_deg),
            angle_min=-math.radians(s.fov_deg) / 2,
            angle_increment=math.radians(s.resolution_deg),
            n_beams=s.n_beams,
            range_min=float(s.range_min),
            range_max=float(s.range_max),
            rate_hz=float(s.rate_hz),
            noise_sigma=float(s.noise_sigma_m),
            dropout_prob=float(s.dropout_prob),
        )

    @property
    def angle_max(self) -> float:
        return self.angle_min + (self.n_beams - 1) * self.angle_increment

    def bearings(self) -> np.ndarray:
        """Beam bearings (B,), rad, in the laser frame."""
        return self.angle_min + np.arange(self.n_beams) * self.angle_increment

    def origin(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])

    def directions(self) -> np.ndarray:
        """Unit beam directions (B, 3) in the world frame (the scan plane is level)."""
        a = self.yaw + self.bearings()
        return np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)

    def to_world(self, ranges: np.ndarray) -> np.ndarray:
        """World points (…, B, 2) of ranges (…, B); non-finite ranges give NaN."""
        r = np.where(np.isfinite(ranges), ranges, np.nan)
        a = self.yaw + self.bearings()
        return np.stack([self.x + r * np.cos(a), self.y + r * np.sin(a)], axis=-1)

    def meta(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "type": "laser_scan_2d",
            "frame": "world",
            "pose": {"x": self.x, "y": self.y, "z": self.z, "yaw": self.yaw},
            "angle_min": self.angle_min,
            "angle_max": self.angle_max,
            "angle_increment": self.angle_increment,
            "n_beams": self.n_beams,
            "time_increment": 0.0,
            "scan_time": 1.0 / self.rate_hz,
            "rate_hz": self.rate_hz,
            "range_min": self.range_min,
            "range_max": self.range_max,
            "noise": {"range_sigma_m": self.noise_sigma, "dropout_prob": self.dropout_prob},
            "encoding": {
                "+inf": "no return within range_max",
                "-inf": "return closer than range_min",
                "nan": "invalid reading (dropout)",
                "hit_id": "object id hit by the beam: 0 background, person/luggage id, -1 none",
            },
            "units": {"angles": "rad", "ranges": "m", "t": "s"},
        }


#: npz members stored without compression: noisy ranges barely deflate (~25 %) but
#: cost most of the compression time; truth arrays (repetitive) deflate well
STORED_MEMBERS = frozenset({"ranges"})


def write_npz(path: Any, arrays: dict[str, np.ndarray]) -> None:
    """A deterministic ``.npz`` (fixed member order, fixed timestamps, deflate level 1)."""
    with zipfile.ZipFile(path, "w") as zf:
        for name, arr in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            if name in STORED_MEMBERS:
                info.compress_type = zipfile.ZIP_STORED
                zf.writestr(info, buf.getvalue())
            else:
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, buf.getvalue(), compresslevel=1)


def encode_ranges(true: np.ndarray, m: LaserModel, rng: np.random.Generator) -> np.ndarray:
    """Noisy REP-117 readings (B,) float32 from exact ranges ``true`` (inf = no hit).

    Draws exactly B normals and B uniforms per scan, so the noise stream does not
    depend on what the beams hit.
    """
    noise = rng.normal(0.0, m.noise_sigma, len(true))
    drop = rng.uniform(size=len(true)) < m.dropout_prob
    r = true + noise  # inf (no hit) stays inf
    r[r > m.range_max] = np.inf
    r[r < m.range_min] = -np.inf
    r[drop] = np.nan
    return r.astype(np.float32)


class _LaserFiles:
    def __init__(self, m: LaserModel, writer: DatasetWriter, chunk: int):
        self.m = m
        self.w = writer
        self.chunk = chunk
        B = m.n_beams
        self.t = np.zeros(chunk)
        self.ranges = np.zeros((chunk, B), np.float32)
        self.true = np.zeros((chunk, B), np.float32)
        self.hit = np.zeros((chunk, B), np.int32)
        self.n = 0
        self.total = 0
        self.chunks: list[dict[str, Any]] = []

    def add(self, t: float, ranges: np.ndarray, true: np.ndarray, hit: np.ndarray) -> None:
        i = self.n
        self.t[i] = t
        self.ranges[i] = ranges
        self.true[i] = true
        self.hit[i] = hit
        self.n += 1
        if self.n == self.chunk:
            self.flush()

    def flush(self) -> None:
        if self.n == 0:
            return
        k = len(self.chunks)
        rel = paths.laser_chunk(self.m.name, k)
        n = self.n
        write_npz(
            self.w.path(rel),
            {
                "t": self.t[:n],
                "ranges": self.ranges[:n],
                "true_range": self.true[:n],
                "hit_id": self.hit[:n],
            },
        )
        self.chunks.append(
            {
                "file": rel.split("/", 1)[1],
                "first_scan": self.total,
                "n_scans": n,
                "t_first": float(self.t[0]),
                "t_last": float(self.t[n - 1]),
            }
        )
        self.total += n
        self.n = 0


class LaserRig:
    """All lasers of a scene, as one :class:`sim.sensors.Sensor`: decides the scan ticks,
    casts, adds noise, writes chunks.

    Args:
        spec: the scenario spec (``sensors.lasers``).
        seed: the dataset seed (each laser's noise stream is spawned from it).
        caster: ``"pybullet"`` or ``"analytic"`` (default: ``spec.sensors.laser_caster``).
        chunk_scans: scans per chunk file.
    """

    def __init__(
        self,
        spec: ScenarioSpec,
        seed: int,
        caster: str | None = None,
        chunk_scans: int = CHUNK_SCANS,
    ):
        self.spec = spec
        self.sim: Any = None
        self.models = [LaserModel.from_spec(s) for s in spec.sensors.lasers]
        self.caster_kind = caster or spec.sensors.laser_caster
        self.stride = [max(1, round(spec.tick_hz / m.rate_hz)) for m in self.models]
        self.rngs = [
            np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(LASER_STREAM, i)))
            for i in range(len(self.models))
        ]
        self.dirs = [m.directions() for m in self.models]
        self.chunk_scans = chunk_scans
        self.files: list[_LaserFiles] = []
        self.caster: Any = None
        self.rays = 0
        self.cast_s = 0.0

    def needs(self) -> SensorNeeds:
        """People posed at scan ticks (every ``stride`` ticks of some laser); pybullet
        person bodies for the pybullet caster, none for the analytic one (its own
        geometry)."""
        return SensorNeeds(
            pose=True,
            pose_strides=tuple(sorted(set(self.stride))),
            bodies=self.caster_kind == "pybullet",
        )

    def start(self, sim: Any, writer: DatasetWriter) -> None:
        """Bind the simulation (read only) and open the chunk files."""
        self.sim = sim
        self.files = [_LaserFiles(m, writer, self.chunk_scans) for m in self.models]

    def _ensure_caster(self) -> None:
        if self.caster is not None:
            return
        if self.caster_kind == "pybullet":
            from sim.laser_cast import PybulletCaster

            self.caster = PybulletCaster(self.sim.world)
        else:
            from sim.laser_cast import AnalyticCaster

            self.caster = AnalyticCaster(self.spec, self.sim, [m.z for m in self.models])

    def on_tick(self, state: Any) -> None:
        """Scan with every laser due at this tick (called after the tick's posing)."""
        due = [i for i, s in enumerate(self.stride) if state.tick % s == 0]
        if not due:
            return
        import time

        t0 = time.perf_counter()
        self._ensure_caster()
        self.caster.prepare(state)
        for i in due:
            m = self.models[i]
            dist, label = self.caster.cast(m.origin(), self.dirs[i], m.range_max)
            ranges = encode_ranges(dist, m, self.rngs[i])
            self.files[i].add(state.t, ranges, dist.astype(np.float32), label)
            self.rays += m.n_beams
        self.cast_s += time.perf_counter() - t0

    def finish(self, writer: DatasetWriter) -> list[dict[str, Any]]:
        """Flush the last chunks, write every ``meta.json``; manifest sensor entries."""
        out = []
        for m, f in zip(self.models, self.files, strict=True):
            f.flush()
            meta = m.meta()
            meta["caster"] = self.caster_kind
            meta["scans"] = f.total
            meta["chunks"] = f.chunks
            writer.write_json(paths.laser_meta(m.name), meta)
            out.append(
                {
                    "name": m.name,
                    "type": "laser",
                    "beams": m.n_beams,
                    "rate_hz": m.rate_hz,
                    "scans": f.total,
                    "meta": paths.laser_meta(m.name),
                }
            )
        return out

    def abort(self) -> None:
        """Nothing to release (chunks go with the partial dataset)."""

    def timing(self) -> dict[str, float]:
        """Seconds spent casting (``laser_s``)."""
        return {"laser_s": self.cast_s}

    def summary(self) -> dict[str, Any]:
        """Rays cast (``laser_rays``)."""
        return {"laser_rays": self.rays}


def laser_sensors(spec: ScenarioSpec, ctx: Any) -> list[LaserRig]:
    """The lasers of ``spec`` as one sensor (none without lasers or when ``ctx.lasers``
    is off); ``ctx`` is a :class:`sim.sensors.GenerateContext`."""
    if not ctx.lasers or not spec.sensors.lasers:
        return []
    return [LaserRig(spec, ctx.seed, caster=ctx.laser_caster)]


def read_scans(dataset: Any, name: str) -> dict[str, np.ndarray]:
    """Load every chunk of laser ``name`` of a dataset: t, ranges, true_range, hit_id
    (formats: :class:`contracts.models.LaserMeta`; validated readers of contracts.io)."""
    from pathlib import Path

    from contracts.io import read_model, read_npz
    from contracts.models import LaserMeta

    ds = Path(dataset)
    meta = read_model(ds / paths.laser_meta(name), LaserMeta, root=ds)
    B = meta["n_beams"]
    parts: dict[str, list[np.ndarray]] = {"t": [], "ranges": [], "true_range": [], "hit_id": []}
    for c in meta["chunks"]:
        z = read_npz(ds / name / c["file"], tuple(parts), root=ds)
        for k in parts:
            parts[k].append(z[k])
    return {
        k: np.concatenate(v) if v else np.zeros((0,) if k == "t" else (0, B))
        for k, v in parts.items()
    }
