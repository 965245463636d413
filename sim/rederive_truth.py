"""Re-derive the truth events of an already generated (rendered) dataset with the current
truth rules, without rendering (``python -m sim.rederive_truth DATASET ...``).

A truth-only generation (:func:`sim.generate.generate`, ``render=False``) of the
dataset's own ``spec.json``, seed and duration must give the dataset's
``truth/trajectories.parquet`` byte for byte (the frames were rendered from those
states); then ``truth/events.json`` (warnings and alarms, and the scene event types of
:mod:`sim.truth_scene`) is replaced and the manifest's digest of it follows. Kept apart
from :mod:`sim.truth_scene` because it drives the generator, which imports that module.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["main", "rederive"]


def rederive(dataset: str | Path, work: str | Path | None = None) -> bool:
    """Re-derive ``truth/events.json`` of an already generated (rendered) dataset with
    the current truth rules, without rendering: a truth-only generation of the dataset's
    own ``spec.json``, seed and duration (seconds of CPU) into ``work`` (default: a
    ``.rederive`` directory beside the dataset, removed after). Its
    ``truth/trajectories.parquet`` must equal the dataset's byte for byte (the frames were
    rendered from those states); then the dataset's ``truth/events.json`` is replaced and
    the manifest's digest of it follows. Nothing else is written. Returns whether
    ``events.json`` changed.

    Raises:
        VigilError: no manifest or spec, a clip, or trajectories that differ.
    """
    import json
    import os
    import shutil

    from contracts import paths
    from contracts.errors import VigilError
    from contracts.io import sha256_file
    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    ds = Path(dataset)
    man_path, spec_path = ds / "manifest.json", ds / paths.SPEC
    for p in (man_path, spec_path):
        if not p.is_file():
            raise VigilError(f"{p}: missing (not a dataset)", field="dataset")
    manifest = json.loads(man_path.read_text())
    if manifest.get("clip_start_s"):
        raise VigilError(f"{man_path}: clip_start_s: a clip cannot be re-derived", field="dataset")
    spec = spec_from_dict(json.loads(spec_path.read_text()), spec_path)
    tmp = Path(work) if work is not None else ds.parent / f".{ds.name}.rederive"
    try:
        generate(spec, tmp, seed=int(manifest["seed"]), duration=float(manifest["duration_s"]),
                 render=False, force=True, workers=1, lasers=False)  # fmt: skip
        old, new = ds / paths.TRAJECTORIES, tmp / paths.TRAJECTORIES
        if old.read_bytes() != new.read_bytes():
            raise VigilError(
                f"{old}: differs from a fresh truth-only run (other simulator states): "
                "render the dataset again", field="trajectories",
            )
        target, fresh = ds / paths.TRUTH_EVENTS, tmp / paths.TRUTH_EVENTS
        if target.is_file() and target.read_bytes() == fresh.read_bytes():
            return False
        shutil.copyfile(fresh, target)
        manifest["files"][paths.TRUTH_EVENTS] = sha256_file(target)
        part = man_path.with_suffix(".tmp")
        part.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        os.replace(part, man_path)
        return True
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    """``python -m sim.rederive_truth DATASET [DATASET ...]``: :func:`rederive` each; one
    line per dataset (``changed`` / ``unchanged``); a bad dataset: one line, exit 2."""
    import argparse
    import sys

    from contracts.errors import VigilError

    ap = argparse.ArgumentParser(prog="python -m sim.rederive_truth", description=main.__doc__)
    ap.add_argument("datasets", nargs="+", type=Path)
    args = ap.parse_args(argv)
    for ds in args.datasets:
        try:
            changed = rederive(ds)
        except (VigilError, OSError, KeyError, ValueError) as exc:
            print(f"{ds}: {exc}", file=sys.stderr)
            return 2
        print(f"{ds}: {'changed' if changed else 'unchanged'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
