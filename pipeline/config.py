"""Nested-dataclass configuration helpers: overrides from plain dicts, and back to JSON."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, TypeVar

from contracts.errors import VigilError
from contracts.sensors import load, pipeline_names, route_of_pipeline

__all__ = ["PIPELINES", "build_config", "config_class", "config_to_dict", "override"]

#: pipelines that take a config: ``video`` (camera datasets) and ``laser`` (the table
#: :data:`contracts.sensors.SENSOR_ROUTES`)
PIPELINES = pipeline_names()

T = TypeVar("T")


def override(config: T, changes: Mapping[str, Any], where: str = "config") -> T:
    """Copy of the frozen dataclass ``config`` with ``changes`` applied.

    Nested dataclass fields take nested mappings (``{"background": {"scale": 1.0}}``);
    tuples may be given as lists. Unknown keys raise :class:`VigilError` naming the
    dotted field.
    """
    if not dataclasses.is_dataclass(config) or isinstance(config, type):
        raise TypeError("config must be a dataclass instance")
    names = {f.name for f in dataclasses.fields(config)}
    updates: dict[str, Any] = {}
    for key, value in changes.items():
        if key not in names:
            raise VigilError(
                f"unknown field (known: {', '.join(sorted(names))})", field=f"{where}.{key}"
            )
        current = getattr(config, key)
        if dataclasses.is_dataclass(current) and isinstance(value, Mapping):
            updates[key] = override(current, value, f"{where}.{key}")
        elif isinstance(current, tuple) and isinstance(value, list):
            updates[key] = tuple(value)
        else:
            updates[key] = value
    try:
        return dataclasses.replace(config, **updates)  # type: ignore[type-var]
    except (TypeError, ValueError) as exc:
        raise VigilError(str(exc), field=where) from None


def config_to_dict(config: Any) -> dict[str, Any]:
    """JSON-ready dict of a (nested) dataclass config."""
    return dataclasses.asdict(config)


def config_class(pipeline: str) -> type:
    """The config dataclass of a pipeline (its :data:`contracts.sensors.SENSOR_ROUTES`
    row): ``"video"`` → :class:`~pipeline.video.run.VideoPipelineConfig`, ``"laser"`` →
    :class:`~pipeline.laser.run.LaserPipelineConfig` (imported lazily)."""
    route = route_of_pipeline(pipeline)
    if route is not None:
        return load(route.config)  # type: ignore[no-any-return]
    raise VigilError(f"unknown pipeline {pipeline!r} (known: {', '.join(PIPELINES)})")


def build_config(pipeline: str, config: Any = None, where: str = "config") -> Any:
    """The config of ``pipeline``: its defaults (``None``), the defaults with a mapping of
    overrides applied, or an instance of the right class as is.

    Raises:
        VigilError: unknown override field (named ``where.field``), or a config object
            of another pipeline (e.g. a video config for a laser dataset).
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
        field=where,
    )
