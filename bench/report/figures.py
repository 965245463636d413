"""Figure plumbing of the report: Agg backend, deterministic PNGs, the too-little-data rule.

Every plot of the report is a function that returns a :class:`Figure` (a PNG written into
the report's ``figures/`` directory, referenced relatively from ``report.md`` and
``report.html``) or a :class:`Shortfall` (a sentence saying which data were too few, shown
in its place). Each plot module defines its minimum as a named constant next to the plot.

PNGs are deterministic: fixed size and DPI, and no ``Software`` (matplotlib version) text
chunk; matplotlib's PNG writer stores no time stamp, so the same inputs give the same
bytes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

#: resolution of every PNG (dots per inch)
DPI = 100
#: sub-directory of the bench directory that holds the report's PNGs
FIGURE_DIR = "figures"
#: colours: truth and pipeline, everywhere in the report
TRUTH_COLOUR = "#1b9e3a"
PIPELINE_COLOUR = "#d6336c"
REFERENCE_COLOUR = "#3b5bdb"


@dataclass(frozen=True)
class Figure:
    """A written PNG (``path``, inside the figure directory) and its caption."""

    path: Path
    caption: str


@dataclass(frozen=True)
class Shortfall:
    """A plot replaced by a sentence: ``title`` of the plot, ``reason`` (one sentence)."""

    title: str
    reason: str


Plot = Figure | Shortfall


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend, with a fixed style (no user rc files)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    matplotlib.rcdefaults()
    matplotlib.rcParams.update({"font.size": 9, "axes.titlesize": 10, "legend.fontsize": 7})
    return plt


def save(fig: MplFigure, fig_dir: Path, name: str, caption: str) -> Figure:
    """Write ``fig`` as ``fig_dir/name.png`` (deterministic bytes), close it, return it."""
    plt = pyplot()
    fig_dir.mkdir(parents=True, exist_ok=True)
    path = fig_dir / f"{name}.png"
    fig.savefig(path, dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    return Figure(path, caption)


def markdown(plot: Plot, base: Path) -> list[str]:
    """Markdown lines of a plot: the image (path relative to ``base``) and its caption, or
    the shortfall sentence."""
    if isinstance(plot, Shortfall):
        return [f"*{plot.title}*: {plot.reason}", ""]
    rel = plot.path.relative_to(base).as_posix()
    return [f"![{plot.caption}]({rel})", "", f"*{plot.caption}*", ""]


def safe_name(text: str) -> str:
    """``text`` reduced to ``[A-Za-z0-9._-]`` for a file name."""
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in text)
