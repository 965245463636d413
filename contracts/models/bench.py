"""Models of the files vigil writes into a bench directory and reads back:
``results.json`` and ``datasets/<key>.generation.json``."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from contracts.models.base import Closed, Count, Open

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


class SuiteBlock(Open):
    """``results.json`` → ``suite``: the suite as loaded (``bench/suites/*.yaml`` or the
    user's file; its own model is ``bench.suite.Suite``)."""

    name: str = Field(description="suite name")
    description: str | None = None
    pipelines: list[dict[str, object]] | None = Field(None, description="as in the suite")


class CellRecord(Open):
    """``results.json`` → ``cells[i]``: one (scenario, variant, seed, pipeline) cell
    that finished."""

    cell: str = Field(description="cell id, also its directory cells/<cell>")
    scenario: str
    seed: Count
    variant: str = Field(description="variant name")
    knobs: dict[str, object] = Field(default_factory=dict, description="the variant's knobs")
    pipeline: str = Field(description="pipeline name")
    cached: bool | None = Field(None, description="scores.json was already there (resume)")
    scores: dict[str, object] = Field(
        description="the cell's scores.json, with its cell block (dataset, dataset_key, "
        "timing: generate_s, dataset_s, run_s)"
    )


class CellFailure(Closed):
    """``results.json`` → ``failures[i]``: a cell that failed, with its one-line error."""

    cell: str
    error: str


class BenchResults(Open):
    """``results.json``: every cell of a bench run (``vigil bench``), written when the
    run ends; the report (``report.md``, ``report.html``) is made from it."""

    suite: SuiteBlock
    code_version: str = Field(
        description="hash of the simulator source (sim/, scenarios/): part of the dataset keys"
    )
    cells: list[CellRecord] = Field(description="finished cells, by cell id")
    failures: list[CellFailure]
    wall_s: Seconds = Field(description="wall s of the whole run")
    workers: Count | str = Field(description="local worker processes, or ray:<address>")
