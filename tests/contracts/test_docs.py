"""docs/formats.md is what ``python -m contracts.docs`` writes, and documents every model."""

from __future__ import annotations

import typing
from pathlib import Path

from pydantic import BaseModel

from contracts import docs
from contracts.schemas import TABLES

ROOT = Path(__file__).resolve().parents[2]


def test_committed_formats_md_is_current():
    committed = (ROOT / "docs" / "formats.md").read_text()
    assert committed == docs.render(), "run: python -m contracts.docs > docs/formats.md"


def _models_in(tp: object) -> set[type[BaseModel]]:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return {tp}
    return {m for a in typing.get_args(tp) for m in _models_in(a)}


def test_every_nested_model_and_table_is_documented():
    entries = [e for part in (docs.DATASET, docs.RUN, docs.EXTERNAL) for e in part]
    documented = {m for e in entries if not isinstance(e, str) for m in e[2]}
    tables = {e for e in entries if isinstance(e, str)}
    assert tables == set(TABLES)
    for m in documented:
        for name, f in m.model_fields.items():
            missing = _models_in(f.annotation) - documented
            assert not missing, f"{m.__name__}.{name}: {missing} not in docs/formats.md"


def test_type_names_and_constraints():
    from contracts.models.base import Count, Name
    from contracts.models.dataset import Mat3

    assert docs.type_name(Count) == "int (≥ 0)"
    assert docs.type_name(Mat3) == "list[list[float (finite)] (len 3)] (len 3)"
    assert "len ≤ 64" in docs.type_name(Name)
    assert docs.md("``a`` :func:`~x.y` b") == "`a` `x.y` b"
