"""One reader and one writer per file of a dataset or a run directory.

Every reader turns a damaged file into a :class:`~contracts.errors.VigilError` that
names the file and, where there is one, the field (``sensors[0].fps: ...``), never a
traceback of json/pyarrow/zip/pydantic internals. Readers of JSON documents return the
document as a plain ``dict`` (exactly what is in the file) after validating it against
its model in :mod:`contracts.models`, so callers keep indexing dicts.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import BaseModel, ValidationError

from contracts import paths
from contracts.errors import VigilError
from contracts.safe_open import dataset_file, file_problem, open_dataset_file, read_dataset_text
from contracts.schemas import TABLES, TableFormat, schema_problems

FORMAT_VERSION = "vigil-dataset/1"
MANIFEST = paths.MANIFEST

__all__ = [
    "FORMAT_VERSION",
    "MANIFEST",
    "field_path",
    "open_table",
    "read_bench_results",
    "read_calibration",
    "read_generation_record",
    "read_json",
    "read_manifest",
    "read_model",
    "read_npz",
    "read_row_group",
    "read_run",
    "read_scores",
    "read_table",
    "read_trajectories",
    "sha256_file",
    "validate",
    "validation_error",
    "verify_dataset",
    "write_events",
    "write_generation_record",
    "write_run",
    "write_run_json",
    "write_scores",
]


def sha256_file(path: Path) -> str:
    """Hex sha256 of a file's bytes (read in 1 MiB blocks)."""
    h = hashlib.sha256()
    with Path(path).open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_json(path: str | Path, root: str | Path | None = None) -> dict[str, Any]:
    """Read a JSON object file (UTF-8) — of dataset ``root``: only a regular file inside
    it (:func:`contracts.safe_open.dataset_file`); ``root`` None: the file's directory.

    Raises:
        VigilError: the file is missing, refused, not UTF-8, not valid JSON, or not a
            JSON object.
    """
    path = Path(path)
    try:
        text = read_dataset_text(path, root)
    except OSError as exc:
        raise VigilError(f"cannot read ({exc.strerror})", file=path) from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise VigilError(f"invalid JSON ({exc.msg}, line {exc.lineno})", file=path) from None
    except RecursionError:
        raise VigilError("invalid JSON (nested too deeply)", file=path) from None
    if not isinstance(doc, dict):
        raise VigilError("expected a JSON object", file=path)
    return doc


def field_path(loc: Sequence[int | str], doc: Any = None) -> str:
    """Dotted/indexed field path (``sensors[0].fps``) of a pydantic error location.

    Union members tag the location with their name (``sensors[0].camera.fps``); with the
    document ``doc`` the tags are recognised (keys that are not in the document, before
    the last part) and left out.
    """
    out = ""
    cur = doc
    for k, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
            cur = cur[part] if isinstance(cur, list) and -len(cur) <= part < len(cur) else None
            continue
        if "[" in part or (isinstance(cur, dict) and part not in cur and k < len(loc) - 1):
            continue  # a union member's tag
        out += f".{part}" if out else part
        cur = cur.get(part) if isinstance(cur, dict) else None
    return out


def validation_error(
    exc: ValidationError,
    file: str | Path | None,
    partial: bool = False,
    needed: Sequence[str] = (),
    doc: Any = None,
) -> VigilError | None:
    """The first error of a pydantic ``ValidationError`` as one :class:`VigilError`.

    With ``partial``, missing fields are not errors unless their name is in ``needed``
    (None is returned when nothing else is wrong). The offending input is never
    ``repr``-ed (it may be huge); the message is cut to 200 characters.
    """
    errors = exc.errors(include_url=False, include_input=False)
    if partial:
        errors = [
            e
            for e in errors
            if e.get("type") != "missing" or (e.get("loc") and str(e["loc"][-1]) in needed)
        ]
    if not errors:
        return None
    err = errors[0]
    msg = " ".join(str(err.get("msg", "invalid")).split())[:200]
    if len(errors) > 1:
        msg += f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})"
    return VigilError(msg, file=file, field=field_path(err.get("loc", ()), doc) or None)


