"""Users' methods inside suites: a suite pipeline that is an external command or a
Python entry point instead of vigil's own pipeline.

In a suite file (see :mod:`bench.suite`)::

    pipelines:
      - {name: default}                                       # vigil's built-in pipeline
      - {name: sort, command: "{python} -m sort_tracker {dataset} {out}"}
      - {name: mine, module: "my_tracker:run", timeout: 600}  # my_tracker.run(dataset, out)

Exactly one of: the built-in pipeline (``config`` / ``from_truth``), ``command``, or
``module``. Both external kinds run in a child process whose working directory is the
directory of the suite file (so relative paths and modules next to the suite work):

* ``command`` is split with :func:`shlex.split` (no shell: no pipes, globs or ``$VAR``)
  and each word's placeholders are filled in: ``{dataset}`` (the dataset directory,
  absolute), ``{out}`` (the empty result directory to fill, absolute), ``{camera}``
  (the dataset's first camera, e.g. ``cam3``), ``{seed}`` (the cell's seed) and
  ``{python}`` (the interpreter running vigil). ``{dataset}`` and ``{out}`` are
  required; ``{{`` / ``}}`` are literal braces.
* ``module: "package.module:function"`` calls ``function(dataset: Path, out: Path) -> None``
  in a fresh ``{python}`` process (the suite's directory first on ``sys.path``), so a
  crash, ``sys.exit``, leaked memory or a hang cannot take the bench down with it.

The method writes any subset of the result files (``OUT/<camera>/tracks.txt``,
``OUT/ground.csv``, ``OUT/events.json``, ``OUT/laser_tracks.csv``; formats in the
README; :mod:`bench.result_files`), which :func:`bench.score.score_results` scores
exactly as ``vigil score DATASET --tracks … --ground …`` would. Its standard output and
error go to ``CELL/method.log``. A non-zero exit status, a timeout (``timeout``, s,
default 3600; the whole process group is killed) or no result file at all make the cell
fail with the end of the log in the error.

Caching: the cell directory name carries a hash of the ``command`` / ``module`` string,
so changing it runs the cell again; editing the method's code does not (delete
``DIR/cells/<cell>`` or rename the pipeline).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import re
import shlex
import shutil
import signal
import string
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

from contracts.errors import VigilError

__all__ = [
    "PLACEHOLDERS",
    "check_pipeline",
    "fingerprint",
    "method_argv",
    "run_external",
]

#: placeholders a ``command`` may use (see the module docstring)
PLACEHOLDERS = ("dataset", "out", "camera", "seed", "python")
_REQUIRED = ("dataset", "out")
_ENTRY_RE = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*$")
_LOG_TAIL_LINES = 8
_LOG_TAIL_CHARS = 800
_LOG_HEADER = "# vigil runs:"

# Run in a fresh interpreter (``python -c``: the working directory is sys.path[0]).
_ENTRY_RUN = (
    "import importlib, sys\n"
    "from pathlib import Path\n"
    "fn = getattr(importlib.import_module(sys.argv[1]), sys.argv[2])\n"
    "fn(Path(sys.argv[3]), Path(sys.argv[4]))\n"
)
_ENTRY_CHECK = (
    "import importlib, sys\n"
    "mod, name = sys.argv[1], sys.argv[2]\n"
    "try:\n"
    "    m = importlib.import_module(mod)\n"
    "except Exception as exc:\n"
    "    print(f'cannot import {mod!r}: {type(exc).__name__}: {exc}'); sys.exit(3)\n"
    "fn = getattr(m, name, None)\n"
    "if not callable(fn):\n"
    "    print(f'module {mod!r} has no function {name!r}'); sys.exit(3)\n"
)


class ExternalSpec(Protocol):
    """The fields of :class:`bench.suite.PipelineSpec` this module reads."""

    name: str
    command: str | None
    module: str | None
    timeout: float
    config: dict[str, Any]
    from_truth: bool


def fingerprint(pl: ExternalSpec) -> str:
    """8 hex digits identifying an external method by its ``command`` / ``module`` string."""
    key = json.dumps({"command": pl.command, "module": pl.module}, sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:8]


def _split(command: str) -> list[str]:
    try:
        words = shlex.split(command)
    except ValueError as exc:  # "No closing quotation", "No escaped character"
        raise VigilError(f"cannot be split into words: {exc}", field="command") from None
    if not words:
        raise VigilError("is empty", field="command")
    return words


def _placeholders(word: str) -> set[str]:
    """Names of the ``{…}`` placeholders in one word (ValueError on unbalanced braces)."""
    names = set()
    for _, name, spec, conv in string.Formatter().parse(word):
        if name is None:
            continue
        if name not in PLACEHOLDERS or spec or conv:
            raise VigilError(
                f"unknown placeholder {{{name}{'!' + conv if conv else ''}"
                f"{':' + spec if spec else ''}}}; known: "
                + ", ".join(f"{{{p}}}" for p in PLACEHOLDERS),
                field="command",
            )
        names.add(name)
    return names


def check_command(command: str, workdir: Path) -> None:
    """Check a ``command`` before anything runs: it splits into words, uses only known
    placeholders (and both ``{dataset}`` and ``{out}``), and its program exists.

    Raises:
        VigilError: with ``field="command"``.
    """
    words = _split(command)
    used: set[str] = set()
    for w in words:
        try:
            used |= _placeholders(w)
        except ValueError as exc:  # "Single '}' encountered in format string"
            raise VigilError(f"bad braces in {w!r}: {exc}", field="command") from None
    missing = [f"{{{p}}}" for p in _REQUIRED if p not in used]
    if missing:
        raise VigilError(f"must contain {' and '.join(missing)}", field="command")
    prog = words[0]
    if prog == "{python}":
        return
    if "{" in prog:
        raise VigilError(f"the program {prog!r} may not be a placeholder", field="command")
    found = (workdir / prog).is_file() if os.sep in prog else shutil.which(prog) is not None
    if not found:
        raise VigilError(
            f"program {prog!r} not found (PATH, or relative to {workdir})", field="command"
        )


def check_entry_point(entry: str, workdir: Path) -> None:
    """Check ``module:function`` before anything runs: the module imports (in a child
    interpreter whose working directory is ``workdir``) and has that function.

    Raises:
        VigilError: with ``field="module"``.
    """
    if not _ENTRY_RE.match(entry):
        raise VigilError(f"{entry!r} is not of the form package.module:function", field="module")
    mod, name = entry.split(":")
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _ENTRY_CHECK, mod, name],
            cwd=workdir,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise VigilError(f"importing {mod!r} took over 120 s", field="module") from None
    if proc.returncode != 0:
        lines = (proc.stdout + proc.stderr).strip().splitlines() or ["import failed"]
        raise VigilError(lines[-1], field="module")


def check_pipeline(pl: ExternalSpec, workdir: Path) -> None:
    """Check one suite pipeline: exactly one of built-in / ``command`` / ``module``, and
    that the external method can be run (:func:`check_command`, :func:`check_entry_point`).

    Raises:
        VigilError: the field relative to the pipeline (``command``, ``module``, ``config``).
    """
    if pl.command is not None and pl.module is not None:
        raise VigilError("give either command or module, not both", field="module")
    if pl.command is None and pl.module is None:
        return
    kind = "command" if pl.command is not None else "module"
    if pl.config:
        raise VigilError(
            f"overrides the built-in pipeline; not allowed with {kind}", field="config"
        )
    if pl.from_truth:
        raise VigilError(
            f"is for the built-in pipeline; not allowed with {kind}", field="from_truth"
        )
    if pl.command is not None:
        check_command(pl.command, workdir)
    else:
        check_entry_point(str(pl.module), workdir)


def _cameras(dataset: Path) -> list[dict[str, Any]]:
    """The camera entries of the dataset's manifest (name, frames, ...), in order."""
    from sim.dataset import read_json

    sensors = read_json(dataset / "manifest.json").get("sensors", [])
    return [s for s in sensors if isinstance(s, dict) and s.get("type") == "camera"]


