"""Scoring left-luggage reports against the truth (``truth/events.json``).

Both sides use the report shape ::

    {"events": [{"type": "warning"|"alarm", "frame": int, "luggage_id": ..., "owner_id": ...}],
     "luggage": [{"id": ..., "xy": [x, y]}], "persons_involved": int}

Pipeline ids differ from truth ids, so luggage items are matched by location:
each predicted item is paired one-to-one with the nearest truth item within
``radius_m`` (1 m, ground-plane metres), closest pairs first. An item without a
location on either side falls back to equal ids. Events are then matched within
each event type and matched luggage pair, one-to-one, smallest frame error first.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["luggage_xy_error_m", "match_luggage", "score_events", "score_left_luggage"]


def _locations(report: Mapping[str, Any]) -> dict[Any, np.ndarray]:
    out: dict[Any, np.ndarray] = {}
    for item in report.get("luggage", []) or []:
        xy = item.get("xy")
        if xy is not None:
            out[item["id"]] = np.asarray(xy, dtype=float).reshape(2)
    return out


def match_luggage(
    pred: Mapping[str, Any], truth: Mapping[str, Any], radius_m: float = 1.0
) -> dict[Any, Any]:
    """Predicted luggage id → truth luggage id.

    Items with locations: greedy one-to-one nearest matching within ``radius_m``.
    Luggage ids that appear only in events (no location) match equal ids.
    """
    p_loc, t_loc = _locations(pred), _locations(truth)
    pairs = sorted(
        (float(np.linalg.norm(pxy - txy)), i, j)
        for i, (pid, pxy) in enumerate(p_loc.items())
        for j, (tid, txy) in enumerate(t_loc.items())
    )
    p_ids, t_ids = list(p_loc), list(t_loc)
    mapping: dict[Any, Any] = {}
    used_t: set[Any] = set()
    for d, i, j in pairs:
        if d > radius_m:
            break
        if p_ids[i] in mapping or t_ids[j] in used_t:
            continue
        mapping[p_ids[i]] = t_ids[j]
        used_t.add(t_ids[j])
    truth_event_ids = {e.get("luggage_id") for e in truth.get("events", [])}
    pred_event_ids = {e.get("luggage_id") for e in pred.get("events", [])} - {None}
    for pid in sorted(pred_event_ids - set(p_loc), key=str):
        if pid in truth_event_ids and pid not in t_loc and pid not in used_t:
            mapping[pid] = pid
            used_t.add(pid)
    return mapping


def score_events(
    pred: Mapping[str, Any], truth: Mapping[str, Any], radius_m: float = 1.0
) -> dict[str, Any]:
    """``{"matched": [{"type", "frame", "gt_frame", "error_frames"}], "missed": int,
    "false": int, "max_abs_error_frames": int | None}``; error = predicted − truth frame.
    A predicted event without ``luggage_id`` may match a truth event of any luggage item."""
    mapping = match_luggage(pred, truth, radius_m)
    pred_events = list(pred.get("events", []))
    truth_events = list(truth.get("events", []))
    candidates = sorted(
        (abs(int(p["frame"]) - int(t["frame"])), i, j)
        for i, p in enumerate(pred_events)
        for j, t in enumerate(truth_events)
        if p["type"] == t["type"]
        and (
            p.get("luggage_id") is None  # an event without luggage_id matches any bag
            or mapping.get(p["luggage_id"], object()) == t.get("luggage_id")
        )
    )
    used_p: set[int] = set()
    used_t: set[int] = set()
    matched: list[dict[str, Any]] = []
    for _, i, j in candidates:
        if i in used_p or j in used_t:
            continue
        used_p.add(i)
        used_t.add(j)
        p, t = pred_events[i], truth_events[j]
        matched.append(
            {
                "type": p["type"],
                "frame": int(p["frame"]),
                "gt_frame": int(t["frame"]),
                "error_frames": int(p["frame"]) - int(t["frame"]),
            }
        )
    matched.sort(key=lambda m: (m["gt_frame"], m["type"]))
    return {
        "matched": matched,
        "missed": len(truth_events) - len(used_t),
        "false": len(pred_events) - len(used_p),
        "max_abs_error_frames": max((abs(m["error_frames"]) for m in matched), default=None),
    }


def luggage_xy_error_m(pred: Mapping[str, Any], truth: Mapping[str, Any]) -> float | None:
    """Mean over truth luggage items of the distance (m) to the nearest predicted item.

    None when either side has no located luggage. Not limited to the matching
    radius, so a badly placed item shows as a large error rather than as None.
    """
    p_loc, t_loc = _locations(pred), _locations(truth)
    if not p_loc or not t_loc:
        return None
    p = np.stack(list(p_loc.values()))
    errors = [float(np.min(np.linalg.norm(p - txy, axis=1))) for txy in t_loc.values()]
    return float(np.mean(errors))


def score_left_luggage(
    pred: Mapping[str, Any], truth: Mapping[str, Any], radius_m: float = 1.0
) -> dict[str, Any]:
    """The left-luggage part of ``scores.json``: ``events``, ``luggage_xy_error_m``,
    ``persons_involved: {"detected", "truth"}``."""
    return {
        "events": score_events(pred, truth, radius_m),
        "luggage_xy_error_m": luggage_xy_error_m(pred, truth),
        "persons_involved": {
            "detected": int(pred.get("persons_involved", 0)),
            "truth": int(truth.get("persons_involved", 0)),
        },
    }
