"""Exact left-luggage truth: the PETS 2006 rules applied to true positions.

:func:`events_document` also merges the scene event records (loitering, theft, bag
swap, meeting, group split: :mod:`sim.truth_scene`, rules in
:mod:`contracts.event_rules`) into the one ``events`` list (format 2).

The rules themselves are :mod:`contracts.pets_rules` (shared with the event layer);
this module builds their inputs from the simulator's trajectories. Definitions (all
distances on the ground plane, between the person's root position — the point on the
floor between the feet — and the bag's centre):

* **Owner**: the person who brings the bag into the scene (its first carrier).
* **Left**: the bag is on the floor (set down, not carried).
* **Owner attendance**: the owner is within the rule's distance of the bag
  (2 m for the warning rule, 3 m for the alarm rule). An owner who has left
  the scene is infinitely far away.
* **Second-party attendance**: a person other than the owner stays within
  :data:`ATTEND_RADIUS_M` (1.0 m) of the bag for at least
  :data:`ATTEND_MIN_S` (2.0 s) without a break. Every frame of such an
  episode is attended; a passer-by who is within 1 m for less than 2 s does
  not attend.
* **Unattended run** for distance D: consecutive frames at which the bag is
  left, the owner is farther than D and no second party attends.
* **Warning (alarm)**: if an unattended run for 2 m (3 m) starts at frame s
  and lasts through frame s + 30·fps, the event fires at frame s + 30·fps —
  the first frame at which the bag has been unattended for 30 consecutive
  seconds. Each rule fires at most once per bag; a run that starts at the
  bag's first frame on the floor (never attended: no owner) fires nothing.
* **Persons involved**: the owner plus every other person who comes within
  :data:`INVOLVED_RADIUS_M` (3 m) of the bag between the frame it is first set
  down and the alarm frame (or the last frame it is left, if no alarm fires).
* **Luggage location**: the median ground position of the bag while it is left.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from contracts.event_rules import (
    LEFT_LUGGAGE_TYPES,
    PRESENCE_DEFINITION,
    RULE_DEFAULTS,
    SCENE_TYPES,
    sort_events,
)
from contracts.pets_rules import (
    ALARM_M,
    ATTEND_MIN_S,
    ATTEND_RADIUS_M,
    INVOLVED_RADIUS_M,
    UNATTENDED_S,
    WARNING_M,
    frames_for,
    involved_mask,
    second_party_attendance,
    unattended_event_frames,
)


@dataclass(frozen=True)
class LuggageTruth:
    luggage_id: int
    owner_id: int | None
    xy: tuple[float, float] | None
    warning_frame: int | None
    alarm_frame: int | None
    drop_frame: int | None
    persons_involved: list[int]


def _dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise distance of (F, 2) arrays; NaN rows (absent) give +inf."""
    d = np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])
    return np.where(np.isnan(d), np.inf, d)


def second_party_attended(
    lug_xy: np.ndarray, others: dict[int, np.ndarray], fps: float
) -> np.ndarray:
    """(F,) bool: some non-owner person attends the bag at this frame
    (:func:`contracts.pets_rules.second_party_attendance`)."""
    if not others:
        return np.zeros(len(lug_xy), bool)
    d = np.stack([_dist(xy, lug_xy) for xy in others.values()])
    return second_party_attendance(d, fps, ATTEND_RADIUS_M, ATTEND_MIN_S).any(axis=0)


def luggage_truth(
    luggage_id: int,
    frames: np.ndarray,
    lug_xy: np.ndarray,
    owner_id: int | None,
    owner_xy: np.ndarray | None,
    others: dict[int, np.ndarray],
    fps: float,
) -> LuggageTruth:
    """Apply the PETS rules to one bag.

    Args:
        frames: (F,) consecutive camera frame numbers.
        lug_xy: (F, 2) bag position while left on the floor, NaN otherwise, m.
        owner_xy: (F, 2) owner position, NaN while absent; None if the bag has no owner.
        others: person id → (F, 2) positions (NaN while absent) of everyone but the owner.
        fps: frame rate, Hz.
    """
    left = ~np.isnan(lug_xy[:, 0])
    if not left.any():
        return LuggageTruth(
            luggage_id, owner_id, None, None, None, None, [owner_id] if owner_id is not None else []
        )
    d_owner = _dist(owner_xy, lug_xy) if owner_xy is not None else np.full(len(frames), np.inf)
    attended = second_party_attended(lug_xy, others, fps)
    events: dict[str, int | None] = {}
    first = int(np.flatnonzero(left)[0])
    last = int(np.flatnonzero(left)[-1])
    n = frames_for(UNATTENDED_S, fps)
    for name, radius in (("warning", WARNING_M), ("alarm", ALARM_M)):
        idx = unattended_event_frames(left & (d_owner > radius) & ~attended, first, n)
        events[name] = int(frames[idx[0]]) if idx else None
    end = int(np.searchsorted(frames, events["alarm"])) if events["alarm"] is not None else last
    involved = [owner_id] if owner_id is not None else []
    pids = sorted(others)
    if pids:
        d_others = np.stack([_dist(others[p], lug_xy) for p in pids])
        near = involved_mask(d_others, first, end, INVOLVED_RADIUS_M)
        involved += [p for p, k in zip(pids, near.tolist(), strict=True) if k]
    med = np.median(lug_xy[left], axis=0)
    return LuggageTruth(
        luggage_id,
        owner_id,
        (float(med[0]), float(med[1])),
        events["warning"],
        events["alarm"],
        int(frames[first]),
        involved,
    )


