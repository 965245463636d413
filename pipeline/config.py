"""Nested-dataclass configuration helpers: overrides from plain dicts, and back to JSON."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, TypeVar

from sim.errors import VigilError

__all__ = ["config_to_dict", "override"]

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
