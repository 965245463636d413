"""The one error type that user-facing failures are reported with.

A :class:`VigilError` carries the file, the field and the problem, so that the
CLI can print a single clear line (no traceback) and exit non-zero.
"""

from __future__ import annotations

from pathlib import Path


class VigilError(Exception):
    """A user-facing error that names the file, the field and the problem.

    Args:
        problem: what is wrong, in words a user can act on.
        file: the file the problem was found in (a spec, a dataset file, ...).
        field: dotted/indexed path of the offending field, e.g.
            ``actors[0].timeline[2].walk.speed``.
    """

    #: process exit status of the CLI for this error: 2 = bad input or usage
    exit_code = 2

    def __init__(self, problem: str, *, file: str | Path | None = None, field: str | None = None):
        self.problem = problem
        self.file = str(file) if file is not None else None
        self.field = field
        super().__init__(self.message)

    @property
    def message(self) -> str:
        parts = [p for p in (self.file, self.field) if p]
        return ": ".join([*parts, self.problem])

    def with_file(self, file: str | Path) -> VigilError:
        """Return a copy that names ``file`` if this error does not yet name one."""
        if self.file is not None:
            return self
        return VigilError(self.problem, file=file, field=self.field)


class WorkFailed(VigilError):
    """The work ran and something failed (exit status 1, not 2): failed bench cells, more
    unreadable frames than the threshold, a dataset that changed while it was read."""

    exit_code = 1
