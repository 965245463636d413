"""Models of the files vigil writes into a bench directory and reads back:
``datasets/<key>.generation.json``."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from contracts.models.base import Open

#: a finite number of seconds ≥ 0
Seconds = Annotated[float, Field(ge=0, allow_inf_nan=False)]


class GenerationRecord(Open):
    """``datasets/<key>.generation.json``: how long cached dataset ``<key>`` took to
    generate (wall s, in the bench process that made it). Written once, when the dataset
    is made; read by every later cell that reuses the dataset (``scores.json`` →
    ``cell.timing.generate_s``)."""

    generate_s: Seconds = Field(
        description="wall s of the generation (spec resolve + sim.generate.generate)"
    )
    stages_s: dict[str, Seconds] = Field(
        default_factory=dict,
        description="stage → wall s, as sim.generate reports them (simulate_s, render_s, "
        "encode_s, total_s, …)",
    )
