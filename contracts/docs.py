"""Write ``docs/formats.md`` from the models and schemas: ``python -m contracts.docs``.

The document is generated, never edited by hand; ``tests/contracts/test_docs.py``
fails when the committed file is not what this module writes.
"""

from __future__ import annotations

import re
import sys
import types
import typing
from typing import Any, Literal, Union

from annotated_types import Ge, Gt, MaxLen, MinLen
from pydantic import BaseModel

from contracts import models, paths
from contracts.models import bench as m_bench
from contracts.models import dataset as m_dataset
from contracts.models import event_types as m_event_types
from contracts.models import run as m_run
from contracts.models import truth as m_truth
from contracts.schemas import TABLES, TableFormat

#: (heading, path template, models documented under it, free text)
Entry = tuple[str, str, tuple[type[BaseModel], ...], str]

DATASET: tuple[Entry | str, ...] = (
    ("Manifest", paths.MANIFEST, (models.Manifest, models.CameraSensor, models.LaserSensor), ""),
    (
        "Resolved spec",
        paths.SPEC,
        (models.SpecFile, m_dataset.SpecEnvironment, m_dataset.SpecFloor, m_dataset.SpecProp),
        "",
    ),
    "trajectories",
    "boxes",
    (
        "Event truth",
        paths.TRUTH_EVENTS,
        (models.TruthEvents, m_truth.TruthEvent, m_truth.TruthLuggage),
        "The PETS 2006 left-luggage rules (`contracts/pets_rules.py`) and the scene event "
        "rules (`contracts/event_rules.py`: loitering, theft, bag_swap, meeting, "
        "group_split) on true positions; the rule modules document them exactly. Format 2 "
        "(`events_format: 2`) adds the scene types to `events` and lists the types the "
        "truth was written for in `event_types` (scenes with a camera: all seven; without: "
        "warning and alarm); the warning and alarm records are those of format 1. A person "
        "is in the scene (loitering, meeting, group split) while the ground camera films "
        "it: more than 20 % of its body points inside the image and not hidden by a "
        "static prop, glimpses under 0.5 s dropped (`contracts.event_rules.filmed`; since "
        "session 8, before: its root point in the image). The truth of a dataset made "
        "before is re-derived without rendering by `python -m sim.rederive_truth DATASET`.",
    ),
    ("Objects", paths.OBJECTS, (models.Objects, m_truth.TruthObject), ""),
    ("Activities", paths.ACTIVITIES, (models.Activities, m_truth.Activity), ""),
    ("Interactions", paths.INTERACTIONS, (models.Interactions, m_truth.Interaction), ""),
    ("Anomalies", paths.ANOMALIES, (models.Anomalies,), ""),
    ("Camera calibration", paths.calibration("<cam>"), (models.Calibration,), ""),
    (
        "Frames",
        paths.frame("<cam>", 0).replace("000000", "NNNNNN"),
        (),
        "JPEG (quality from the spec, 85 by default), `width`×`height` of the camera, "
        "0-based frame index NNNNNN at the camera's fps (frame k is at t = k / fps s).",
    ),
    (
        "Instance masks",
        paths.mask("<cam>", 0).replace("000000", "NNNNNN"),
        (),
        "16-bit single-channel PNG, same size as the frame: pixel = object id, "
        "0 = background; carried luggage (in hand, on the shoulder, on the back or "
        "pulled on its wheels) carries its carrier's id until it is set down, and so does "
        "a person's own bag of the varied look (it is no luggage object). Glass panes "
        "hide nothing: a person behind glass keeps every pixel (their frames, rails and "
        "posts are opaque and do hide). With camera jitter the mask and the boxes move "
        "with the image.",
    ),
    (
        "Laser metadata",
        paths.laser_meta("<laser>"),
        (models.LaserMeta, models.LaserChunk, m_dataset.LaserPose),
        "",
    ),
    (
        "Laser scan chunks",
        paths.laser_chunk("<laser>", 0).replace("0000", "NNNN"),
        (),
        "`numpy.savez` archive (no pickles) of one chunk of S scans with B beams: `t` (S,) "
        "float64 s; `ranges` (S, B) float32 m (`+inf` no return within range_max, `-inf` "
        "closer than range_min, NaN dropout); `true_range` (S, B) float32 m; `hit_id` "
        "(S, B) int32 (0 background, object id, −1 nothing). Beam j points at bearing "
        "`angle_min + j·angle_increment` rad in the laser frame.",
    ),
)

