"""``docs/configs.md``, written from the config classes themselves (types, defaults and
ranges as the validation enforces them): ``python -m pipeline.config_docs > docs/configs.md``.
A test checks that the committed file is up to date."""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from pipeline.config import CONFIG_CLASSES

__all__ = ["config_reference", "field_rows"]

_OPS = {"ge": "≥", "gt": ">", "le": "≤", "lt": "<"}


def _bounds(meta: list[Any]) -> list[str]:
    """``≥ 0``, ``< 1`` … of annotated-types constraints (pydantic ``Field`` metadata)."""
    out = []
    for m in meta:
        for inner in getattr(m, "metadata", [m]):
            for attr, op in _OPS.items():
                if hasattr(inner, attr):
                    out.append(f"{op} {getattr(inner, attr)}")
    return out


def _describe_type(tp: Any) -> tuple[str, str]:
    """(type text, range text) of an annotation, ranges of its parts included."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *meta = typing.get_args(tp)
        name, rng = _describe_type(base)
        return name, ", ".join([*_bounds(meta), *([rng] if rng else [])])
    if origin is typing.Literal:
        return "one of " + " / ".join(repr(a) for a in typing.get_args(tp)), ""
    args = typing.get_args(tp)
    if origin is tuple:
        parts = [_describe_type(a) for a in args if a is not Ellipsis]
        inner = ", ".join(p[0] for p in parts) + (", …" if Ellipsis in args else "")
        rng = "; ".join(sorted({p[1] for p in parts if p[1]}))
        return f"tuple[{inner}]", (f"each {rng}" if rng else "")
    if args:  # a union such as int | None
        parts = [_describe_type(a) for a in args]
        return " | ".join(p[0] for p in parts), "; ".join(p[1] for p in parts if p[1])
    return getattr(tp, "__name__", str(tp)), ""


def field_rows(cls: type, prefix: str = "") -> list[tuple[str, str, str, str]]:
    """``(dotted field, type, range, default)`` of every leaf field, nested configs
    expanded (their defaults as the parent constructs them)."""
    hints = typing.get_type_hints(cls, include_extras=True)
    default = cls()
    rows = []
    for f in dataclasses.fields(cls):
        value = getattr(default, f.name)
        path = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value):
            sub = field_rows(type(value), f"{path}.")
            own = {r[0]: r for r in sub}
            for k, v in _leaf_values(value, f"{path}.").items():
                own[k] = (*own[k][:3], v)
            rows += list(own.values())
            continue
        name, rng = _describe_type(hints[f.name])
        rows.append((path, name, rng or "—", repr(value)))
    return rows


def _leaf_values(obj: Any, prefix: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            out.update(_leaf_values(v, f"{prefix}{f.name}."))
        else:
            out[f"{prefix}{f.name}"] = repr(v)
    return out


def config_reference() -> str:
    """The Markdown reference of every pipeline config."""
    lines = [
        "# Pipeline configuration reference",
        "",
        "Written by `python -m pipeline.config_docs` from the config classes; do not edit.",
        "",
        "Overrides are nested JSON/YAML mappings (`vigil run --config FILE.json`, a suite's",
        "`pipelines[i].config`). Every value is validated before anything runs: types are",
        'strict (`"10"`, `10.0` or `true` is not an int; an int is accepted for a float),',
        "NaN and ±inf are rejected, unknown keys are rejected, ranges are as below. An error",
        "is one line naming the file and the field path, exit status 2 (IoU and coverage",
        "thresholds accept values above 1, which switch their test off):",
        "",
        "    error: --config x.json: detect_every: Input should be a valid integer, got nan",
        "",
        "The activity stage (`activity_config` of the laser pipeline) is nested by stage; the",
        "flat keys of its first layout (`confidence`, `anomaly_model`, …) are rejected with the",
        "new path (`activity_config.confidence: unknown field of ActivityConfig; moved to",
        "segmentation.confidence`).",
    ]
    for pipeline, cls in CONFIG_CLASSES.items():
        lines += ["", f"## `{pipeline}` — `{cls.__name__}`", ""]
        lines += ["| field | type | range | default |", "|---|---|---|---|"]
        for path, name, rng, default in field_rows(cls):
            cells = [c.replace("|", "\\|") for c in (name, default)]
            lines.append(f"| `{path}` | {cells[0]} | {rng} | `{cells[1]}` |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(config_reference(), end="")
