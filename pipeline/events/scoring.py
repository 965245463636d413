"""Scoring left-luggage reports against the truth (``truth/events.json``).

Both sides use the report shape ::

    {"events": [{"type": "warning"|"alarm", "frame": int, "luggage_id": ..., "owner_id": ...}],
     "luggage": [{"id": ..., "xy": [x, y]}], "persons_involved": int}

Pipeline ids differ from truth ids, so luggage items are matched by location:
each predicted item is paired one-to-one with the nearest truth item within
``radius_m`` (1 m, ground-plane metres), closest pairs first. An item without a
location on either side falls back to equal ids. Events are then matched within
each event type and matched luggage pair, one-to-one, smallest frame error first.
This left-luggage scoring sees only the ``warning`` and ``alarm`` records.

The scene event types (:data:`contracts.event_rules.SCENE_TYPES`) are scored per type by
:func:`score_event_types`: ids differ between truth and pipeline, so a predicted event
matches a truth event of its type within ``window_s`` (10 s) of it — for the luggage
types (theft, bag swap) also within ``radius_m`` (1.5 m) of its ``xy`` — one-to-one,
smallest frame error first.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from contracts.event_rules import LEFT_LUGGAGE_TYPES, SCENE_TYPES

__all__ = [
    "luggage_xy_error_m",
    "match_luggage",
    "score_event_types",
    "score_events",
    "score_left_luggage",
]

#: scene event types located by a bag (matched within a radius too)
LUGGAGE_TYPES = ("theft", "bag_swap")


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
    truth_event_ids = {
        e["luggage_id"] for e in truth.get("events", []) if e["type"] in LEFT_LUGGAGE_TYPES
    }
    pred_ids = {e["luggage_id"] for e in pred.get("events", []) if e["type"] in LEFT_LUGGAGE_TYPES}
    for pid in sorted(pred_ids - set(p_loc), key=str):
        if pid in truth_event_ids and pid not in t_loc and pid not in used_t:
            mapping[pid] = pid
            used_t.add(pid)
    return mapping


def score_events(
    pred: Mapping[str, Any], truth: Mapping[str, Any], radius_m: float = 1.0
) -> dict[str, Any]:
    """``{"matched": [{"type", "frame", "gt_frame", "error_frames"}], "missed": int,
    "false": int, "max_abs_error_frames": int | None}``; error = predicted − truth frame."""
    mapping = match_luggage(pred, truth, radius_m)
    pred_events = [e for e in pred.get("events", []) if e["type"] in LEFT_LUGGAGE_TYPES]
    truth_events = [e for e in truth.get("events", []) if e["type"] in LEFT_LUGGAGE_TYPES]
    candidates = sorted(
        (abs(int(p["frame"]) - int(t["frame"])), i, j)
        for i, p in enumerate(pred_events)
        for j, t in enumerate(truth_events)
        if p["type"] == t["type"] and mapping.get(p["luggage_id"], object()) == t["luggage_id"]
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


def _near(p: Mapping[str, Any], t: Mapping[str, Any], radius_m: float) -> bool:
    pxy, txy = p.get("xy"), t.get("xy")
    if pxy is None or txy is None:
        return True
    return bool(np.hypot(pxy[0] - txy[0], pxy[1] - txy[1]) <= radius_m)


def _score_type(
    pred: list[Mapping[str, Any]],
    truth: list[Mapping[str, Any]],
    window: int,
    radius_m: float | None,
) -> dict[str, Any]:
    cands = sorted(
        (abs(int(p["frame"]) - int(t["frame"])), i, j)
        for i, p in enumerate(pred)
        for j, t in enumerate(truth)
        if abs(int(p["frame"]) - int(t["frame"])) <= window
        and (radius_m is None or _near(p, t, radius_m))
    )
    used_p: set[int] = set()
    used_t: set[int] = set()
    matched = []
    for _, i, j in cands:
        if i in used_p or j in used_t:
            continue
        used_p.add(i)
        used_t.add(j)
        f, g = int(pred[i]["frame"]), int(truth[j]["frame"])
        matched.append({"frame": f, "gt_frame": g, "error_frames": f - g})
    matched.sort(key=lambda m: m["gt_frame"])
    err = [abs(m["error_frames"]) for m in matched]
    return {
        "truth": len(truth),
        "predicted": len(pred),
        "detected": len(matched),
        "missed": len(truth) - len(used_t),
        "false": len(pred) - len(used_p),
        "matched": matched,
        "median_abs_error_frames": float(np.median(err)) if err else None,
        "max_abs_error_frames": max(err, default=None),
    }


def score_event_types(
    pred: Mapping[str, Any],
    truth: Mapping[str, Any],
    fps: float = 25.0,
    window_s: float = 10.0,
    radius_m: float = 1.5,
    types: Sequence[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """Per scene event type: ``{"truth", "predicted", "detected", "missed", "false",
    "matched": [{"frame", "gt_frame", "error_frames"}], "median_abs_error_frames",
    "max_abs_error_frames"}`` (error = predicted − truth frame; module docstring).

    ``types``: default the scene types the truth was written for (its ``event_types``;
    none for a format-1 truth, which has no scene events).
    """
    if types is None:
        types = [t for t in truth.get("event_types", []) or [] if t in SCENE_TYPES]
    window = round(window_s * fps)
    out = {}
    for kind in types:
        p = [e for e in pred.get("events", []) if e["type"] == kind]
        t = [e for e in truth.get("events", []) if e["type"] == kind]
        out[kind] = _score_type(p, t, window, radius_m if kind in LUGGAGE_TYPES else None)
    return out