def validate(
    doc: Any,
    model: type[BaseModel],
    file: str | Path | None = None,
    partial: bool = False,
    needed: Sequence[str] = (),
) -> None:
    """Validate ``doc`` against ``model``; a failure raises one :class:`VigilError`.

    Args:
        doc: the parsed document.
        model: its model.
        file: named in the error.
        partial: check the fields that are present (types, ranges) but let fields be
            missing, except those named in ``needed``. Readers use this so that a
            hand-made minimal file is usable; :func:`contracts.check.check_dataset`
            validates completely.
        needed: field names that must be present even when ``partial``.
    """
    try:
        model.model_validate(doc)
    except ValidationError as exc:
        err = validation_error(exc, file, partial, needed, doc)
        if err is not None:
            raise err from None


def read_model(
    path: str | Path,
    model: type[BaseModel],
    partial: bool = False,
    needed: Sequence[str] = (),
    root: str | Path | None = None,
) -> dict[str, Any]:
    """Read a JSON object file (of dataset ``root``, see :func:`read_json`) and validate
    it against ``model`` (see :func:`validate` for ``partial`` and ``needed``); returns
    the raw dict."""
    doc = read_json(path, root)
    validate(doc, model, path, partial, needed)
    return doc


def read_npz(
    path: str | Path, members: tuple[str, ...], root: str | Path | None = None
) -> dict[str, np.ndarray]:
    """Read the arrays ``members`` of an ``.npz`` file (no pickles).

    A truncated or overwritten archive, a missing member, or a file that is not an
    ``.npz`` at all are reported, never raised as zip/zlib/numpy internals.

    Only a regular file inside dataset ``root`` is opened (see :func:`read_json`).

    Raises:
        VigilError: ``missing file``, ``refused: ...`` or ``corrupt (...)`` naming the file.
    """
    path = Path(path)
    try:
        obj = np.load(open_dataset_file(path, root), allow_pickle=False)
        if not isinstance(obj, np.lib.npyio.NpzFile):
            raise ValueError("not an .npz archive")
        with obj as z:
            absent = [m for m in members if m not in z.files]
            if absent:
                raise ValueError(f"no array {absent[0]!r}")
            return {m: np.asarray(z[m]) for m in members}
    except (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise VigilError(f"corrupt ({detail[:120]})", file=path) from None


def open_table(
    path: str | Path, fmt: TableFormat | str, root: str | Path | None = None
) -> pq.ParquetFile:
    """Open a parquet file of format ``fmt`` for reading in parts (row groups, batches),
    checking its schema first; arguments and errors as :func:`read_table`."""
    path = Path(path)
    fmt = TABLES[fmt] if isinstance(fmt, str) else fmt
    real = dataset_file(path, root)
    try:
        pf = pq.ParquetFile(real)
        schema = pf.schema_arrow
    except (OSError, pa.ArrowException, ValueError) as exc:
        detail = " ".join(str(exc).split())[:120]
        raise VigilError(f"corrupt parquet ({detail})", file=path) from None
    problems = schema_problems(schema, fmt)
    if problems:
        field, problem = problems[0]
        raise VigilError(problem, file=path, field=field)
    return pf


def read_row_group(
    pf: pq.ParquetFile, path: str | Path, group: int, columns: Sequence[str] | None = None
) -> pa.Table:
    """Row group ``group`` of a file opened by :func:`open_table` (``path`` names it in
    errors); a damaged group is a :class:`VigilError`."""
    try:
        return pf.read_row_group(group, columns=list(columns) if columns is not None else None)
    except (OSError, pa.ArrowException, ValueError) as exc:
        detail = " ".join(str(exc).split())[:120]
        raise VigilError(f"corrupt parquet ({detail})", file=Path(path)) from None


def read_table(
    path: str | Path,
    fmt: TableFormat | str,
    columns: Sequence[str] | None = None,
    root: str | Path | None = None,
) -> pa.Table:
    """Read a parquet file of format ``fmt`` (a :class:`TableFormat` or its name in
    :data:`contracts.schemas.TABLES`), checking its schema first.

    Args:
        path: the parquet file.
        fmt: the expected format.
        columns: read only these columns (all when None).
        root: the dataset or run directory: only a regular file inside it is opened
            (:func:`contracts.safe_open.dataset_file`); None: the file's directory.

    Raises:
        VigilError: missing, refused, truncated/corrupt, or a column missing or of
            another type.
    """
    pf = open_table(path, fmt, root)
    try:
        return pf.read(columns=list(columns) if columns is not None else None)
    except (OSError, pa.ArrowException, ValueError) as exc:
        detail = " ".join(str(exc).split())[:120]
        raise VigilError(f"corrupt parquet ({detail})", file=Path(path)) from None


def read_trajectories(dataset: str | Path, columns: Sequence[str] | None = None) -> pa.Table:
    """``truth/trajectories.parquet`` of a dataset (schema checked, only a regular file
    inside the dataset); see :data:`contracts.schemas.TRAJECTORIES` for the columns."""
    return read_table(Path(dataset) / paths.TRAJECTORIES, "trajectories", columns, dataset)


def read_manifest(dataset: str | Path) -> dict[str, Any]:
    """Read and validate a dataset's ``manifest.json`` (model
    :class:`contracts.models.Manifest`); returns the document as a dict.

    Raises:
        VigilError: if the directory is not a complete vigil dataset or the manifest
            does not match its model (the field is named).
    """
    from contracts.models import Manifest

    root = Path(dataset)
    m = root / MANIFEST
    if not root.is_dir():
        raise VigilError("not a directory", file=root)
    if not os.path.lexists(m):
        raise VigilError("no manifest.json: not a complete vigil dataset", file=root)
    doc = read_json(m, root)
    if doc.get("format_version") != FORMAT_VERSION:
        raise VigilError(
            f"unsupported format {str(doc.get('format_version'))[:60]!r} "
            f"(expected {FORMAT_VERSION!r})",
            file=m,
            field="format_version",
        )
    validate(doc, Manifest, m, partial=True, needed=("name", "type"))
    return doc


_CALIB_NEEDED = ("K", "dist", "R", "t")


def read_calibration(dataset: str | Path, sensor: dict[str, Any]) -> dict[str, Any]:
    """``<cam>/calibration.json`` of a manifest camera entry, validated
    (:class:`contracts.models.Calibration`)."""
    from contracts.models import Calibration

    rel = sensor.get("calibration") or paths.calibration(sensor["name"])
    return read_model(
        Path(dataset) / rel, Calibration, partial=True, needed=_CALIB_NEEDED, root=dataset
    )


def verify_dataset(dataset: str | Path) -> list[str]:
    """Check every file against the manifest; return the problems (empty if intact).

    Each problem is ``"<relative path>: <problem>"``. Besides changed, missing and
    unlisted files it reports entries that must not be read: ``..`` or absolute paths,
    symbolic links out of the dataset, FIFOs and devices
    (:func:`contracts.safe_open.file_problem`); nothing of those is opened.
    """
    root = Path(dataset)
    doc = read_manifest(root)
    problems = []
    listed = doc.get("files", {})
    if not isinstance(listed, dict):
        raise VigilError("expected an object {path: sha256}", file=root / MANIFEST, field="files")
    from contracts import progress

    for rel, digest in progress.iterate(
        sorted(listed.items()), f"verify {root.name}", len(listed), "file"
    ):
        problem = file_problem(root, rel)
        if problem is not None:
            problems.append(f"{rel}: {problem}")
            continue
        h = hashlib.sha256()
        with open_dataset_file(root / rel, root) as f:
            for chunk in iter(lambda f=f: f.read(1 << 20), b""):
                h.update(chunk)
        if h.hexdigest() != digest:
            problems.append(f"{rel}: changed (sha256 mismatch)")
    for dirpath, dirnames, filenames in os.walk(root):  # never follows directory links
        for name in sorted(dirnames + filenames):
            p = Path(dirpath) / name
            rel = p.relative_to(root).as_posix()
            if rel == MANIFEST or rel in listed:
                continue
            if p.is_symlink() or not (p.is_dir() or p.is_file()):
                problem = file_problem(root, rel) or "not in the manifest"
                if not problem.endswith("(a directory)"):
                    problems.append(f"{rel}: {problem}")
            elif p.is_file():
                problems.append(f"{rel}: not in the manifest")
    return problems


def read_run(run_dir: str | Path) -> dict[str, Any]:
    """``RUNDIR/run.json``, validated (:class:`contracts.models.RunDoc`)."""
    from contracts.models import RunDoc

    run = Path(run_dir)
    if not run.is_dir():
        raise VigilError("not a directory", file=run)
    return read_model(run / paths.RUN, RunDoc)


def write_run_json(path: str | Path, doc: dict[str, Any]) -> None:
    """Write a run directory's JSON document (``run.json``, ``timing.json``,
    ``events.json``, ``scores.json`` …) as the pipelines always have: ``indent=2``,
    keys in insertion order, no trailing newline."""
    Path(path).write_text(json.dumps(doc, indent=2))


def write_run(run_dir: str | Path, doc: dict[str, Any]) -> dict[str, Any]:
    """Validate ``doc`` against :class:`contracts.models.RunDoc` and write
    ``RUNDIR/run.json``; returns ``doc``. The one writer of ``run.json``."""
    from contracts.models import RunDoc

    path = Path(run_dir) / paths.RUN
    validate(doc, RunDoc, path)
    write_run_json(path, doc)
    return doc


def write_events(path: str | Path, doc: dict[str, Any]) -> dict[str, Any]:
    """Validate an event report (:class:`contracts.models.EventsReport`) and write it
    (``events.json`` or ``events_no_context.json``); returns ``doc``."""
    from contracts.models import EventsReport

    validate(doc, EventsReport, path)
    write_run_json(path, doc)
    return doc


def write_scores(run_dir: str | Path, doc: dict[str, Any]) -> dict[str, Any]:
    """Validate ``doc`` (:class:`contracts.models.Scores`) and write ``scores.json``."""
    from contracts.models import Scores

    path = Path(run_dir) / paths.SCORES
    validate(doc, Scores, path)
    write_run_json(path, doc)
    return doc


def read_scores(run_dir: str | Path) -> dict[str, Any]:
    """``scores.json`` of a run directory, validated (:class:`contracts.models.Scores`)."""
    from contracts.models import Scores

    return read_model(Path(run_dir) / paths.SCORES, Scores)


def read_generation_record(bench_dir: str | Path, key: str) -> dict[str, Any] | None:
    """``DIR/datasets/<key>.generation.json`` of a bench directory, validated
    (:class:`contracts.models.GenerationRecord`); None when there is no such file (a
    dataset cached before records were written, or made outside ``vigil bench``).

    Raises:
        VigilError: the file exists but is unreadable, not JSON, or not a valid record.
    """
    from contracts.models import GenerationRecord

    path = Path(bench_dir) / paths.generation_record(key)
    if not path.is_file() and not path.is_symlink():
        return None
    return read_model(path, GenerationRecord)


def write_generation_record(bench_dir: str | Path, key: str, doc: dict[str, Any]) -> Path:
    """Validate ``doc`` (:class:`contracts.models.GenerationRecord`) and write it to
    ``DIR/datasets/<key>.generation.json`` atomically (a ``.partial`` file renamed into
    place: a reader never sees half a record); returns the path."""
    from contracts.models import GenerationRecord

    path = Path(bench_dir) / paths.generation_record(key)
    validate(doc, GenerationRecord, path)
    tmp = path.with_suffix(".partial")
    tmp.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path


def read_bench_results(bench_dir: str | Path) -> dict[str, Any]:
    """``DIR/results.json`` of a bench directory, validated
    (:class:`contracts.models.BenchResults`)."""
    from contracts.models import BenchResults

    return read_model(Path(bench_dir) / paths.BENCH_RESULTS, BenchResults)
