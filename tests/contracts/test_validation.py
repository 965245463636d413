"""pydantic errors as one line, never building a long repr first (issue 13.3)."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import BaseModel, ConfigDict, ValidationError

from contracts.validation import from_validation, short_repr


class _Counted(list):
    """A list that counts how often its repr is built."""

    calls = 0

    def __repr__(self) -> str:
        type(self).calls += 1
        return super().__repr__()


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid")
    speed: float
    name: str = ""


def _error(data: Any) -> ValidationError:
    with pytest.raises(ValidationError) as info:
        _M.model_validate(data)
    return info.value


def test_short_inputs_are_shown_as_before() -> None:
    err = from_validation(_error({"speed": "fast"}), prefix="actors[0]")
    assert err.field == "actors[0].speed"
    assert (
        err.problem
        == "Input should be a valid number, unable to parse string as a number (got 'fast')"
    )


def test_a_huge_input_is_not_repred() -> None:
    _Counted.calls = 0
    huge = _Counted(range(1_000_000))
    err = from_validation(_error({"speed": huge}))
    assert _Counted.calls == 0
    assert "(got" not in err.problem and err.field == "speed"


@pytest.mark.parametrize(
    ("value", "shown"),
    [
        ("x" * 57, "'" + "x" * 57 + "'"),  # 59 characters: shown
        ("x" * 58, None),  # 60: not
        (list(range(10)), "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]"),
        (list(range(30)), None),
        ({"a": [1, 2]}, "{'a': [1, 2]}"),
        (10**59, None),  # 60 digits
        (10**5000, None),  # repr would raise (more digits than int→str converts)
        (float("nan"), "nan"),
        (None, "None"),
    ],
    ids=[
        "57-chars",
        "58-chars",
        "10-items",
        "30-items",
        "dict",
        "60-digits",
        "5001-digits",
        "nan",
        "none",
    ],
)
def test_short_repr_closed_form(value: Any, shown: str | None) -> None:
    assert short_repr(value) == shown


def test_recursive_input_does_not_loop() -> None:
    # a container seen again counts again, so a recursive one runs out of budget (and is
    # not shown) after at most SHOWN_INPUT_CHARS steps
    a: list[Any] = [1]
    a.append(a)
    assert short_repr(a) is None
    b: list[Any] = []
    b.extend([b] * 100)
    assert short_repr(b) is None


def test_more_problems_are_counted() -> None:
    err = from_validation(_error({"speed": "x", "name": 5, "extra": 1}))
    assert err.problem.endswith("(+2 more problems)")
