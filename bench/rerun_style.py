"""Colours, labels and truth↔pipeline id ties of the rerun recording (:mod:`bench.rerun_view`).

Every id gets its own hue (golden-ratio steps around the colour wheel, so neighbouring ids
differ). Truth ids are drawn in full, bright colours; pipeline track ids in a darker,
more saturated set offset by half a turn, so that a truth id and the pipeline track with the
same number never share a colour. A pipeline bag that scoring matched to a truth bag
(:func:`pipeline.events.scoring.match_luggage`, the matcher ``vigil score`` uses) takes
that truth bag's colour and is labelled with its truth id.
"""

from __future__ import annotations

import colorsys
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["GREY", "Ties", "id_color", "id_colors", "pipeline_label", "truth_label"]

#: points and pixels that belong to no object (RGB, 0…255)
GREY = (150, 150, 150)
_GOLDEN = 0.618033988749895


def id_color(oid: int, side: str = "truth") -> tuple[int, int, int]:
    """RGB (0…255) of object / track ``oid``; ``side`` is ``"truth"`` or ``"pipeline"``."""
    hue = (int(oid) * _GOLDEN + (0.0 if side == "truth" else 0.5)) % 1.0
    sat, val = (0.65, 1.0) if side == "truth" else (0.9, 0.8)
    r, g, b = colorsys.hsv_to_rgb(hue, sat, val)
    return round(r * 255), round(g * 255), round(b * 255)


def id_colors(ids: np.ndarray, side: str = "truth") -> np.ndarray:
    """(N,) ids → (N, 3) uint8 colours by :func:`id_color`; ids ≤ 0 (background, none) grey."""
    ids = np.asarray(ids)
    out = np.empty((len(ids), 3), np.uint8)
    out[:] = GREY
    for oid in np.unique(ids[ids > 0]):
        out[ids == oid] = id_color(int(oid), side)
    return out


def truth_label(oid: int, kind: str) -> str:
    """Label of a truth object: ``person 3`` / ``bag 101``."""
    return f"{'bag' if kind == 'luggage' else 'person'} {oid}"


@dataclass
class Ties:
    """Which pipeline ids scoring tied to which truth ids.

    Attributes:
        luggage: pipeline bag track id → truth bag id (``match_luggage``).
        owners: pipeline person track id → truth owner id, from the matched bags' events
            (the owner the pipeline named for a matched bag ↔ the truth bag's owner).
    """

    luggage: dict[int, int] = field(default_factory=dict)
    owners: dict[int, int] = field(default_factory=dict)

    @classmethod
    def from_reports(cls, pred: Mapping[str, Any] | None, truth: Mapping[str, Any]) -> Ties:
        """Ties of a run's ``events.json`` (``pred``) to ``truth/events.json``."""
        if not pred:
            return cls()
        from pipeline.events.scoring import match_luggage

        lug = {int(p): int(t) for p, t in match_luggage(pred, truth).items()}
        truth_owner = {int(b["id"]): b.get("owner_id") for b in truth.get("luggage", [])}
        for e in truth.get("events", []):
            if e.get("luggage_id") is not None:  # event types without a bag: no tie
                truth_owner.setdefault(int(e["luggage_id"]), e.get("owner_id"))
        owners: dict[int, int] = {}
        for e in pred.get("events", []):
            if e.get("luggage_id") is None:
                continue
            tid = lug.get(int(e["luggage_id"]))
            own = truth_owner.get(tid) if tid is not None else None
            if e.get("owner_id") is not None and own is not None:
                owners.setdefault(int(e["owner_id"]), int(own))
        return cls(lug, owners)

    def color(self, tid: int, kind: str) -> tuple[int, int, int]:
        """Colour of pipeline track ``tid``: its matched truth bag's, else its own."""
        if kind == "luggage" and tid in self.luggage:
            return id_color(self.luggage[tid], "truth")
        return id_color(tid, "pipeline")

    def bag(self, tid: int) -> str:
        """``bag 101 (trk 8)`` for a matched pipeline bag, ``trk 8 (no truth bag)`` else."""
        if tid in self.luggage:
            return f"bag {self.luggage[tid]} (trk {tid})"
        return f"trk {tid} (no truth bag)"


def pipeline_label(tid: int, kind: str, ties: Ties) -> str:
    """Label of a pipeline track: ``trk 7``; a matched bag ``trk 8 = bag 101``."""
    if kind == "luggage":
        return f"trk {tid} = bag {ties.luggage[tid]}" if tid in ties.luggage else f"bag trk {tid}"
    return f"trk {tid}"
