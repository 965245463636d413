"""The generic engine of the scene event types (loitering, theft, bag swap, meeting, split).

One engine evaluates every event-type file (:mod:`pipeline.events.event_types`) on a
:class:`~pipeline.events.tracks.TrackGrid` (positions in ground-plane metres, frames at
``grid.fps``):

1. **subjects** of the file's ``subject``: every person track (``person``), every pair
   of person tracks that coexist (``person_pair``), every luggage–person pair
   (``luggage_person``);
2. **features** (:data:`FEATURES`) per subject and frame, each evidence variable's
   feature delayed by its ``lag_s`` (NaN = missing evidence before the recording);
3. **posterior** P(H | E) of the file's model (Eq. 3/4) and the per-frame **state**
   P(H | E) > ``posterior_threshold``;
4. the **rule** of :mod:`contracts.event_rules` named by the file turns the states into
   events — the same rule functions the truth writer applies to the exact states.

Loitering runs on **person chains** (:func:`person_chains`): a tracker that loses someone
(behind a pillar, in a crowd) and goes on with a new track leaves fragments, and the
person's time in the scene is that of the fragments chained
(:func:`pipeline.events.identity.continuation`, gaps up to the rule's ``gap_s``).

The pick-up rules (theft, bag swap) also need each luggage track's owner: the
drop-off model's owner (:func:`pipeline.events.left_luggage.detect_left_luggage`).
Event records: ``type``, ``frame`` (video frame number), ``xy`` and the ids of the type
(pipeline track ids), as in ``truth/events.json``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from itertools import combinations
from typing import Any

import numpy as np

from contracts import event_rules as rules
from contracts.pets_rules import frames_for
from pipeline.events.event_types import EventType, shipped_event_types
from pipeline.events.features import pairwise_distance
from pipeline.events.identity import (
    Handoff,
    Segment,
    in_chain,
    owner_chain,
    person_chains,
)
from pipeline.events.tracks import TrackGrid

__all__ = ["FEATURES", "chain_grid", "detect_scene_events", "evaluate", "person_chains",
           "subject_features"]

Subject = tuple[int, ...]  # grid rows: (person,), (person, person), (luggage, person)


def _present(grid: TrackGrid, s: Subject, p: Mapping[str, float]) -> np.ndarray:
    return grid.present[s[0]].astype(float)


def _stay(grid: TrackGrid, s: Subject, p: Mapping[str, float]) -> np.ndarray:
    return rules.stay_seconds(grid.present[s[0]], grid.fps, p.get("gap_s", rules.PRESENCE_GAP_S))


def _distance(grid: TrackGrid, s: Subject, p: Mapping[str, float]) -> np.ndarray:
    return pairwise_distance(grid.xy[s[0]], grid.xy[s[1]])


def _person_speed(grid: TrackGrid, s: Subject, p: Mapping[str, float]) -> np.ndarray:
    """Speed (m/s) of the subject's person (its last row), central differences on the grid,
    NaN where it is absent."""
    xy = grid.xy[s[-1]]
    v = np.full(xy.shape[0], np.nan)
    if xy.shape[0] > 1:
        with np.errstate(invalid="ignore"):
            v = np.hypot(np.gradient(xy[:, 0]), np.gradient(xy[:, 1])) * grid.fps
    return v


def _both(grid: TrackGrid, s: Subject, p: Mapping[str, float]) -> np.ndarray:
    return (grid.present[s[0]] & grid.present[s[1]]).astype(float)


#: feature name → f(grid, subject rows, rule params) → (F,) values, per subject
FEATURES: dict[str, dict[str, Callable[[TrackGrid, Subject, Mapping[str, float]], np.ndarray]]] = {
    "person": {"present": _present, "stay_s": _stay},
    "person_pair": {"distance": _distance, "both_present": _both},
    "luggage_person": {
        "luggage_present": _present,
        "distance": _distance,
        "person_speed": _person_speed,
    },
}


def _lagged(values: np.ndarray, lag: int) -> np.ndarray:
    """out[f] = values[f − lag]; NaN (missing) for f < lag."""
    if lag <= 0:
        return values
    out = np.full(values.shape, np.nan)
    if values.size > lag:
        out[lag:] = values[:-lag]
    return out


def subject_features(grid: TrackGrid, et: EventType, subject: Subject) -> dict[str, np.ndarray]:
    """Evidence name → (F,) values of ``et``'s model for one subject."""
    out = {}
    for e, (feat, lag_s) in et.features.items():
        vals = FEATURES[et.subject][feat](grid, subject, et.params)
        lag = max(1, frames_for(lag_s, grid.fps)) if lag_s > 0 else 0
        out[e] = _lagged(np.asarray(vals, dtype=float), lag)
    return out


