"""Run the left-luggage event layer on ground-plane tracks and write its outputs.

Files written into a run directory:

* ``events.json`` — the report in the shape of ``truth/events.json``:
  ``{"events": [{"type", "frame", "luggage_id", "owner_id"}, ...], "luggage": [{"id", "xy"}],
  "persons_involved": int, "drop_offs": [...], "event_types": [...]}`` (ids are pipeline
  track ids); ``events`` holds the warnings and alarms and the scene events of every
  shipped event type (:mod:`pipeline.events.scene`), in frame order;
* ``events_no_context.json`` — the same with the contextual rule off (the paper's
  Table 2 ablation: every luggage–human pair goes to the abandon model), plus
  ``counts`` (tracked persons / luggage, drop-off, warning and alarm events);
* ``posteriors.parquet`` — the posteriors of the run with the contextual rule, long
  form, one row per (model, luggage_id, human_id, frame): ``model`` is "drop_off",
  "warning" or "alarm", ``posterior`` is P(H | E). Drop-off rows are kept only for
  pairs whose posterior ever exceeds 0.5 (the others are ≤ 0.5 throughout); abandon
  rows only where the model was evaluated (non-NaN).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from contracts import paths, schemas
from contracts.event_rules import LEFT_LUGGAGE_TYPES, SCENE_TYPES, sort_events
from contracts.io import write_events
from pipeline.events.left_luggage import LeftLuggageConfig, LeftLuggageResult, detect_left_luggage
from pipeline.events.scene import detect_scene_events
from pipeline.events.tracks import GroundTracks

__all__ = ["event_counts", "posterior_table", "run_events"]


def posterior_table(result: LeftLuggageResult) -> pa.Table:
    """Long-form posterior table of one :class:`LeftLuggageResult` (see module docstring)."""
    cols: dict[str, list[Any]] = {
        "model": [],
        "luggage_id": [],
        "human_id": [],
        "frame": [],
        "posterior": [],
    }

    def add(model: str, lid: int, hid: int, post: np.ndarray) -> None:
        keep = np.flatnonzero(np.isfinite(post))
        cols["model"].extend([model] * keep.size)
        cols["luggage_id"].extend([int(lid)] * keep.size)
        cols["human_id"].extend([int(hid)] * keep.size)
        cols["frame"].extend(result.frames[keep].astype(int).tolist())
        cols["posterior"].extend(post[keep].astype(float).tolist())

    for (lid, hid), post in sorted(result.drop_off_posterior.items()):
        if np.nanmax(post, initial=0.0) > 0.5:
            add("drop_off", lid, hid, post)
    for (level, lid, hid), post in sorted(result.abandon_posterior.items()):
        add(level, lid, hid, post)
    return pa.table(cols, schema=schemas.POSTERIORS)


def event_counts(tracks: GroundTracks, result: LeftLuggageResult) -> dict[str, int]:
    """Table-2-style counts: tracked persons / luggage, drop-off, warning and alarm events."""
    return {
        "tracked_persons": int(tracks.ids("human").size),
        "tracked_luggage": int(tracks.ids("luggage").size),
        "drop_off_events": len(result.drop_offs),
        "warning_events": sum(e["type"] == "warning" for e in result.events),
        "alarm_events": sum(e["type"] == "alarm" for e in result.events),
    }


def _empty_report() -> dict[str, Any]:
    return {"events": [], "luggage": [], "persons_involved": 0, "drop_offs": []}


def run_events(
    tracks: GroundTracks,
    run_dir: str | Path,
    config: LeftLuggageConfig | None = None,
    scene_tracks: GroundTracks | None = None,
) -> dict[str, Any]:
    """Detect left luggage with and without the contextual rule; write the run files.

    Args:
        tracks: ground-plane tracks (metres, world frame; ``kind`` human/luggage).
        run_dir: directory to write ``events.json``, ``events_no_context.json`` and
            ``posteriors.parquet`` into (created if needed).
        config: event-model parameters (``contextual_rule`` is forced on, then off).
        scene_tracks: the tracks the scene event types run on (default ``tracks``; the
            oracle gives every person in view, :mod:`bench.oracle_scene`). Their luggage
            ids must be those of ``tracks`` (the owners come from its drop-offs).

    Returns:
        The ``events.json`` report (contextual rule on).
    """
    cfg = config or LeftLuggageConfig()
    out = Path(run_dir)
    out.mkdir(parents=True, exist_ok=True)
    reports: dict[bool, dict[str, Any]] = {}
    result_ctx: LeftLuggageResult | None = None
    grid = None
    if len(tracks):
        grid = cfg.grid(tracks)
    for ctx in (True, False):
        c = dataclasses.replace(cfg, contextual_rule=ctx)
        if len(tracks) == 0:
            report = _empty_report()
            counts = {
                "tracked_persons": 0,
                "tracked_luggage": 0,
                "drop_off_events": 0,
                "warning_events": 0,
                "alarm_events": 0,
            }
        else:
            result = detect_left_luggage(grid, c)
            report = result.to_dict()
            counts = event_counts(tracks, result)
            if ctx:
                result_ctx = result
        report["contextual_rule"] = ctx
        report["counts"] = counts
        reports[ctx] = report
    if result_ctx is not None and grid is not None:
        owners = {int(d["luggage_id"]): int(d["owner_id"]) for d in result_ctx.drop_offs}
        scene_grid = grid
        if scene_tracks is not None and len(scene_tracks):
            scene_grid = cfg.grid(scene_tracks)
        scene = detect_scene_events(scene_grid, owners, handoff=cfg.handoff())
        reports[True]["events"] = sort_events([*reports[True]["events"], *scene])
    reports[True]["event_types"] = [*LEFT_LUGGAGE_TYPES, *SCENE_TYPES]
    write_events(out / paths.EVENTS, reports[True])
    write_events(out / paths.EVENTS_NO_CONTEXT, reports[False])
    if result_ctx is not None:
        pq.write_table(posterior_table(result_ctx), out / paths.POSTERIORS)
    return reports[True]
