"""pydantic validation errors as one :class:`~contracts.errors.VigilError` line.

:func:`from_validation` turns the first error of a :class:`pydantic.ValidationError` into
``field: problem (got VALUE)``. The offending value is shown only when its ``repr`` is
short, and that is decided *before* building the ``repr``: an input of a million list
items (or a huge integer) costs a bounded walk, never a million-character string.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from contracts.errors import VigilError

#: the offending value is quoted in the message only when its repr is shorter than this
SHOWN_INPUT_CHARS = 60


def _key_str(part: Any) -> str:
    """A mapping key as shown in a field path: quoted when it is empty, has spaces at its
    ends or unprintable characters (a newline in a key must not split the error line)."""
    s = str(part)
    return s if s and s.isprintable() and s.strip() == s else repr(s)


def loc_to_str(loc: tuple[Any, ...]) -> str:
    """A pydantic ``loc`` tuple as a field path: ``actors[0].timeline[2].walk``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + _key_str(part)
    return out


def _too_long(value: Any, limit: int) -> bool:
    """True if ``repr(value)`` has at least ``limit`` characters, decided cheaply.

    Every element of a container, every character of a string and every decimal digit
    of an integer adds at least one character to the repr, so the walk stops as soon as
    ``limit`` of them are counted (at most ``limit`` container items are visited). A
    container seen twice (a shared or recursive reference) counts again, as repr would
    print it again (or ``[...]``, which is longer than nothing).
    """
    budget = limit
    stack = [value]
    while stack:
        v = stack.pop()
        budget -= 1
        if isinstance(v, str | bytes | bytearray):
            budget -= len(v)
        elif isinstance(v, bool) or v is None:
            pass
        elif isinstance(v, int):
            budget -= max(1, v.bit_length() * 3 // 10)  # decimal digits, a lower bound
        elif isinstance(v, dict):
            if len(v) >= budget:
                return True
            for k, item in v.items():
                stack.extend((k, item))
        elif isinstance(v, list | tuple | set | frozenset):
            if len(v) >= budget:
                return True
            stack.extend(v)
        if budget <= 0:
            return True
    return False


def short_repr(value: Any, limit: int = SHOWN_INPUT_CHARS) -> str | None:
    """``repr(value)`` if it is shorter than ``limit`` characters, else None.

    Never builds a long repr (see :func:`_too_long`); an object whose repr fails
    (a recursive structure deeper than the interpreter allows, a custom ``__repr__``
    that raises) is not shown.
    """
    if _too_long(value, limit):
        return None
    try:
        shown = repr(value)
    except (ValueError, RecursionError, TypeError):
        return None
    return shown if len(shown) < limit else None


def from_validation(exc: ValidationError, prefix: str = "") -> VigilError:
    """The first error of ``exc`` as a :class:`VigilError` (field path prefixed by
    ``prefix``), with ``(+N more problems)`` when there are more."""
    errors = exc.errors()
    err = errors[0]
    loc = loc_to_str(tuple(p for p in err["loc"] if not str(p).startswith("function-")))
    field = ".".join(p for p in (prefix, loc) if p) if not loc.startswith("[") else prefix + loc
    msg = err["msg"]
    if err["type"] == "extra_forbidden":
        msg = "unknown field"
    elif err["type"] == "missing":
        msg = "required field is missing"
    if "input" in err and err["type"] not in ("missing", "extra_forbidden"):
        shown = short_repr(err["input"])
        if shown is not None:
            msg += f" (got {shown})"
    extra = f" (+{len(errors) - 1} more problems)" if len(errors) > 1 else ""
    return VigilError(msg + extra, field=field or None)
