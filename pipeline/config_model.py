"""How pipeline configs are declared and validated (a leaf module: imports no pipeline code).

Every pipeline config class (``VideoPipelineConfig`` and the stage configs it nests,
``LaserPipelineConfig``, ``TrackerConfig``, ``ActivityConfig`` …) is declared with
:func:`config_dataclass`: a frozen pydantic dataclass, i.e. an ordinary
``dataclasses`` dataclass (``dataclasses.fields``/``replace``/``asdict`` work) whose
constructor validates the values it is given:

* **types are enforced** (strict mode): ``min_track_frames="ten"`` or ``"10"`` or
  ``10.0`` for an ``int`` is rejected, a ``bool`` is not an ``int``, a ``Literal``
  takes only its listed values (``segmentation={"method": "bogus"}``), a nested config
  field takes only an instance of its class; an ``int`` is accepted for a ``float``;
* **NaN and ±inf are rejected** in every float;
* **unknown fields are rejected** (``extra="forbid"``);
* **ranges** are part of the annotation (:data:`NonNegFloat`, :data:`Fraction` …, or
  an explicit ``Annotated[float, Field(...)]``), so they appear in the JSON schema the
  docs are written from (``docs/configs.md``).

Defaults are not re-validated (``validate_default`` off): a default-constructed config
holds exactly the values written in the class, so the pipeline's numbers do not change.

:func:`override` applies a nested mapping of changes (a ``--config`` JSON file, a suite's
``pipelines[i].config``) to a config and turns any validation failure into one
:class:`~contracts.errors.VigilError` that names the dotted field path.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Annotated, Any, TypeVar

from pydantic import ConfigDict, Field, ValidationError
from pydantic.dataclasses import dataclass as _pydantic_dataclass
from pydantic_core import ArgsKwargs

from contracts.errors import VigilError
from contracts.validation import short_repr

__all__ = [
    "CONFIG_RULES",
    "Fraction",
    "NonNegFloat",
    "NonNegInt",
    "PosFloat",
    "PosInt",
    "Probability",
    "config_dataclass",
    "config_to_dict",
    "field_path",
    "override",
    "vigil_error",
]

T = TypeVar("T")

#: pydantic settings shared by every pipeline config class
CONFIG_RULES = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=False)

#: a finite float ≥ 0
NonNegFloat = Annotated[float, Field(ge=0)]
#: a finite float > 0
PosFloat = Annotated[float, Field(gt=0)]
#: a fraction in [0, 1]
Fraction = Annotated[float, Field(ge=0, le=1)]
#: a probability strictly inside (0, 1)
Probability = Annotated[float, Field(gt=0, lt=1)]
#: an int ≥ 0
NonNegInt = Annotated[int, Field(ge=0)]
#: an int ≥ 1
PosInt = Annotated[int, Field(ge=1)]


def config_dataclass(cls: type[T]) -> type[T]:
    """Declare a pipeline config class: frozen, validated on construction (see module
    docstring). Use instead of ``@dataclass(frozen=True)``."""
    return _pydantic_dataclass(frozen=True, config=CONFIG_RULES)(cls)  # type: ignore[return-value]


def field_path(*parts: object) -> str:
    """Dotted path of non-empty parts; ints become ``[i]`` (``a.b[0].c``)."""
    out = ""
    for p in parts:
        if p is None or p == "":
            continue
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out = f"{out}.{p}" if out else str(p)
    return out


def _describe(err: Mapping[str, Any]) -> str:
    """One pydantic error as words, with the offending value."""
    msg = str(err.get("msg", "invalid"))
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    value = err.get("input")
    if err.get("type") in ("missing", "unexpected_keyword_argument"):
        return msg
    if isinstance(value, (ArgsKwargs, dict)):
        return msg
    shown = short_repr(value)  # never builds a long repr (a value of a million items)
    return f"{msg}, got {shown}" if shown is not None else msg


def vigil_error(exc: ValidationError, where: str = "") -> VigilError:
    """The first error of a pydantic ``ValidationError`` as a :class:`VigilError` whose
    field is ``where`` + the error's location (``detect_every``, ``events.prior``)."""
    errors = exc.errors(include_url=False)
    if not errors:
        return VigilError(str(exc), field=where or None)
    err = errors[0]
    loc = [p for p in err.get("loc", ()) if p != "__root__"]
    problem = _describe(err)
    if len(errors) > 1:
        problem += f" (and {len(errors) - 1} more problem(s))"
    return VigilError(problem, field=field_path(where, *loc) or None)


def _as_tuples(value: Any) -> Any:
    """Lists (JSON arrays) → tuples, recursively (config sequences are tuples)."""
    if isinstance(value, list):
        return tuple(_as_tuples(v) for v in value)
    return value


def _moved_hint(config: Any, key: str) -> str:
    """``; did you mean sub.key?`` when ``key`` moved: listed in the class's
    ``MOVED_FIELDS`` (flat keys of an older layout → nested path) or a field of one of
    the config's nested configs; else ``""``."""
    moved = getattr(type(config), "MOVED_FIELDS", {})
    if key in moved:
        return f"; moved to {moved[key]}"
    hits = [
        f.name
        for f in dataclasses.fields(config)
        if dataclasses.is_dataclass(getattr(config, f.name))
        and key in {g.name for g in dataclasses.fields(getattr(config, f.name))}
    ]
    return f"; did you mean {hits[0]}.{key}?" if hits else ""


def override(config: T, changes: Mapping[str, Any], where: str = "") -> T:
    """Copy of the config ``config`` with the (nested) mapping ``changes`` applied.

    Nested config fields take nested mappings (``{"background": {"scale": 1.0}}``),
    merged into the current nested value; tuples may be given as lists. Everything is
    validated by the config classes (types, ranges, finiteness).

    Raises:
        VigilError: unknown key, wrong type, out-of-range or non-finite value; its field
            is the dotted path below ``where`` (e.g. ``events.prior``).
    """
    if not dataclasses.is_dataclass(config) or isinstance(config, type):
        raise TypeError("config must be a dataclass instance")
    if not isinstance(changes, Mapping):
        raise VigilError(
            f"expected a mapping of overrides, got {type(changes).__name__}", field=where or None
        )
    names = {f.name for f in dataclasses.fields(config)}
    updates: dict[str, Any] = {}
    for key, value in changes.items():
        path = field_path(where, str(key))
        if key not in names:
            raise VigilError(
                f"unknown field of {type(config).__name__}{_moved_hint(config, str(key))} "
                f"(known: {', '.join(sorted(names))})",
                field=path,
            )
        current = getattr(config, key)
        if dataclasses.is_dataclass(current):
            if not isinstance(value, Mapping):
                raise VigilError(
                    f"expected a mapping of {type(current).__name__} fields, "
                    f"got {type(value).__name__}",
                    field=path,
                )
            updates[key] = override(current, value, path)
        else:
            updates[key] = _as_tuples(value)
    try:
        return dataclasses.replace(config, **updates)  # type: ignore[type-var]
    except ValidationError as exc:
        raise vigil_error(exc, where) from None
    except (TypeError, ValueError) as exc:
        raise VigilError(str(exc), field=where or None) from None


def config_to_dict(config: Any) -> dict[str, Any]:
    """JSON-ready dict of a (nested) config (tuples become lists when dumped)."""
    return dataclasses.asdict(config)