RUN: tuple[Entry | str, ...] = (
    (
        "Run description",
        paths.RUN,
        (
            models.RunDoc,
            models.CameraReport,
            m_run.FrameGapEntry,
            models.LaserReport,
            m_run.ScanGapEntry,
        ),
        "",
    ),
    ("Timing", paths.TIMING, (models.Timing,), ""),
    "tracks_ground",
    (
        "Image tracks",
        paths.mot_tracks("<cam>"),
        (),
        "MOTChallenge text, one box per line: `frame,id,bb_left,bb_top,bb_width,bb_height,"
        "conf,x,y,z` with 1-based frames, pixels, and x,y,z = -1.",
    ),
    (
        "Event reports",
        f"{paths.EVENTS}, {paths.EVENTS_NO_CONTEXT}",
        (models.EventsReport, m_run.ReportEvent, m_run.ReportLuggage),
        "The event layer's report with the contextual rule on (`events.json`) and off; "
        "ids are pipeline track ids.",
    ),
    "posteriors",
    (
        "Event-type files",
        "pipeline/events/models/<type>.yaml",
        (
            m_event_types.EventTypeFile,
            m_event_types.EventEvidence,
            m_event_types.DecisionBlock,
            m_event_types.RuleBlock,
        ),
        "Not a run file: the data an event type is made of (shipped in the package, one "
        "per scene type); `pipeline/events/event_types.py` validates it.",
    ),
    (
        "Laser registration and activity",
        f"{paths.REGISTRATION}, {paths.ACTIVITY}",
        (),
        "Laser runs: estimated vs stored laser poses, and the activity-model results on "
        "the tracks (and on the truth, as an upper bound).",
    ),
    ("Scores", paths.SCORES, (models.Scores, m_run.TrackingBlock), ""),
)

BENCH: tuple[Entry | str, ...] = (
    (
        "Bench results",
        paths.BENCH_RESULTS,
        (
            models.BenchResults,
            m_bench.SuiteBlock,
            m_bench.CellRecord,
            m_bench.CellFailure,
        ),
        "Each cell's `scores` is its `cells/<cell>/scores.json` (the Scores model above) with "
        "a `cell` block: `id`, `dataset` (path), `dataset_key`, `timing` (`generate_s`: "
        "the recorded generation time below, `dataset_s`: this cell's generation or cache "
        "lookup, `run_s`; wall s).",
    ),
    (
        "Dataset generation time",
        paths.generation_record("<key>"),
        (models.GenerationRecord,),
        "Beside the cached dataset `datasets/<key>/` of a bench directory (`vigil bench "
        "--out DIR`), not in it: the dataset's manifest stays byte-identical across runs.",
    ),
)

EXTERNAL: tuple[Entry | str, ...] = (
    (
        "External events",
        "OUT/events.json",
        (models.ExternalEvents, m_run.ExternalEvent),
        "Results of another method, scored with `vigil score DATASET --events …`. Also "
        "`OUT/<camera>/tracks.txt` (as above), `OUT/ground.csv` (header `frame,id,x,y`, "
        "optional `t`, `class`: any truth class, person, luggage, trolley, pushchair or bicycle; "
        "world m) and `OUT/laser_tracks.csv` (header `t,id,x,y`; t "
        "in s, world m).",
    ),
)


def _constraint(meta: list[Any]) -> str:
    """Constraints of a field in words: ``> 0``, ``≥ 0``, ``len 3``, ``finite``, a pattern."""
    bits = []
    lo = next((m.min_length for m in meta if isinstance(m, MinLen)), None)
    hi = next((m.max_length for m in meta if isinstance(m, MaxLen)), None)
    if lo is not None and lo == hi:
        bits.append(f"len {lo}")
    else:
        bits += [f"len ≥ {lo}"] if lo else []
        bits += [f"len ≤ {hi}"] if hi is not None else []
    for m in meta:
        if isinstance(m, Gt):
            bits.append(f"> {m.gt}")
        elif isinstance(m, Ge):
            bits.append(f"≥ {m.ge}")
        elif getattr(m, "allow_inf_nan", None) is False:
            bits.append("finite")
        elif getattr(m, "pattern", None):
            bits.append(f"`{m.pattern}`")
    return ", ".join(bits)


