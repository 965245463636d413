"""Run the pipeline(s) that fit a dataset's sensors: ``vigil run DATASET --out RUNDIR``.

* cameras → :func:`pipeline.video.run.run_video` (tracking + left-luggage events);
* lasers (and no camera) → ``pipeline.laser.run.run_laser`` when that module exists,
  else :class:`~contracts.errors.VigilError` "no pipeline for laser datasets yet".

A run directory is recognised by its ``run.json``. :func:`prepare_run_dir` refuses
to write into an existing non-empty directory unless ``force`` is given, and even
then only replaces a directory that is empty or is a previous run.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from contracts import paths
from contracts.errors import VigilError

__all__ = ["config_for_dataset", "pipeline_kind", "prepare_run_dir", "run_dataset", "sensor_types"]


def sensor_types(manifest: dict[str, Any]) -> set[str]:
    """The sensor types (``camera``, ``laser``, …) a manifest lists."""
    return {str(s.get("type", "camera")) for s in manifest.get("sensors", [])}


def pipeline_kind(manifest: dict[str, Any], where: Path | None = None) -> str:
    """The pipeline a dataset needs: ``"video"`` if it has a camera, else ``"laser"`` if
    it has a laser (raises :class:`~contracts.errors.VigilError` otherwise)."""
    types = sensor_types(manifest)
    if "camera" in types:
        return "video"
    if "laser" in types:
        return "laser"
    raise VigilError(f"no pipeline for sensors {sorted(types) or 'none'}", file=where)


def config_for_dataset(dataset_dir: str | Path, config: Any = None) -> Any:
    """The pipeline config of the right type for a dataset's sensors: a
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
    (out / ".vigil-run").write_text("")
    return out


def run_dataset(
    dataset_dir: str | Path,
    run_dir: str | Path,
    force: bool = False,
    config: Any = None,
) -> dict[str, Any]:
    """Dispatch on the dataset's sensors and run; returns the ``run.json`` document.

    Args:
        dataset_dir: vigil dataset directory.
        run_dir: output run directory.
        force: replace a previous run in ``run_dir``.
        config: pipeline config — a dict of overrides of the defaults of the pipeline
            the dataset needs (:func:`config_for_dataset`), or a config object of that
            pipeline (a :class:`~pipeline.video.run.VideoPipelineConfig` for camera
            datasets, a :class:`~pipeline.laser.run.LaserPipelineConfig` for laser
            ones; another type raises :class:`~contracts.errors.VigilError`); None = defaults.
    """
    from contracts.run_tie import manifest_sha256, tie_run

    sha = manifest_sha256(dataset_dir)  # before reading anything: run.json records it
    _run_dataset(dataset_dir, run_dir, force, config)  # writes run.json
    return tie_run(run_dir, dataset_dir, sha)  # dataset changed meanwhile / unreadable → 1


def _run_dataset(
    dataset_dir: str | Path, run_dir: str | Path, force: bool, config: Any
) -> dict[str, Any]:
    """Dispatch on the dataset's sensors (see :func:`run_dataset`)."""
    from contracts.io import read_manifest

    manifest = read_manifest(dataset_dir)
    types = sensor_types(manifest)
    if "camera" in types:
        from pipeline.config import build_config
        from pipeline.video.run import run_video

        config = build_config("video", config, "video config")
        out = prepare_run_dir(run_dir, force)
        return run_video(dataset_dir, out, config)
    if "laser" in types:
        import importlib.util

        if importlib.util.find_spec("pipeline.laser.run") is None:
            raise VigilError(
                "no pipeline for laser datasets yet", file=Path(dataset_dir) / paths.MANIFEST
            )
        from pipeline.config import build_config
        from pipeline.laser import run as laser_run  # type: ignore[attr-defined]

        config = build_config("laser", config, "laser config")
        out = prepare_run_dir(run_dir, force)
        return laser_run.run_laser(dataset_dir, out, config)  # type: ignore[no-any-return]
    raise VigilError(
        f"no pipeline for sensors {sorted(types) or 'none'}",
        file=Path(dataset_dir) / paths.MANIFEST,
    )
