"""The one table sensor type → pipeline → scoring blocks.

Every place that must know which pipeline a dataset needs reads :data:`SENSOR_ROUTES`:
``vigil run`` (:func:`pipeline.run.run_dataset`), the pipeline configs
(:mod:`pipeline.config`), suites (:mod:`bench.suite`) and ``vigil score``
(:func:`bench.score.score_run`). The sensor implementations live in ``sim/``
(:mod:`sim.sensors`); this module names code by ``"module:attribute"`` strings and
imports nothing, so ``pipeline/`` can use it without importing ``sim/``.

A dataset with several sensor types (a camera and lasers) runs every pipeline it has a
route for. Run directory layout (``RUNDIR``):

* the *primary* pipeline — the first route of :data:`SENSOR_ROUTES` whose sensor type
  the dataset has — writes its run directly into ``RUNDIR`` (``RUNDIR/run.json`` etc.,
  exactly the layout of a single-pipeline run);
* every further pipeline writes a complete run directory of its own into
  ``RUNDIR/<pipeline>/`` (e.g. ``RUNDIR/laser/run.json``, ``RUNDIR/laser/tracks_ground.parquet``);
* ``RUNDIR/run.json`` then lists them: ``"sub_runs": {"<pipeline>": "<pipeline>"}``
  (pipeline → directory relative to ``RUNDIR``).

``scores.json`` of such a run is the primary pipeline's document plus, for every sub-run,
the blocks its route names (:attr:`SensorRoute.blocks`) taken from that sub-run's scores
(e.g. ``laser``). A single-sensor run is scored exactly as before.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

__all__ = [
    "SENSOR_ROUTES",
    "SensorRoute",
    "load",
    "pipeline_names",
    "primary_route",
    "route_of_pipeline",
    "routes_for",
    "spec_sensor_types",
]


@dataclass(frozen=True)
class SensorRoute:
    """How one sensor type is processed and scored.

    Attributes:
        sensor: manifest ``sensors[].type`` (``"camera"``, ``"laser"``); a spec's
            ``sensors.<spec_field>`` list holds sensors of this type.
        spec_field: the field of a scenario spec's ``sensors`` block.
        pipeline: pipeline name (``run.json`` ``pipeline``, config kind, sub-run dir).
        runner: ``"module:function"`` ``(dataset, run_dir, config) -> run.json doc``.
        config: ``"module:Class"`` of the pipeline's config.
        scorer: ``"module:function"`` ``(run_dir, run.json doc, manifest, min_visible)
            -> scores.json doc`` of a run of this pipeline.
        blocks: the ``scores.json`` keys this pipeline contributes when it is a sub-run
            of a mixed run (as primary it writes the whole document).
    """

    sensor: str
    spec_field: str
    pipeline: str
    runner: str
    config: str
    scorer: str
    blocks: tuple[str, ...]


#: in priority order: the first route a dataset has is its primary pipeline
SENSOR_ROUTES: tuple[SensorRoute, ...] = (
    SensorRoute(
        sensor="camera",
        spec_field="cameras",
        pipeline="video",
        runner="pipeline.video.run:run_video",
        config="pipeline.video.run:VideoPipelineConfig",
        scorer="bench.score:score_video",
        blocks=("events", "luggage_xy_error_m", "persons_involved", "tracking"),
    ),
    SensorRoute(
        sensor="laser",
        spec_field="lasers",
        pipeline="laser",
        runner="pipeline.laser.run:run_laser",
        config="pipeline.laser.run:LaserPipelineConfig",
        scorer="bench.score:score_laser",
        blocks=("laser",),
    ),
)


def pipeline_names() -> tuple[str, ...]:
    """Every pipeline of the table, in priority order."""
    return tuple(r.pipeline for r in SENSOR_ROUTES)


def routes_for(sensor_types: Iterable[str]) -> list[SensorRoute]:
    """The routes of a set of sensor types, primary first (types without a route are
    ignored)."""
    types = set(sensor_types)
    return [r for r in SENSOR_ROUTES if r.sensor in types]


def primary_route(sensor_types: Iterable[str]) -> SensorRoute | None:
    """The primary route of a set of sensor types, or None."""
    routes = routes_for(sensor_types)
    return routes[0] if routes else None


def route_of_pipeline(pipeline: str) -> SensorRoute | None:
    """The route whose pipeline is ``pipeline``, or None."""
    return next((r for r in SENSOR_ROUTES if r.pipeline == pipeline), None)


def spec_sensor_types(spec: Any) -> set[str]:
    """The sensor types a scenario spec (or any object with a ``sensors`` attribute whose
    fields are lists) records."""
    sensors = getattr(spec, "sensors", None)
    return {r.sensor for r in SENSOR_ROUTES if getattr(sensors, r.spec_field, None)}


def load(ref: str) -> Any:
    """The object a ``"module:attribute"`` reference names (imported now)."""
    module, _, name = ref.partition(":")
    return getattr(importlib.import_module(module), name)
