"""Pipeline configs: which class configures which pipeline, building and checking them.

The config classes are validated pydantic dataclasses (:mod:`pipeline.config_model`:
strict types, documented ranges, NaN/±inf and unknown keys rejected). This module maps a
pipeline name to its class and turns a mapping of overrides (a ``--config`` JSON file,
a suite's ``pipelines[i].config``) into a config object, or into one
:class:`~contracts.errors.VigilError` naming the file and the dotted field path, e.g.

    error: --config overrides.json: detect_every: Input should be a valid integer, got nan

Import direction: this module loads the config classes named by the routing table from the
pipelines' run modules; they import only
:mod:`pipeline.config_model` (no cycle).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from contracts.errors import VigilError
from contracts.sensors import SENSOR_ROUTES, load
from pipeline.config_model import config_to_dict, override

__all__ = [
    "CONFIG_CLASSES",
    "PIPELINES",
    "build_config",
    "check_config",
    "config_class",
    "config_to_dict",
    "override",
]

#: pipeline name → its config class, from the one routing table
#: (:data:`contracts.sensors.SENSOR_ROUTES`: ``video`` for cameras, ``laser`` for lasers)
CONFIG_CLASSES: dict[str, type] = {route.pipeline: load(route.config) for route in SENSOR_ROUTES}
#: pipelines that take a config
PIPELINES = tuple(CONFIG_CLASSES)


def config_class(pipeline: str) -> type:
    """The config class of a pipeline (its :data:`contracts.sensors.SENSOR_ROUTES` row):
    ``"video"`` → :class:`~pipeline.video.run.VideoPipelineConfig`, ``"laser"`` →
    :class:`~pipeline.laser.run.LaserPipelineConfig`."""
    try:
        return CONFIG_CLASSES[pipeline]
    except KeyError:
        raise VigilError(f"unknown pipeline {pipeline!r} (known: {', '.join(PIPELINES)})") from None


def build_config(pipeline: str, config: Any = None, where: str = "") -> Any:
    """The config of ``pipeline``: its defaults (``None``), the defaults with a mapping of
    overrides applied, or an instance of the right class as is.

    Raises:
        VigilError: unknown field, wrong type, out-of-range or non-finite value (field
            ``where.path``), or a config object of another pipeline.
    """
    cls = config_class(pipeline)
    if config is None:
        return cls()
    if isinstance(config, cls):
        return config
    if isinstance(config, Mapping):
        return override(cls(), config, where)
    raise VigilError(
        f"a {type(config).__name__} is not a {pipeline} pipeline config "
        f"(expected {cls.__name__} or a mapping of overrides)",
        field=where or None,
    )


def check_config(
    pipeline: str, config: Any, file: str | Path | None = None, where: str = ""
) -> Any:
    """:func:`build_config`, with any error naming ``file`` (e.g. ``--config x.json``).

    Returns the config object; raises :class:`VigilError` ``file: where.path: problem``.
    """
    try:
        return build_config(pipeline, config, where)
    except VigilError as exc:
        raise (exc.with_file(file) if file is not None else exc) from None
