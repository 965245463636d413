"""A run and its dataset, tied together by the dataset manifest's sha256.

``vigil run`` hashes the dataset's ``manifest.json`` before it reads anything and again
when it has finished, and records the hash in ``run.json`` as ``dataset_manifest_sha256``.
The manifest holds the sha256 of every dataset file, so its hash names the dataset's exact
content. Then:

* a dataset regenerated (or edited) while the run read it is a failure of the run
  (:class:`~contracts.errors.WorkFailed`, exit status 1; ``run.json`` is still written and
  says ``dataset_changed_during_run``);
* more than :data:`MAX_UNREADABLE_FRACTION` of a camera's frames (or of the dataset's
  laser scans) unreadable is a failure too (status 1): the pipeline skips and lists them,
  but a run that saw so little of its input must not pass CI;
* ``vigil score`` refuses (status 2, one line) a run whose dataset's manifest no longer has
  the recorded hash: the truth would belong to another dataset.

Runs written before this field existed carry no hash and are scored as before.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from contracts import paths
from contracts.errors import VigilError, WorkFailed

__all__ = [
    "MAX_UNREADABLE_FRACTION",
    "RUN_FIELD",
    "check_scored_dataset",
    "manifest_sha256",
    "tie_run",
    "unreadable_problem",
]

#: a run fails (exit status 1) when more than this share of a camera's frames (or of the
#: laser scans) could not be read
MAX_UNREADABLE_FRACTION = 0.05
#: the ``run.json`` field holding the manifest's sha256
RUN_FIELD = "dataset_manifest_sha256"


def manifest_sha256(dataset: str | Path) -> str:
    """sha256 (hex) of ``DATASET/manifest.json``'s bytes (only a regular file inside it).

    Raises:
        VigilError: no manifest, or it is refused (see :mod:`contracts.safe_open`).
    """
    import os

    from contracts.safe_open import read_dataset_bytes

    root = Path(dataset)
    if not root.is_dir():
        raise VigilError("not a directory", file=root)
    if not os.path.lexists(root / paths.MANIFEST):
        raise VigilError("no manifest.json: not a complete vigil dataset", file=root)
    return hashlib.sha256(read_dataset_bytes(root / paths.MANIFEST, root)).hexdigest()


def unreadable_problem(doc: dict[str, Any]) -> str | None:
    """Why a run's unreadable input exceeds :data:`MAX_UNREADABLE_FRACTION`, or None."""
    for cam in doc.get("cameras") or []:
        if not isinstance(cam, dict):
            continue
        n, gaps = int(cam.get("frames") or 0), int(cam.get("n_gaps") or 0)
        if n and gaps / n > MAX_UNREADABLE_FRACTION:
            return (
                f"{gaps} of {n} frames of camera {cam.get('name')!r} unreadable "
                f"(more than {MAX_UNREADABLE_FRACTION:.0%}; listed in run.json)"
            )
    if doc.get("pipeline") == "laser":
        lasers = [x for x in doc.get("lasers") or [] if isinstance(x, dict)]
        total = sum(int(x.get("scans") or 0) for x in lasers)
        gaps = int(doc.get("n_gaps") or 0)
        if total and gaps / total > MAX_UNREADABLE_FRACTION:
            return (
                f"{gaps} of {total} laser scans unreadable (more than "
                f"{MAX_UNREADABLE_FRACTION:.0%}; listed in run.json)"
            )
    return None


def tie_run(run_dir: str | Path, dataset: str | Path, sha_before: str) -> dict[str, Any]:
    """After a run: record the manifest hash in ``run.json`` and fail the run if the
    dataset changed meanwhile or too much of it was unreadable.

    Returns:
        the updated ``run.json`` document.

    Raises:
        WorkFailed: exit status 1, naming the dataset or the camera.
    """
    from contracts.io import read_json, write_run

    doc = read_json(Path(run_dir) / paths.RUN)
    try:
        sha_after = manifest_sha256(dataset)
    except VigilError:
        sha_after = None
    doc[RUN_FIELD] = sha_before
    changed = sha_after != sha_before
    if changed:
        doc["dataset_changed_during_run"] = True
    write_run(run_dir, doc)  # the one writer of run.json (validated)
    if changed:
        raise WorkFailed(
            "the dataset changed while the run read it (manifest sha256 differs, or the "
            "manifest is gone); run it again",
            file=Path(dataset) / paths.MANIFEST,
        )
    problem = unreadable_problem(doc)
    if problem is not None:
        raise WorkFailed(problem, file=dataset)
    return doc


def check_scored_dataset(run_doc: dict[str, Any], dataset: str | Path, run_json: Path) -> None:
    """Refuse to score a run against a dataset whose manifest changed since the run, or
    whose manifest lists a file that must not be read (:func:`check_listed_files`).

    Raises:
        VigilError: exit status 2, naming ``run.json`` and the dataset.
    """
    from contracts.safe_open import check_listed_files, read_dataset_text

    try:
        files = json.loads(read_dataset_text(Path(dataset) / paths.MANIFEST, dataset))["files"]
    except (ValueError, KeyError, TypeError):
        files = {}  # a damaged manifest is reported by its reader
    check_listed_files(dataset, files)  # no truth file linked out of the dataset, no FIFO
    want = run_doc.get(RUN_FIELD)
    if want is None:
        return  # a run from before the field existed
    if not isinstance(want, str):
        raise VigilError("expected a sha256 hex string", file=run_json, field=RUN_FIELD)
    have = manifest_sha256(dataset)
    if have != want:
        raise VigilError(
            f"the dataset {dataset} changed since this run (manifest sha256 {have[:12]}…, "
            f"the run read {want[:12]}…); run it again on the current dataset",
            file=run_json,
            field=RUN_FIELD,
        )