def evaluate(grid: TrackGrid, et: EventType, subject: Subject) -> tuple[np.ndarray, np.ndarray]:
    """(posterior (F,) of the model's first hypothesis, state (F,) bool) of one subject."""
    post = et.model.posterior_array(subject_features(grid, et, subject))[0]
    with np.errstate(invalid="ignore"):
        return post, post > et.threshold


def _subjects(grid: TrackGrid, subject: str) -> list[Subject]:
    humans = grid.rows("human").tolist()
    if subject == "person":
        return [(h,) for h in humans]
    if subject == "person_pair":
        return [
            (a, b) for a, b in combinations(humans, 2) if (grid.present[a] & grid.present[b]).any()
        ]
    return [(lg, h) for lg in grid.rows("luggage").tolist() for h in humans]


def _xy(v: np.ndarray) -> list[float] | None:
    return None if not np.isfinite(v).all() else [round(float(v[0]), 4), round(float(v[1]), 4)]


def chain_grid(grid: TrackGrid, chains: Sequence[Sequence[Segment]]) -> TrackGrid:
    """A grid with one human row per chain (id: its first segment's track id; present
    and positioned where one of its segments is, the later one where two overlap)."""
    n = len(chains)
    xy = np.full((n, grid.frames.size, 2), np.nan)
    present = np.zeros((n, grid.frames.size), dtype=bool)
    for k, chain in enumerate(chains):
        for seg in chain:
            sl = slice(seg.start, seg.stop + 1)
            xy[k, sl] = grid.xy[seg.row, sl]
            present[k, sl] = True
    ids = np.array([int(grid.ids[c[0].row]) for c in chains], dtype=grid.ids.dtype)
    kinds = np.full(n, grid.kinds[grid.rows("human")[0]] if n else "human", dtype=grid.kinds.dtype)
    return TrackGrid(grid.frames, ids, kinds, xy, present, grid.fps)


def _loitering(
    grid: TrackGrid, et: EventType, handoff: Handoff | None = None
) -> list[dict[str, Any]]:
    """Loitering events; with ``handoff`` on the person chains (:func:`person_chains`,
    continuation gaps up to the rule's ``gap_s``), else on the track ids."""
    if handoff is not None and grid.rows("human").size:
        link = dataclasses.replace(handoff, gap_s=max(handoff.gap_s, et.params["gap_s"]))
        grid = chain_grid(grid, person_chains(grid, link))
    out = []
    for s in _subjects(grid, "person"):
        _, state = evaluate(grid, et, s)
        for f, start in rules.loitering_frames(state, grid.present[s[0]], grid.fps,
                                               et.params["gap_s"]):  # fmt: skip
            out.append({"type": "loitering", "frame": int(grid.frames[f]),
                        "person_id": int(grid.ids[s[0]]), "start_frame": int(grid.frames[start]),
                        "xy": _xy(grid.xy[s[0], f])})  # fmt: skip
    return out


def _pairs(grid: TrackGrid, et: EventType) -> list[dict[str, Any]]:
    find = rules.meeting_frames if et.rule == "meeting" else rules.split_frames
    p = et.params
    out = []
    for s in _subjects(grid, "person_pair"):
        _, state = evaluate(grid, et, s)
        both = grid.present[s[0]] & grid.present[s[1]]
        for f in find(state, both, grid.fps, p["min_together_s"], p["gap_s"], p["apart_min_s"]):
            out.append({"type": et.rule, "frame": int(grid.frames[f]),
                        "person_ids": [int(grid.ids[s[0]]), int(grid.ids[s[1]])],
                        "xy": _xy((grid.xy[s[0], f] + grid.xy[s[1], f]) / 2)})  # fmt: skip
    return out


def pick_ups(
    grid: TrackGrid, et: EventType, owners: Mapping[int, int], handoff: Handoff | None = None
) -> list[rules.PickUp]:
    """The pick-ups of :func:`pick_ups_and_ties` (without the tied candidates)."""
    return [p for p, _ in pick_ups_and_ties(grid, et, owners, handoff)]


