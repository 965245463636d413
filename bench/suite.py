"""Benchmark suites: scenarios × seeds × variants × pipeline configs → scores → report.

A suite is a YAML file (``bench/suites/<name>.yaml`` for the built-in ones)::

    name: smoke
    description: tiny suite for CI
    scenarios: [pets-s1]
    seeds: [0]
    duration: 20            # optional: override every scenario's length (s)
    render: true            # optional: camera frames (default true)
    cameras: [cam3]         # optional: cameras to render (default every camera: PETS has 4)
    variants:               # difficulty knobs (bench/variants.py); default: one plain variant
      - {name: default}
      - {name: noisy, knobs: {noise_sigma: 8}}
      - {name: tall, knobs: {camera_height: 12}, scenarios: [pets-s1]}  # only there
    pipelines:              # pipeline configs (overrides of the default config)
      - {name: default}
      - {name: sort, command: "{python} -m sort_tracker {dataset} {out}"}  # a user's method

``vigil bench SUITE --out DIR`` runs every cell: it generates the dataset (cached
under ``DIR/datasets/<hash>`` by a content hash of the resolved spec, the seed,
the duration and the code version), runs the pipeline into ``DIR/cells/<cell>``,
scores it and finally aggregates ``DIR/results.json`` and the report. A cell is
done once its ``scores.json`` exists, so an interrupted bench resumes without
recomputing finished cells. Cells run in a local process pool (``--workers``) or
on a Ray cluster (``--ray ADDRESS|auto``); both give identical results because a
cell depends only on its inputs.

A pipeline is vigil's own (``config`` overrides, ``from_truth``), an external
``command`` or a Python entry point ``module: "pkg.mod:function"`` run in the suite
file's directory, whose result files are scored like vigil's own runs
(:mod:`bench.external`).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import shutil
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from contracts import progress as progress_out
from contracts.errors import VigilError
from contracts.safe_yaml import read_yaml_file
from contracts.validation import from_validation

SUITE_DIR = Path(__file__).resolve().parent / "suites"
_CODE_DIRS = ("sim", "scenarios")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


#: a suite's (or a scenario entry's) length override, s (at most the spec limit)
Duration = Annotated[float, Field(gt=0, le=1e6)]


class Variant(_Strict):
    """Knobs applied to a scenario (:mod:`bench.variants`); ``scenarios`` (suite scenario
    names) restricts the variant to those scenarios (None: every scenario)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    knobs: dict[str, Any] = {}
    scenarios: list[str] | None = Field(default=None, min_length=1)

    def applies_to(self, scenario: str) -> bool:
        """Whether the variant has cells for suite scenario ``scenario``."""
        return self.scenarios is None or scenario in self.scenarios


class PipelineSpec(_Strict):
    """vigil's pipeline (``config`` overrides, ``from_truth``) or a user's method:
    ``command`` (placeholders ``{dataset}``, ``{out}``, ``{camera}``, ``{seed}``,
    ``{python}``) or ``module`` (``"pkg.mod:function"``), with ``timeout`` in seconds;
    ``scenarios`` (suite scenario names) restricts it to those scenarios (None: all)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    scenarios: list[str] | None = Field(default=None, min_length=1)
    config: dict[str, Any] = {}
    from_truth: bool = False
    command: str | None = Field(default=None, min_length=1)
    module: str | None = Field(default=None, min_length=1)
    timeout: float = Field(default=3600.0, gt=0, le=1e6)

    @property
    def external(self) -> bool:
        """True for a user's method (``command`` or ``module``)."""
        return self.command is not None or self.module is not None

    def applies_to(self, scenario: str) -> bool:
        """Whether the pipeline has cells for suite scenario ``scenario``."""
        return self.scenarios is None or scenario in self.scenarios