def type_name(tp: Any) -> str:
    """A short readable name of a field's type, with its constraints."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *meta = typing.get_args(tp)
        flat = [x for m in meta for x in (getattr(m, "metadata", None) or [m])]
        c = _constraint(flat)
        return f"{type_name(base)} ({c})" if c else type_name(base)
    if origin in (Union, types.UnionType):
        return " \\| ".join(type_name(a) for a in typing.get_args(tp))
    if origin is Literal:
        return " \\| ".join(f"`{a}`" for a in typing.get_args(tp))
    if origin in (list, dict):
        return f"{origin.__name__}[{', '.join(type_name(a) for a in typing.get_args(tp))}]"
    if tp is type(None):
        return "null"
    return getattr(tp, "__name__", str(tp))


def md(text: str) -> str:
    """reST docstring text as Markdown: ````x```` → ```x```, ``:func:`x``` → ```x```."""
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"`\1`", text)
    return text.replace("``", "`")


def model_table(model: type[BaseModel]) -> list[str]:
    """Markdown of one model: its docstring and a field table."""
    doc = md(" ".join((model.__doc__ or "").split()))
    extra = model.model_config.get("extra")
    lines = [f"**{model.__name__}** — {doc}", ""]
    if extra == "allow":
        lines += ["Other fields may be present (kept, not checked).", ""]
    lines += ["| field | type | required | meaning |", "|---|---|---|---|"]
    for name, f in model.model_fields.items():
        req = "yes" if f.is_required() else f"no (default `{f.get_default()!r}`)"
        if f.default_factory is not None:
            req = "no"
        desc = md(f.description or "").replace("|", "\\|")
        tname = type_name(f.annotation)
        c = _constraint(list(f.metadata))
        lines.append(f"| `{name}` | {tname}{f' ({c})' if c else ''} | {req} | {desc} |")
    return [*lines, ""]


def table_section(fmt: TableFormat) -> list[str]:
    """Markdown of one parquet format."""
    lines = [f"### `{fmt.template}`", "", fmt.summary, ""]
    lines += ["| column | type | meaning |", "|---|---|---|"]
    for f in fmt.schema:
        lines.append(f"| `{f.name}` | {f.type} | {fmt.columns.get(f.name, '')} |")
    for f in fmt.optional:
        lines.append(f"| `{f.name}` (optional) | {f.type} | {fmt.columns.get(f.name, '')} |")
    return [*lines, ""]


def _section(entries: tuple[Entry | str, ...]) -> list[str]:
    out: list[str] = []
    for e in entries:
        if isinstance(e, str):
            out += table_section(TABLES[e])
            continue
        heading, template, ms, text = e
        out += [f"### `{template}` — {heading}", ""]
        if text:
            out += [text, ""]
        for m in ms:
            out += model_table(m)
    return out


def render() -> str:
    """The whole ``docs/formats.md``."""
    head = [
        "# vigil file formats",
        "",
        "<!-- generated by `python -m contracts.docs > docs/formats.md`; do not edit -->",
        "",
        "Every file of a dataset and of a run directory. Path templates are in",
        "`contracts/paths.py`, parquet schemas in `contracts/schemas.py`, the models of the",
        "JSON files in `contracts/models/`, and one reader/writer per file in",
        "`contracts/io.py`; `contracts.check.check_dataset` / `check_run` validate a whole",
        "directory. Units: metres, seconds, radians, pixels; world frame z up, ground z = 0.",
        "Frames are 0-based everywhere except in MOTChallenge text files (1-based).",
        "",
        "```",
        "Dataset directory"
        + md(paths.__doc__ or "").split("Dataset directory")[1].rstrip().replace("::", ":"),
        "```",
        "",
        "## Dataset directory",
        "",
    ]
    body = [*_section(DATASET), "## Run directory", "", *_section(RUN)]
    body += ["## Bench directory", "", *_section(BENCH)]
    body += ["## External results", "", *_section(EXTERNAL)]
    return "\n".join(head + body).rstrip() + "\n"


if __name__ == "__main__":
    sys.stdout.write(render())
