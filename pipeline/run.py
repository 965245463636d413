"""Run the pipeline(s) that fit a dataset's sensors: ``vigil run DATASET --out RUNDIR``.

Which pipeline a sensor type needs is the table :data:`contracts.sensors.SENSOR_ROUTES`
(cameras → :func:`pipeline.video.run.run_video`, tracking + left-luggage events; lasers →
:func:`pipeline.laser.run.run_laser`). A dataset with several sensor types runs every
pipeline: the primary one (cameras first) into ``RUNDIR``, each other one into
``RUNDIR/<pipeline>/``, listed in ``RUNDIR/run.json`` under ``sub_runs`` (layout in
:mod:`contracts.sensors`).

A run directory is recognised by its ``run.json``. :func:`prepare_run_dir` refuses
to write into an existing non-empty directory unless ``force`` is given, and even
then only replaces a directory that is empty or is a previous run.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from contracts.errors import VigilError
from contracts.sensors import SensorRoute, load, routes_for

__all__ = [
    "config_for_dataset",
    "pipeline_kind",
    "prepare_run_dir",
    "run_dataset",
    "sensor_types",
]


def sensor_types(manifest: dict[str, Any]) -> set[str]:
    """The sensor types (``camera``, ``laser``, …) a manifest lists."""
    return {str(s.get("type", "camera")) for s in manifest.get("sensors", [])}


def _routes(manifest: dict[str, Any], where: Path | None) -> list[SensorRoute]:
    types = sensor_types(manifest)
    routes = routes_for(types)
    if not routes:
        raise VigilError(f"no pipeline for sensors {sorted(types) or 'none'}", file=where)
    return routes


def pipeline_kind(manifest: dict[str, Any], where: Path | None = None) -> str:
    """The primary pipeline a dataset needs (:data:`contracts.sensors.SENSOR_ROUTES`:
    ``"video"`` if it has a camera, else ``"laser"`` if it has a laser); raises
    :class:`~contracts.errors.VigilError` if none fits."""
    return _routes(manifest, where)[0].pipeline


def config_for_dataset(dataset_dir: str | Path, config: Any = None) -> Any:
    """The config of the dataset's primary pipeline: a
    :class:`~pipeline.video.run.VideoPipelineConfig` for camera datasets, a
    :class:`~pipeline.laser.run.LaserPipelineConfig` for laser datasets; ``config`` is
    None (defaults), a mapping of overrides, or a config object (checked).
    """
    from pipeline.config import build_config
    from sim.dataset import read_manifest

    kind = pipeline_kind(read_manifest(dataset_dir), Path(dataset_dir) / "manifest.json")
    return build_config(kind, config, f"{kind} config")


def prepare_run_dir(run_dir: str | Path, force: bool = False) -> Path:
    """Create ``run_dir`` (or empty a previous run there when ``force``)."""
    out = Path(run_dir)
    if out.exists():
        if not out.is_dir():
            raise VigilError("exists and is not a directory", file=out)
        if any(out.iterdir()):
            if not force:
                raise VigilError("run directory exists and is not empty (use --force)", file=out)
            if not (out / "run.json").is_file():
                raise VigilError(
                    "refusing to replace a directory that is not a vigil run (no run.json)",
                    file=out,
                )
            shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    return out


def run_dataset(
    dataset_dir: str | Path,
    run_dir: str | Path,
    force: bool = False,
    config: Any = None,
) -> dict[str, Any]:
    """Run every pipeline the dataset's sensors need; returns the primary ``run.json``.

    Args:
        dataset_dir: vigil dataset directory.
        run_dir: output run directory.
        force: replace a previous run in ``run_dir``.
        config: config of the primary pipeline — a dict of overrides of its defaults
            (:func:`config_for_dataset`), or a config object of that pipeline (a
            :class:`~pipeline.video.run.VideoPipelineConfig` for camera datasets, a
            :class:`~pipeline.laser.run.LaserPipelineConfig` for laser ones; another
            type raises :class:`~contracts.errors.VigilError`); None = defaults. The
            further pipelines of a mixed dataset run with their defaults.
    """
    from pipeline.config import build_config
    from sim.dataset import read_manifest

    manifest = read_manifest(dataset_dir)
    routes = _routes(manifest, Path(dataset_dir) / "manifest.json")
    primary, rest = routes[0], routes[1:]
    config = build_config(primary.pipeline, config, f"{primary.pipeline} config")
    out = prepare_run_dir(run_dir, force)
    doc: dict[str, Any] = load(primary.runner)(dataset_dir, out, config)
    if not rest:
        return doc
    sub_runs = {}
    for route in rest:
        sub = out / route.pipeline
        load(route.runner)(dataset_dir, sub, build_config(route.pipeline, None))
        sub_runs[route.pipeline] = route.pipeline
    doc["sub_runs"] = sub_runs
    (out / "run.json").write_text(json.dumps(doc, indent=2))
    return doc