class ScenarioEntry(_Strict):
    """A scenario of a suite with its own length (s), overriding the suite's ``duration``,
    or a ``clip: [start, end]`` (s into the scenario): the dataset holds only those
    seconds, frame 0 at ``start`` (:mod:`sim.clip`; camera scenes)."""

    name: str
    duration: Duration | None = None
    clip: tuple[Annotated[float, Field(ge=0)], Duration] | None = None

    @model_validator(mode="after")
    def _one_length(self) -> ScenarioEntry:
        if self.clip is not None:
            if self.duration is not None:
                raise ValueError("give duration or clip, not both")
            if not self.clip[0] < self.clip[1]:
                raise ValueError(f"clip start {self.clip[0]:g} must be before its end")
        return self

    @property
    def start(self) -> float:
        """Clip start, s (0: the scenario's start)."""
        return float(self.clip[0]) if self.clip is not None else 0.0

    @property
    def end(self) -> float | None:
        """The length to simulate, s into the scenario (clip end or ``duration``)."""
        return float(self.clip[1]) if self.clip is not None else self.duration


class Suite(_Strict):
    name: str
    description: str = ""
    scenarios: list[str | ScenarioEntry] = Field(min_length=1)
    seeds: list[Annotated[int, Field(ge=0)]] = Field(default=[0], min_length=1)
    duration: Duration | None = None
    render: bool = True
    #: cameras generated (by name, e.g. ``[cam3]``; None: every camera of each scenario)
    cameras: list[Annotated[str, Field(pattern=r"^[A-Za-z0-9_-]+$")]] | None = Field(
        default=None, min_length=1
    )
    variants: list[Variant] = Field(default=[Variant(name="default")], min_length=1)
    pipelines: list[PipelineSpec] = Field(default=[PipelineSpec(name="default")], min_length=1)
    #: where external methods run (the suite file's directory; None: the current one)
    _base_dir: Path | None = PrivateAttr(default=None)

    @property
    def base_dir(self) -> Path:
        """The directory external methods run in (absolute)."""
        return (self._base_dir or Path.cwd()).absolute()


def load_suite(name_or_path: str) -> tuple[Suite, Path]:
    """Load a built-in suite by name or a suite file by path (validated)."""
    p = SUITE_DIR / f"{name_or_path}.yaml"
    if not p.is_file():
        p = Path(name_or_path)
    if not p.is_file():
        known = ", ".join(sorted(q.stem for q in SUITE_DIR.glob("*.yaml")))
        raise VigilError(f"unknown suite {name_or_path!r}; built-in: {known}; or give a file path")
    data = read_yaml_file(p, what="suite file")
    if not isinstance(data, dict):
        raise VigilError("a suite must be a YAML mapping", file=p)
    try:
        suite = Suite.model_validate(data)
    except ValidationError as exc:
        raise from_validation(exc).with_file(p) from None
    suite._base_dir = p.parent.absolute()
    try:
        check_suite(suite)
    except VigilError as exc:
        raise VigilError(exc.problem, file=p, field=exc.field) from None
    return suite, p


