"""``vigil check SCENARIO [--seeds N] [--duration S]``: a scenario checker in the manner of
Gymnasium's ``env_checker``.

For every seed 0 … N−1 it generates the scenario **truth-only** (no rendering, no laser
scans) **twice** into a temporary directory and requires:

1. both generations succeed (a seed whose jitter breaks the script's constraints fails
   here, with the spec error);
2. the two ``manifest.json`` files are byte-identical — the manifest holds the sha256
   of every other file, so this is byte-identical determinism of the whole dataset;
3. every file is valid (:func:`contracts.check.check_dataset`): its checksum matches the
   manifest and it validates against its model or schema (docs/formats.md).

``--duration`` shortens the simulated scene (default: the spec's length). The behaviour
compiler checks the whole script whatever the duration, so a short check still catches
every constraint a seed's jitter breaks; population generators (laser scenes) expand
only for the simulated duration. The tests run seeds 0–19 of every registered scenario
with ``--duration 2`` (``tests/bench/test_check.py``).
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.variants import resolve_variant
from contracts import paths as layout
from contracts import progress
from contracts.check import check_dataset
from contracts.errors import VigilError
from contracts.io import read_json
from sim.generate import generate

__all__ = ["SeedCheck", "check_scenario", "check_seed", "dataset_problems"]


@dataclass
class SeedCheck:
    """The result for one seed: ``problems`` empty = passed."""

    seed: int
    problems: list[str] = field(default_factory=list)
    seconds: float = 0.0
    #: the truth against the script's reference values: "matches", "deviates (n): …", or
    #: None (no reference values, or a shortened scene, where they cannot apply)
    reference: str | None = None

    @property
    def ok(self) -> bool:
        return not self.problems


def dataset_problems(dataset: Path) -> list[str]:
    """Every problem of a dataset directory as text (``file: field: problem``):
    :func:`contracts.check.check_dataset` — the manifest, every file's sha256, and every
    file against its model or schema."""
    return [str(p) for p in check_dataset(dataset)]


def _reference(dataset: Path) -> str | None:
    """How the truth compares with the script's reference values (informational)."""
    doc = read_json(dataset / layout.TRUTH_EVENTS, dataset)
    check = doc.get("reference_check")
    if not check:
        return None
    return (
        "matches" if check["matches_reference"] else "deviates: " + "; ".join(check["deviations"])
    )


def check_seed(
    spec: Any, source: str, seed: int, duration: float | None, workdir: Path
) -> SeedCheck:
    """Generate ``spec`` truth-only twice with ``seed`` under ``workdir`` and check it."""
    res = SeedCheck(seed)
    t0 = time.perf_counter()
    paths = []
    for k in (1, 2):
        out = workdir / f"seed{seed}-{k}"
        try:
            path, _ = generate(
                spec, out, seed=seed, duration=duration, render=False, lasers=False,
                spec_source=source,
            )  # fmt: skip
        except VigilError as exc:
            res.problems.append(f"generation {k} failed: {exc.message}")
            break
        paths.append(path)
    if len(paths) == 2:
        a, b = ((p / layout.MANIFEST).read_bytes() for p in paths)
        if a != b:
            res.problems.append("the two generations differ (manifests not byte-identical)")
        res.problems += dataset_problems(paths[0])
        shortened = duration is not None and duration < spec.duration
        if not res.problems and not shortened:
            res.reference = _reference(paths[0])
    res.seconds = time.perf_counter() - t0
    return res


def check_scenario(
    scenario: str, seeds: list[int] | range, duration: float | None = None
) -> list[SeedCheck]:
    """:func:`check_seed` for every seed of a registered scenario (or spec path), or of
    a variant ``SCENARIO@knob=value,...`` (:func:`bench.variants.resolve_variant`).

    Raises:
        VigilError: the scenario does not resolve, or ``duration`` is not positive.
    """
    if duration is not None and not 0 < duration < float("inf"):
        raise VigilError(f"must be positive (got {duration})", field="--duration")
    spec, src = resolve_variant(scenario)
    with tempfile.TemporaryDirectory(prefix="vigil-check-") as tmp:
        seeds = list(seeds)
        bar = progress.iterate(seeds, f"check {spec.name}", len(seeds), "seed")
        return [check_seed(spec, str(src), int(s), duration, Path(tmp)) for s in bar]
