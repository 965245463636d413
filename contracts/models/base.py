"""Base classes and constrained types shared by the format models."""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field


def _relative(p: str) -> str:
    """Accept ``p`` only as a relative POSIX path that stays inside its directory."""
    parts = p.split("/")
    if p.startswith("/") or "\x00" in p or "\\" in p or ".." in parts or "" in parts:
        raise ValueError(f"not a relative path inside the directory: {p[:80]!r}")
    return p


#: a finite float (NaN and ±inf rejected)
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: a finite float > 0
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
#: an int ≥ 0
Count = Annotated[int, Field(ge=0)]
#: a sensor or object name usable as one path component (no ``/``, no leading dot)
Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=64)]
#: a relative path inside a dataset or run directory (no ``..`` component, not absolute)
RelPath = Annotated[str, Field(min_length=1, max_length=4096), AfterValidator(_relative)]
#: hex sha256
Sha256 = Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]


class Open(BaseModel):
    """A file block that may carry fields this version does not know (kept, not checked)."""

    model_config = ConfigDict(extra="allow")


class Closed(BaseModel):
    """A file block whose every field is known (unknown fields are errors)."""

    model_config = ConfigDict(extra="forbid")