def check_suite(suite: Suite) -> None:
    """Check what a suite refers to before any cell runs, so that a typo fails at once
    (not hours later in a worker): unique names, scenarios that resolve, knobs that
    apply to every scenario, pipeline overrides that name real options, external
    methods that can run (:func:`bench.external.check_pipeline`).

    Raises:
        VigilError: naming the suite field (``scenarios[1]``, ``variants[2].knobs``, ...).
    """
    from bench.variants import apply_knobs, check_knob
    from scenarios.registry import resolve

    entries = [e if isinstance(e, str) else e.name for e in suite.scenarios]
    for field_name, names in (
        ("scenarios", entries),
        ("seeds", suite.seeds),
        ("variants", [v.name for v in suite.variants]),
        ("pipelines", [v.name for v in suite.pipelines]),
    ):
        if len(set(names)) != len(names):
            raise VigilError("names must be unique", field=field_name)
    ids = [c.cell_id for c in expand(suite)]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        raise VigilError(
            f"two cells would share the directory {dup!r}; avoid '__' in variant and "
            "pipeline names",
            field="variants",
        )
    specs = []
    for i, name in enumerate(entries):
        try:
            specs.append(resolve(name)[0])
        except VigilError as exc:
            raise VigilError(exc.message, field=f"scenarios[{i}]") from None
    for i, v in enumerate(suite.variants):
        for name, value in v.knobs.items():
            try:
                check_knob(name, value)
            except VigilError as exc:
                raise VigilError(exc.problem, field=f"variants[{i}].{exc.field}") from None
        for name in v.scenarios or []:
            if name not in entries:
                raise VigilError(
                    f"{name!r} is not one of the suite's scenarios",
                    field=f"variants[{i}].scenarios",
                )
        if not v.knobs:
            continue
        for name, spec in zip(entries, specs, strict=True):
            if not v.applies_to(name):
                continue
            try:
                apply_knobs(spec, v.knobs)
            except VigilError as exc:
                raise VigilError(exc.message, field=f"variants[{i}].knobs") from None
    _check_budgets(suite, specs)
    from bench.external import check_pipeline

    for i, pl in enumerate(suite.pipelines):
        # the config is checked against the pipelines of the scenarios it runs on
        kinds = {_pipeline_of(sp) for n, sp in zip(entries, specs, strict=True) if pl.applies_to(n)}
        for name in pl.scenarios or []:
            if name not in entries:
                raise VigilError(
                    f"{name!r} is not one of the suite's scenarios",
                    field=f"pipelines[{i}].scenarios",
                )
        try:
            check_pipeline(pl, suite.base_dir)
        except VigilError as exc:
            raise VigilError(exc.problem, field=f"pipelines[{i}].{exc.field}") from None
        if pl.config:
            from pipeline.config import build_config

            for kind in sorted(kinds - {None}):
                build_config(kind, pl.config, where=f"pipelines[{i}].config")


def _check_budgets(suite: Suite, specs: list[Any]) -> None:
    """Every cell's session against the up-front limits (:mod:`scenarios.budget`): the
    scenario with each variant's knobs, at the entry's or the suite's duration.

    Raises:
        VigilError: naming ``scenarios[i].duration``, ``duration`` or ``variants[j]``.
    """
    from bench.variants import apply_knobs
    from scenarios.budget import check_budget

    for i, (entry, spec) in enumerate(zip(suite.scenarios, specs, strict=True)):
        e = entry if isinstance(entry, ScenarioEntry) else ScenarioEntry(name=entry)
        own = e.end
        duration = own if own is not None else suite.duration
        key = "clip" if e.clip is not None else "duration"
        field = f"scenarios[{i}].{key}" if own is not None else "duration"
        if e.clip is not None and e.clip[1] > spec.duration:
            raise VigilError(
                f"clip end {e.clip[1]:g} s is past {spec.name}'s {spec.duration:g} s", field=field
            )
        if e.clip is not None and e.start > 0 and spec.sensors.lasers:
            raise VigilError("a clip start is for camera scenes only (not lasers)", field=field)
        for j, v in enumerate(suite.variants):
            if not v.applies_to(e.name):
                continue
            cell_spec = apply_knobs(spec, v.knobs) if v.knobs else spec
            cams = _cell_cameras(cell_spec, tuple(suite.cameras) if suite.cameras else None)
            for name in cams or ():
                have = [c.name for c in cell_spec.sensors.cameras]
                if name not in have:
                    raise VigilError(
                        f"{spec.name} has no camera named {name!r} (cameras: {', '.join(have)})",
                        field="cameras",
                    )
            try:
                check_budget(cell_spec, duration, render=suite.render, field=field, cameras=cams)
            except VigilError as exc:
                where = f"variants[{j}].knobs" if v.knobs else field
                what = exc.problem if exc.field in (field, None) else exc.message
                raise VigilError(f"{spec.name}: {what}", field=where) from None


def _pipeline_of(spec: Any) -> str | None:
    """The primary pipeline of a scenario spec (:data:`contracts.sensors.SENSOR_ROUTES`:
    ``"video"`` with cameras, ``"laser"`` with only lasers), None without sensors."""
    from contracts.sensors import primary_route, spec_sensor_types

    route = primary_route(spec_sensor_types(spec))
    return route.pipeline if route is not None else None