def pick_ups_and_ties(
    grid: TrackGrid, et: EventType, owners: Mapping[int, int], handoff: Handoff | None = None
) -> list[tuple[rules.PickUp, tuple[rules.PickUp, ...]]]:
    """The pick-ups the model finds: per luggage track the first frame in the pick-up
    state; the picker is the candidate in that state with the highest posterior there
    (e.g. the one who stood still to pick the bag up, not a passer-by), ties by the
    smallest distance ``lag_s`` ago; ``frame`` is the video frame number, ``owners`` maps
    luggage track id → owner track id. A picker whose track segment ``lag_s`` before the
    pick-up continues the owner's (the owner chain from the luggage's first frame,
    :func:`pipeline.events.identity.owner_chain` with ``handoff``) is the owner: its
    pick-up carries the picker's id as ``owner_id``. Each pick-up comes with the same
    pick-up by every other candidate tied with the picker (same frame and posterior,
    farther: e.g. two people standing by the bag)."""
    by_luggage: dict[int, list[tuple[int, float, float, int]]] = {}
    dist_e = next(e for e, (feat, _) in et.features.items() if feat == "distance")
    for s in _subjects(grid, "luggage_person"):
        post, state = evaluate(grid, et, s)
        hits = np.flatnonzero(state)
        if hits.size:
            f = int(hits[0])
            d = subject_features(grid, et, s)[dist_e][f]
            by_luggage.setdefault(s[0], []).append((f, -round(float(post[f]), 9), float(d), s[1]))
    out = []
    lag = max(1, frames_for(et.features[dist_e][1], grid.fps))
    for lrow, cands in sorted(by_luggage.items()):
        cands = sorted(cands)
        lid = int(grid.ids[lrow])
        first, last = grid.span(lrow)
        base = owners.get(lid)
        chain = None
        if handoff is not None and base is not None and base in grid.ids:
            chain = owner_chain(grid, grid.row(base), first, handoff)
        xy = tuple(float(v) for v in grid.xy[lrow, last])

        args = (grid, lid, base, chain, lag, xy)
        f, p0 = cands[0][0], cands[0][1]
        ties = tuple(_pick(*args, c[0], c[3]) for c in cands[1:] if c[0] == f and c[1] == p0)
        out.append((_pick(*args, f, cands[0][3]), ties))
    return out


def _pick(
    grid: TrackGrid, lid: int, base: int | None, chain: list[Segment] | None, lag: int,
    xy: tuple[float, ...], f: int, hrow: int,
) -> rules.PickUp:
    """Luggage ``lid`` picked up on frame index ``f`` by grid row ``hrow``; the owner is
    ``base`` unless the picker is in the owner ``chain`` on ``f`` or ``f − lag``."""
    owner = base
    if chain is not None and (in_chain(chain, hrow, f) or in_chain(chain, hrow, max(0, f - lag))):
        owner = int(grid.ids[hrow])
    return rules.PickUp(lid, int(grid.frames[f]), int(grid.ids[hrow]), owner, xy)  # type: ignore[arg-type]


def _swap_ties(
    found: list[tuple[rules.PickUp, tuple[rules.PickUp, ...]]], fps: float, window_s: float
) -> list[rules.PickUp]:
    """The pick-ups, with a tied candidate taken instead of the picker where that makes
    two pick-ups a bag swap (each takes the other's bag, within ``window_s``) that the
    pickers alone do not: in a swap both people stand by both bags, and the owner of the
    bag taken can be the closer one."""
    picks = [p for p, _ in found]
    window = frames_for(window_s, fps)

    def swap(u: rules.PickUp, v: rules.PickUp) -> bool:
        return (u.luggage_id != v.luggage_id and u.person_id == v.owner_id
                and v.person_id == u.owner_id and u.person_id != u.owner_id
                and abs(u.frame - v.frame) <= window)  # fmt: skip

    for i in range(len(picks)):
        for j in range(len(picks)):
            if i == j or swap(picks[i], picks[j]):
                continue
            for u in (picks[i], *found[i][1]):
                v = next((v for v in (picks[j], *found[j][1]) if swap(u, v)), None)
                if v is not None:
                    picks[i], picks[j] = u, v
                    break
    return picks


def _removals(
    grid: TrackGrid, et: EventType, owners: Mapping[int, int], handoff: Handoff | None
) -> list[dict[str, Any]]:
    picks = _swap_ties(pick_ups_and_ties(grid, et, owners, handoff), grid.fps,
                       et.params["swap_window_s"])  # fmt: skip
    found = rules.removal_events(picks, grid.fps, **et.params)
    return [e for e in found if e["type"] == et.rule]


def detect_scene_events(
    grid: TrackGrid,
    owners: Mapping[int, int] | None = None,
    event_types: Sequence[EventType] | None = None,
    handoff: Handoff | None = None,
) -> list[dict[str, Any]]:
    """Every scene event the event types find on ``grid`` (default: the shipped types,
    :func:`pipeline.events.event_types.shipped_event_types`), in frame order.
    ``owners``: luggage track id → owner track id (from the drop-off model);
    ``handoff``: the owner chain's parameters for the pick-ups (None: track ids only)."""
    types = shipped_event_types() if event_types is None else event_types
    owners = dict(owners or {})
    events: list[dict[str, Any]] = []
    for et in types:
        if et.rule == "loitering":
            events += _loitering(grid, et, handoff)
        elif et.rule in ("meeting", "group_split"):
            events += _pairs(grid, et)
        else:
            events += _removals(grid, et, owners, handoff)
    return rules.sort_events(events)