def events_document(
    truths: list[LuggageTruth],
    targets: dict[str, object] | None = None,
    frame_tol: int = 1,
    xy_tol_m: float = 0.05,
    scene: list[dict[str, object]] | None = None,
) -> dict[str, object]:
    """The ``truth/events.json`` document (format: docs/formats.md) plus a check against targets.

    ``scene``: the scene event records (:func:`sim.truth_scene.scene_events`), or None
    when the scene has no camera (then ``event_types`` lists warning and alarm only).
    The warning and alarm records do not depend on ``scene``.
    """
    events: list[dict[str, object]] = []
    persons: set[int] = set()
    luggage = []
    for lt in truths:
        for kind in ("warning", "alarm"):
            f = lt.warning_frame if kind == "warning" else lt.alarm_frame
            if f is not None:
                events.append(
                    {"type": kind, "frame": f, "luggage_id": lt.luggage_id, "owner_id": lt.owner_id}
                )
        if lt.xy is not None:
            luggage.append(
                {
                    "id": lt.luggage_id,
                    "xy": [round(lt.xy[0], 4), round(lt.xy[1], 4)],
                    "owner_id": lt.owner_id,
                    "drop_frame": lt.drop_frame,
                }
            )
            persons.update(lt.persons_involved)
    events.sort(key=lambda e: (e["frame"], e["type"]))  # type: ignore[arg-type,return-value]
    types = list(LEFT_LUGGAGE_TYPES)
    if scene is not None:
        events = sort_events([*events, *scene])
        types += list(SCENE_TYPES)
    doc: dict[str, object] = {
        "events_format": 2,
        "event_types": types,
        "events": events,
        "luggage": luggage,
        "persons_involved": len(persons),
        "persons_involved_ids": sorted(persons),
        "definitions": {
            "warning_m": WARNING_M,
            "alarm_m": ALARM_M,
            "unattended_s": UNATTENDED_S,
            "second_party_attend_radius_m": ATTEND_RADIUS_M,
            "second_party_attend_min_s": ATTEND_MIN_S,
            "involved_radius_m": INVOLVED_RADIUS_M,
            "text": "see sim/truth_events.py: owner = first carrier; an event fires at the first "
            "frame at which the left bag has been unattended (owner farther than the "
            "distance, no second party within 1 m for 2 s) for 30 consecutive seconds; "
            "the scene event types: contracts/event_rules.py",
            "scene_rules": {k: dict(v) for k, v in RULE_DEFAULTS.items()},
            "scene_presence": PRESENCE_DEFINITION,
        },
    }
    if targets:
        doc["reference_check"] = reference_check(doc, targets, frame_tol, xy_tol_m)
    return doc


def reference_check(
    doc: dict[str, object], targets: dict[str, object], frame_tol: int, xy_tol_m: float
) -> dict[str, object]:
    """Compare the truth with the script's reference values; says where a seed moved them."""
    ev = {e["type"]: e["frame"] for e in doc["events"]}  # type: ignore[index,union-attr]
    ev = {k: v for k, v in ev.items() if k in LEFT_LUGGAGE_TYPES}
    problems: list[str] = []
    out: dict[str, object] = {"source": targets.get("source", "")}
    for kind in ("warning", "alarm"):
        want = targets.get(f"{kind}_frame")
        got = ev.get(kind)
        out[f"{kind}_frame"] = {
            "reference": want,
            "truth": got,
            "error_frames": (got - want) if (got is not None and want is not None) else None,
        }
        if (want is None) != (got is None) or (
            want is not None and got is not None and abs(got - want) > frame_tol
        ):
            problems.append(f"{kind} frame {got} vs reference {want}")
    want_xy = targets.get("luggage_xy")
    lug = doc["luggage"]
    if want_xy is not None and lug:
        got_xy = lug[0]["xy"]  # type: ignore[index]
        err = float(np.hypot(got_xy[0] - want_xy[0], got_xy[1] - want_xy[1]))  # type: ignore[index]
        out["luggage_xy"] = {
            "reference": list(want_xy),
            "truth": got_xy,  # type: ignore[arg-type]
            "error_m": round(err, 4),
        }
        if err > xy_tol_m:
            problems.append(f"luggage location off by {err:.3f} m")
    for key, got in (("persons", doc["persons_involved"]), ("luggage", len(lug))):  # type: ignore[arg-type]
        want = targets.get(key)
        if want is not None:
            out[key] = {"reference": want, "truth": got}
            if want != got:
                problems.append(f"{key} {got} vs reference {want}")
    out["tolerance"] = {"frames": frame_tol, "xy_m": xy_tol_m}
    out["matches_reference"] = not problems
    out["deviations"] = problems
    return out