def code_version() -> str:
    """Hash of the simulator's source (sim/, scenarios/ incl. specs): part of the cache key."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for d in _CODE_DIRS:
        for f in sorted((root / d).rglob("*")):
            if f.suffix in (".py", ".yaml", ".json") and "__pycache__" not in f.parts:
                h.update(f.relative_to(root).as_posix().encode())
                h.update(f.read_bytes())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class Cell:
    """One unit of work: a scenario variant, a seed and a pipeline."""

    scenario: str
    seed: int
    variant: Variant
    pipeline: PipelineSpec
    duration: float | None
    render: bool
    workdir: str | None = None  # where an external method runs (the suite's directory)
    cameras: tuple[str, ...] | None = None  # cameras generated (None: all of the scenario)
    start: float = 0.0  # clip start, s into the scenario (``duration`` is then its end)

    @property
    def cell_id(self) -> str:
        """Directory name of the cell under ``OUT/cells``: never a path (a scenario given as
        ``/abs/spec.yaml`` becomes ``spec-<hash>``), so nothing is written outside ``OUT``."""
        scenario = safe_name(self.scenario)
        name = self.pipeline.name
        if self.pipeline.external:  # an external method's name carries a hash of its command
            from bench.external import fingerprint

            name = f"{name}-{fingerprint(self.pipeline)}"
        return f"{scenario}__s{self.seed}__{self.variant.name}__{name}"


def safe_name(text: str) -> str:
    """``text`` if it is a plain file name (letters, digits, ``_.-``, not ``.``/``..``),
    else its file stem cleaned to those characters plus 8 hex digits of its sha256 (two
    different paths with the same stem stay distinct)."""
    if re.fullmatch(r"[A-Za-z0-9_.-]+", text) and text.strip(".") and len(text) <= 100:
        return text
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(text).stem).strip("._")[:60] or "scenario"
    return f"{stem}-{hashlib.sha256(text.encode()).hexdigest()[:8]}"


def _inside(path: Path, parent: Path) -> Path:
    """``path`` made absolute; it must lie inside ``parent`` (defence in depth)."""
    p, root = Path(os.path.abspath(path)), Path(os.path.abspath(parent))
    if root != p and root not in p.parents:
        raise VigilError(f"would be written outside {root}", file=p)
    return p


def expand(suite: Suite) -> list[Cell]:
    """Every (scenario, variant, seed, pipeline) cell of the suite."""
    entries = [
        e if isinstance(e, ScenarioEntry) else ScenarioEntry(name=e) for e in suite.scenarios
    ]
    return [
        Cell(
            e.name,
            seed,
            v,
            p,
            e.end or suite.duration,
            suite.render,
            str(suite.base_dir),
            tuple(suite.cameras) if suite.cameras else None,
            e.start,
        )
        for e in entries
        for v in suite.variants
        if v.applies_to(e.name)
        for seed in suite.seeds
        for p in suite.pipelines
        if p.applies_to(e.name)
    ]


def dataset_key(
    spec_dict: dict[str, Any],
    seed: int,
    duration: float | None,
    render: bool,
    version: str,
    cameras: tuple[str, ...] | None = None,
    *,
    start: float = 0.0,
    render_profile: str = "default",
) -> str:
    """Cache key of a dataset (``cameras``, ``start`` and ``render_profile`` enter only
    when given / non-zero / not "default", so the keys of whole runs on every camera are
    the ones earlier benches wrote)."""
    doc: dict[str, Any] = {
        "spec": spec_dict, "seed": seed, "duration": duration, "render": render, "code": version
    }  # fmt: skip
    if cameras is not None:
        doc["cameras"] = list(cameras)
    if start:
        doc["start"] = float(start)
    if render_profile != "default":
        doc["render_profile"] = render_profile
    blob = json.dumps(doc, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def recorded_generation_s(out_dir: str | Path, key: str) -> float | None:
    """The generation time (wall s) recorded for cached dataset ``key`` of bench
    directory ``out_dir`` (``DIR/datasets/<key>.generation.json``, validated by
    :func:`contracts.io.read_generation_record`), or None when none was recorded.

    The record is beside the dataset, not in it: a dataset holds exactly its manifest's
    files, and its manifest is byte-identical across runs (``vigil check``), so wall times
    stay out.
    """
    from contracts.io import read_generation_record

    rec = read_generation_record(out_dir, key)
    return None if rec is None else float(rec["generate_s"])


def _cell_cameras(spec: Any, cameras: tuple[str, ...] | None) -> tuple[str, ...] | None:
    """The suite's camera selection for a scenario: None for a scenario without cameras
    (laser scenes) or without a selection."""
    return cameras if cameras is not None and spec.sensors.cameras else None


def prepare_dataset(cell: Cell, out_dir: str, version: str) -> tuple[Path, str, float]:
    """Generate the cell's dataset unless the cache has it; returns (path, key, seconds of
    this call: the generation, or the cache lookup). A generation also writes its time to
    ``DIR/datasets/<key>.generation.json`` (:func:`contracts.io.write_generation_record`)."""
    from bench.variants import apply_knobs
    from contracts import paths
    from contracts.io import write_generation_record
    from scenarios.registry import resolve
    from sim.generate import generate

    t0 = time.perf_counter()
    spec, _ = resolve(cell.scenario)
    spec = apply_knobs(spec, cell.variant.knobs)
    cams = _cell_cameras(spec, cell.cameras)
    key = dataset_key(
        spec.model_dump(mode="json"),
        cell.seed,
        cell.duration,
        cell.render,
        version,
        cameras=cams,
        start=cell.start,
    )
    ds = Path(out_dir) / paths.bench_dataset(key)
    if not (ds / "manifest.json").is_file():
        _, summary = generate(
            spec,
            ds,
            seed=cell.seed,
            duration=cell.duration,
            render=cell.render,
            force=True,
            workers=1,
            cameras=cams,
            start=cell.start,
        )
        stages = summary.get("timing", {})
        rec = {"generate_s": time.perf_counter() - t0, "stages_s": stages}
        write_generation_record(out_dir, key, rec)
    return ds, key, time.perf_counter() - t0


def run_cell(cell: Cell, out_dir: str, version: str) -> dict[str, Any]:
    """Generate (or reuse) the dataset, run the pipeline, score; returns the cell record.

    Safe to run in any process or Ray worker: it builds its own simulator and renderer.
    """
    out = Path(out_dir)
    cell_dir = _inside(out / "cells" / cell.cell_id, out / "cells")
    scores_path = cell_dir / "scores.json"
    if scores_path.is_file():
        from contracts.io import read_json

        return _record(cell, read_json(scores_path), cached=True)
    ds, key, gen_s = prepare_dataset(cell, out_dir, version)
    # generate_s: the dataset's real generation time (phase 1 or an earlier bench made it;
    # None if unrecorded); dataset_s: this cell's generation or cache lookup
    timing: dict[str, float | None] = {
        "generate_s": recorded_generation_s(out_dir, key),
        "dataset_s": gen_s,
    }
    t1 = time.perf_counter()
    if cell.pipeline.external:
        from bench.external import run_external

        cell_dir.mkdir(parents=True, exist_ok=True)
        workdir = Path(cell.workdir or Path.cwd())
        scores = run_external(cell.pipeline, workdir, ds, cell_dir, cell.seed)
    else:
        scores = _run_builtin(cell, ds, cell_dir / "run")
    timing["run_s"] = time.perf_counter() - t1
    scores["cell"] = {"id": cell.cell_id, "dataset": str(ds), "dataset_key": key, "timing": timing}
    cell_dir.mkdir(parents=True, exist_ok=True)
    tmp = scores_path.with_suffix(".json.partial")
    tmp.write_text(json.dumps(scores, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, scores_path)  # written last: the cell counts as done only now
    return _record(cell, scores, cached=False)


def _run_builtin(cell: Cell, ds: Path, run_dir: Path) -> dict[str, Any]:
    """Run vigil's own pipeline (or the truth-fed oracle) into ``run_dir`` and score it."""
    cfg = None
    if cell.pipeline.config:
        # the overrides apply to the config type of the dataset's pipeline (video / laser)
        from pipeline.run import config_for_dataset

        cfg = config_for_dataset(ds, cell.pipeline.config)
    if cell.pipeline.from_truth:
        from bench.oracle import run_from_truth

        run_from_truth(ds, run_dir, force=True, config=cfg)
    else:
        from pipeline.run import run_dataset

        run_dataset(ds, run_dir, force=True, config=cfg)
    from bench.score import score_run

    return score_run(run_dir)


