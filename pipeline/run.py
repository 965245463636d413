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

import shutil
from pathlib import Path
from typing import Any

from contracts import paths, progress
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
    from contracts.io import read_manifest
    from pipeline.config import build_config

    kind = pipeline_kind(read_manifest(dataset_dir), Path(dataset_dir) / paths.MANIFEST)
    return build_config(kind, config)


def prepare_run_dir(run_dir: str | Path, force: bool = False) -> Path:
    """Create ``run_dir`` (or empty a previous run there when ``force``) and mark it as a
    run being written (``.vigil-run``), so that ``--force`` recognises even a run that was
    killed before its ``run.json``. Anything else (a file, a folder that is not a run, an
    unwritable place) is refused by :func:`contracts.outputs.check_output`."""
    from contracts.outputs import check_output

    out = check_output(run_dir, "run", force=force)
    if out.exists() and any(out.iterdir()):
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / paths.RUN_MARKER).write_text("")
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
    from contracts.run_tie import manifest_sha256, tie_run

    sha = manifest_sha256(dataset_dir)  # before reading anything: run.json records it
    _run_dataset(dataset_dir, run_dir, force, config)  # writes run.json
    return tie_run(run_dir, dataset_dir, sha)  # dataset changed meanwhile / unreadable → 1


def _run_dataset(
    dataset_dir: str | Path, run_dir: str | Path, force: bool, config: Any
) -> dict[str, Any]:
    """Dispatch on the dataset's sensors (see :func:`run_dataset`)."""
    from contracts.io import read_manifest, write_run
    from pipeline.config import build_config

    manifest = read_manifest(dataset_dir)
    routes = _routes(manifest, Path(dataset_dir) / paths.MANIFEST)
    primary, rest = routes[0], routes[1:]
    config = build_config(primary.pipeline, config, f"{primary.pipeline} config")
    out = prepare_run_dir(run_dir, force)
    with progress.group(f"run {primary.pipeline}"):  # the runners count frames / scans
        doc: dict[str, Any] = load(primary.runner)(dataset_dir, out, config)
    if not rest:
        return doc
    sub_runs = {}
    for route in rest:
        sub = out / route.pipeline
        with progress.group(f"run {route.pipeline}"):
            load(route.runner)(dataset_dir, sub, build_config(route.pipeline, None))
        sub_runs[route.pipeline] = route.pipeline
    doc["sub_runs"] = sub_runs
    return write_run(out, doc)