def method_argv(pl: ExternalSpec, dataset: Path, out: Path, seed: int) -> list[str]:
    """The child process's argument vector for a cell (placeholders filled in)."""
    if pl.module is not None:
        mod, name = pl.module.split(":")
        return [sys.executable, "-c", _ENTRY_RUN, mod, name, str(dataset), str(out)]
    words = _split(str(pl.command))
    used = set().union(*(_placeholders(w) for w in words))
    values: dict[str, str] = {
        "dataset": str(dataset),
        "out": str(out),
        "seed": str(seed),
        "python": sys.executable,
    }
    if "camera" in used:
        cams = _cameras(dataset)
        if not cams:
            raise VigilError("{camera}: the dataset has no camera", field="command")
        values["camera"] = str(cams[0]["name"])
    return [w.format(**values) for w in words]


def _log_tail(log: Path) -> str:
    try:
        text = log.read_text(errors="replace")
    except OSError:
        return ""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if lines and lines[0].startswith(_LOG_HEADER):
        lines = lines[1:]
    tail = " | ".join(lines[-_LOG_TAIL_LINES:])
    return tail[-_LOG_TAIL_CHARS:]


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """End the child's whole process group: SIGTERM, then SIGKILL after 5 s."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=5)
            return
        except subprocess.TimeoutExpired:
            continue


def _die_with_parent() -> Callable[[], object] | None:
    """A ``preexec_fn`` asking Linux to SIGTERM the child when this process dies
    (``prctl(PR_SET_PDEATHSIG)``, kept across ``exec``); None elsewhere. The libc
    function is looked up here, in the parent, so the forked child only makes one
    foreign call (no import, no lock: safe beside the progress bar's thread)."""
    from sim.worker_lifetime import PR_SET_PDEATHSIG, libc_prctl

    prctl = libc_prctl()
    if prctl is None:
        return None
    return functools.partial(prctl, PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)


def run_method(
    argv: list[str], workdir: Path, log: Path, timeout: float, name: str, shown: str = ""
) -> float:
    """Run the method's process (own session, dies with this process, unbuffered Python
    output so the log is complete even after a kill); returns its wall time in seconds.
    ``shown``: how the log's first line names the method (default: the argv).

    Raises:
        VigilError: the program cannot start, exits non-zero or times out (with the log tail).
    """
    t0 = time.perf_counter()
    with log.open("wb") as fh:
        fh.write(f"{_LOG_HEADER} {shown or shlex.join(argv)} (in {workdir})\n".encode())
        fh.flush()
        try:
            proc = subprocess.Popen(
                argv,
                cwd=workdir,
                env={**os.environ, "PYTHONUNBUFFERED": "1"},
                stdin=subprocess.DEVNULL,
                stdout=fh,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                preexec_fn=_die_with_parent(),
            )
        except OSError as exc:
            raise VigilError(
                f"pipeline {name!r}: cannot start {argv[0]!r}: {exc.strerror}", file=log
            ) from None
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            raise VigilError(
                f"pipeline {name!r}: timed out after {timeout:g} s; log: {_log_tail(log)}",
                file=log,
            ) from None
        finally:
            if proc.poll() is None:  # interrupted: do not leave the method running
                _kill_group(proc)
    if code != 0:
        why = f"killed by signal {-code}" if code < 0 else f"exited with status {code}"
        raise VigilError(f"pipeline {name!r}: {why}; log: {_log_tail(log)}", file=log)
    return time.perf_counter() - t0


def run_external(
    pl: ExternalSpec, workdir: Path, dataset: Path, cell_dir: Path, seed: int
) -> dict[str, Any]:
    """Run an external method on ``dataset`` into ``cell_dir/out`` and score its result
    files; returns the scores document (``cell`` is added by the caller).

    Raises:
        VigilError: the method failed (see :func:`run_method`) or wrote no result file.
    """
    from bench.score import result_files_in, score_results

    out = cell_dir / "out"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    log = cell_dir / "method.log"
    argv = method_argv(pl, dataset, out, seed)
    shown = f"module {pl.module} ({sys.executable})" if pl.module else ""
    wall = run_method(argv, workdir, log, pl.timeout, pl.name, shown)
    results = result_files_in(out)
    if results.empty():
        raise VigilError(
            f"pipeline {pl.name!r}: wrote no result file (<camera>/tracks.txt, ground.csv, "
            f"events.json, laser_tracks.csv); log: {_log_tail(log)}",
            file=out,
        )
    scores = score_results(dataset, results)
    frames = _frames(dataset)
    scores["source"] = pl.name
    scores["timing"] = {
        "frames": frames,
        "total_s": wall,
        "frames_per_s": frames / wall if frames and wall > 0 else None,
        "stages_ms_per_frame": {},
    }
    scores["method"] = {
        "command": pl.command,
        "module": pl.module,
        "argv": argv,
        "cwd": str(workdir),
        "log": str(log),
    }
    return scores


def _frames(dataset: Path) -> int | None:
    """Frames of the dataset's first camera (None for a laser-only dataset)."""
    cams = _cameras(dataset)
    return int(cams[0]["frames"]) if cams else None