def _record(cell: Cell, scores: dict[str, Any], cached: bool) -> dict[str, Any]:
    return {
        "cell": cell.cell_id,
        "scenario": cell.scenario,
        "seed": cell.seed,
        "variant": cell.variant.name,
        "knobs": cell.variant.knobs,
        "pipeline": cell.pipeline.name,
        "cached": cached,
        "scores": scores,
    }


@dataclass
class BenchResult:
    suite: Suite
    out: Path
    records: list[dict[str, Any]] = field(default_factory=list)
    failures: list[dict[str, str]] = field(default_factory=list)
    wall_s: float = 0.0


def run_suite(
    suite: Suite,
    out: str | Path,
    workers: int = 1,
    ray_address: str | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> BenchResult:
    """Run every cell of ``suite`` into ``out`` and aggregate ``results.json``."""
    out = Path(out).absolute()
    ray_started = ray_connect(ray_address) if ray_address is not None else False
    try:
        return _run_suite(suite, out, workers, ray_address, progress)
    finally:
        if ray_started:
            import ray

            ray.shutdown()


def _run_suite(
    suite: Suite,
    out: Path,
    workers: int,
    ray_address: str | None,
    progress: Callable[[int, int, str], None] | None,
) -> BenchResult:
    out.mkdir(parents=True, exist_ok=True)
    marker = out / "bench.json"  # marks a vigil bench directory (resumable, see outputs)
    if not marker.is_file():
        marker.write_text(json.dumps({"format": "vigil-bench/1", "suite": suite.name}) + "\n")
    cells = expand(suite)
    workers = max(1, min(workers, len(cells)))
    version = code_version()
    res = BenchResult(suite, out)
    t0 = time.perf_counter()
    done = 0
    # progress: cells done (failed in the note); in-process cells show their own work too
    bar = progress_out.task(f"bench {suite.name}", len(cells), "cell")

    def finished(cell: Cell, rec: dict[str, Any] | None, err: str | None) -> None:
        nonlocal done
        done += 1
        if rec is not None:
            res.records.append(rec)
        else:
            res.failures.append({"cell": cell.cell_id, "error": err or "failed"})
        bar.advance(1, note=f"{len(res.failures)} failed" if res.failures else None)
        if progress is not None:
            progress(done, len(cells), cell.cell_id)

    with bar:
        _run_cells(cells, out, workers, ray_address, version, finished)
    res.records.sort(key=lambda r: r["cell"])
    res.wall_s = time.perf_counter() - t0
    doc = {
        "suite": suite.model_dump(mode="json"),
        "code_version": version,
        "cells": res.records,
        "failures": res.failures,
        "wall_s": res.wall_s,
        "workers": workers if ray_address is None else f"ray:{ray_address}",
    }
    from contracts import paths
    from contracts.io import validate
    from contracts.models import BenchResults

    validate(doc, BenchResults, out / paths.BENCH_RESULTS)  # the report reads it back
    (out / paths.BENCH_RESULTS).write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")
    return res


def _run_cells(
    cells: list[Cell],
    out: Path,
    workers: int,
    ray_address: str | None,
    version: str,
    finished: Callable[[Cell, dict[str, Any] | None, str | None], None],
) -> None:
    """Phase 1 (each distinct dataset once), then phase 2 (run and score every cell),
    calling ``finished(cell, record, error)`` as each cell ends."""

    clean_partials(out)
    # Phase 1: each distinct dataset once (cells that share one never race to write it).
    todo = [c for c in cells if not (out / "cells" / c.cell_id / "scores.json").is_file()]
    firsts: dict[tuple[str, int, str, float | None, float], Cell] = {}
    for c in todo:
        firsts.setdefault((c.scenario, c.seed, c.variant.name, c.duration, c.start), c)
    _map(_prepare_task, list(firsts.values()), str(out), version, workers, ray_address)
    # Phase 2: run and score every cell.
    if ray_address is not None:
        for cell, rec, err in _run_ray(cells, str(out), version, ray_address):
            finished(cell, rec, err)
    elif workers <= 1:
        for cell in cells:
            try:
                with progress_out.group(cell.cell_id):
                    rec = run_cell(cell, str(out), version)
            except VigilError as exc:
                finished(cell, None, exc.message)
            else:
                finished(cell, rec, None)
    else:
        with _pool(workers) as ex:  # spawn workers that die with this process
            futs = {ex.submit(_in_group, run_cell, c, str(out), version): c for c in cells}
            for fut in as_completed(futs):
                try:
                    finished(futs[fut], fut.result(), None)
                except VigilError as exc:
                    finished(futs[fut], None, exc.message)


def _prepare_task(cell: Cell, out: str, version: str) -> tuple[dict[str, Any] | None, str | None]:
    try:
        prepare_dataset(cell, out, version)
        return {}, None
    except VigilError as exc:
        return None, exc.message


def _map(
    fn: Callable[..., Any],
    cells: list[Cell],
    out: str,
    version: str,
    workers: int,
    ray_address: str | None,
) -> None:
    """Run ``fn(cell, out, version)`` over cells (errors surface later, in phase 2)."""
    if not cells:
        return
    with progress_out.task("datasets", len(cells), "dataset") as bar:
        if ray_address is not None:
            for _ in _run_ray(cells, out, version, ray_address, fn=fn):
                bar.advance(1)
        elif workers <= 1 or len(cells) == 1:
            for c in cells:
                with progress_out.group(c.cell_id):
                    fn(c, out, version)
                bar.advance(1)
        else:
            n = len(cells)
            with _pool(min(workers, n)) as ex:
                for _ in ex.map(_in_group, [fn] * n, cells, [out] * n, [version] * n):
                    bar.advance(1)


@contextmanager
def _pool(workers: int) -> Iterator[Any]:
    """A process pool (:func:`sim.worker_lifetime.process_pool`) whose workers' progress
    shows here (:func:`contracts.progress.relay`)."""
    import multiprocessing as mp

    from sim.worker_lifetime import process_pool

    with progress_out.relay(mp.get_context("spawn")) as queue:
        init = (progress_out.forward_to, (queue,)) if queue is not None else (None, ())
        with process_pool(workers, *init) as ex:
            yield ex


def _in_group(fn: Callable[..., Any], cell: Cell, out: str, version: str) -> Any:
    """``fn(cell, out, version)`` with the cell id as the progress prefix (in a worker)."""
    with progress_out.group(cell.cell_id):
        return fn(cell, out, version)


def _ray_cluster_file() -> str | None:
    """The address of the Ray cluster started on this machine (``ray start``), if any."""
    import tempfile

    for base in (os.environ.get("RAY_TMPDIR"), tempfile.gettempdir(), "/tmp"):
        f = Path(base or "/tmp") / "ray" / "ray_current_cluster"
        if f.is_file():
            text = f.read_text(errors="replace").strip()
            return text or None
    return None


def check_ray(address: str, timeout_s: float = 5.0) -> str:
    """Validate ``--ray`` and try to reach the cluster (≤ ``timeout_s`` s, TCP connect).

    Accepted: ``local`` (a Ray instance started for this bench), ``auto`` (``RAY_ADDRESS``
    or the cluster ``ray start`` left on this machine), ``HOST:PORT`` or
    ``ray://HOST:PORT``. Returns the address to give ``ray.init``.

    Raises:
        VigilError: ``--ray``: malformed, no cluster found, unreachable, or no ``ray``
            package.
    """
    import importlib.util
    import socket

    if importlib.util.find_spec("ray") is None:
        raise VigilError("needs the 'ray' package: pip install 'vigil[ray]'", field="--ray")
    if address == "local":
        return address
    target = address
    if address == "auto":
        found = os.environ.get("RAY_ADDRESS") or _ray_cluster_file()
        if not found:
            raise VigilError(
                "no running Ray cluster found (no RAY_ADDRESS, no `ray start` on this "
                "machine); give HOST:PORT or 'local'",
                field="--ray",
            )
        target = found
    m = re.fullmatch(r"(?:ray://)?([A-Za-z0-9][A-Za-z0-9.-]*|\[[0-9A-Fa-f:.]+\]):(\d{1,5})", target)
    if m is None or not 0 < int(m.group(2)) < 65536:
        raise VigilError(
            f"{target!r} is not 'local', 'auto' or HOST:PORT (port 1-65535)", field="--ray"
        )
    host, port = m.group(1).strip("[]"), int(m.group(2))
    import concurrent.futures as cf

    pool = cf.ThreadPoolExecutor(1)  # bounds name resolution too (getaddrinfo has no timeout)
    try:
        fut = pool.submit(socket.create_connection, (host, port), timeout_s)
        fut.result(timeout=timeout_s + 1.0).close()
    except (OSError, cf.TimeoutError) as exc:
        why = getattr(exc, "strerror", None) or "timed out"
        raise VigilError(
            f"cannot reach a Ray cluster at {host}:{port} ({why}, {timeout_s:g} s timeout)",
            field="--ray",
        ) from None
    finally:
        pool.shutdown(wait=False)
    return address


def ray_connect(address: str) -> bool:
    """``ray.init`` for ``address`` unless Ray is already initialised; True if this call
    started it (the caller shuts it down). A failure is one line on ``--ray``.

    Raises:
        VigilError: no ``ray`` package, or the cluster refused the connection.
    """
    try:
        import ray
    except ImportError:
        raise VigilError("--ray needs the 'ray' package: pip install 'vigil[ray]'") from None
    if ray.is_initialized():
        return False
    try:
        # no runtime_env: one (even just env_vars) makes Ray discard the workers it
        # prestarted and start the job's own ones, a second start of several seconds per
        # bench; the renderer sets PYOPENGL_PLATFORM itself (sim.render.import_pyrender)
        ray.init(
            address=None if address == "local" else address,
            include_dashboard=False,
            log_to_driver=False,
            # its "Started a local Ray instance" only where progress is shown (not --quiet)
            logging_level=logging.INFO if progress_out.mode() != "off" else logging.WARNING,
        )
    except (ConnectionError, ValueError, RuntimeError, TimeoutError) as exc:
        detail = " ".join(str(exc).split())[:200]
        raise VigilError(f"cannot connect to Ray at {address} ({detail})", field="--ray") from None
    return True


def _run_ray(
    cells: Iterable[Cell],
    out: str,
    version: str,
    address: str,
    fn: Callable[..., Any] | None = None,
) -> Iterable[tuple[Cell, dict[str, Any] | None, str | None]]:
    try:
        import ray
    except ImportError:
        raise VigilError("--ray needs the 'ray' package: pip install 'vigil[ray]'") from None
    started = ray_connect(address)
    try:
        remote = ray.remote(num_cpus=1)(fn or _ray_cell)
        refs = {remote.remote(c, out, version): c for c in cells}
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            cell = refs[ready[0]]
            rec, err = ray.get(ready[0])
            yield cell, rec, err
    finally:
        if started:
            ray.shutdown()


def _ray_cell(cell: Cell, out: str, version: str) -> tuple[dict[str, Any] | None, str | None]:
    try:
        return run_cell(cell, out, version), None
    except VigilError as exc:
        return None, exc.message


def clean_partials(out: Path) -> None:
    """Remove half-written cell files left by a killed bench (datasets clean themselves)."""
    for p in (out / "cells").glob("*/scores.json.partial"):
        p.unlink(missing_ok=True)
    for p in [*(out / "cells").glob("*/run"), *(out / "cells").glob("*/out")]:
        if not (p.parent / "scores.json").is_file():
            shutil.rmtree(p, ignore_errors=True)
