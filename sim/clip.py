"""Clips that start at an offset: a dataset of the seconds ``[start, end]`` of a scenario.

The simulation always runs from t = 0 (actors, bags and the left-luggage rules need the
whole history; a tick costs about a millisecond), but people are posed and sensors see
only the ticks from the clip's first tick ``k0`` on. The dataset's clock starts there:
every time (``t``, s) and frame index in the dataset is clip-relative,

    t_clip = (k - k0) · dt,      frame_clip = frame - start_frame,

so frame 0 is ``frames/000000.jpg``, the first rendered frame, exactly as in a dataset
that starts at the scenario's start. The truth is the whole scenario's truth moved by
the same offset: the PETS left-luggage rules and the scene event rules are applied to
the full history (a bag left before the clip's start is counted unattended from when
it really was), and then each event's frame fields (``frame``, ``start_frame``,
``drop_frame``) are shifted; events outside the clip's frames are dropped, and a frame
field that falls before the clip (a bag already on the floor at frame 0, a stay that
began earlier) becomes null. The
manifest records ``clip_start_s`` (the offset, s, an exact frame time) and
``duration_s`` is the clip's length.

Only camera scenes take an offset (laser interval truth is not shifted): a spec with
lasers and ``start > 0`` is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from contracts.errors import VigilError

__all__ = ["ClipNeeds", "Origin", "clip_origin", "shift_activities", "shift_events"]

#: keys of an event record that hold a frame index (shifted with the clip)
FRAME_KEYS = ("frame", "start_frame", "end_frame", "drop_frame")


@dataclass(frozen=True)
class Origin:
    """Where a clip starts: tick ``k0`` (absolute), camera frame ``start_frame`` (absolute)
    and its time ``t0`` = ``k0 · dt`` (s)."""

    k0: int
    start_frame: int
    t0: float


def clip_origin(start: float, duration: float, fps: float, tick_hz: float) -> Origin:
    """The clip origin for a requested ``start`` (s): the first tick at or after it that
    falls on a camera frame (so frame 0 of the clip is a rendered frame).

    Raises:
        VigilError: ``start`` negative, not finite, or not before ``duration`` (field
            ``start``).
    """
    if not (math.isfinite(start) and 0.0 <= start < duration):
        raise VigilError(
            f"clip start must be in [0, {duration:g}) s, the scenario's length (got {start!r})",
            field="start",
        )
    dt = 1.0 / tick_hz
    k = max(0, math.ceil(start * tick_hz - 1e-9))
    while True:  # ticks on a frame: k·dt·fps whole (at most tick_hz/fps steps)
        f = k * dt * fps
        if abs(f - round(f)) < 1e-6:
            return Origin(k, round(f), k * dt)
        k += 1


class ClipNeeds:
    """A :class:`~sim.sensors.SimNeeds` that poses people only from tick ``k0`` on (the
    ticks before the clip are simulated for their state, never seen by a sensor)."""

    def __init__(self, needs: Any, k0: int) -> None:
        self._needs, self.k0 = needs, int(k0)
        self.pose, self.pose_strides, self.bodies = needs.pose, needs.pose_strides, needs.bodies

    def pose_at(self, k: int) -> bool:
        """Whether people are posed at absolute tick ``k`` (never before the clip)."""
        return k >= self.k0 and self._needs.pose_at(k - self.k0)


def shift_events(doc: dict[str, Any], start_frame: int, n_frames: int) -> dict[str, Any]:
    """``truth/events.json`` of the full scenario moved to clip frames: events whose
    ``frame`` lies outside ``[0, n_frames)`` after the shift are dropped, every frame key
    (:data:`FRAME_KEYS`) of the rest and of ``luggage`` is shifted by ``-start_frame``
    (null when it falls before the clip).
    ``persons_involved`` stays the full scenario's; ``reference_check`` (the paper's
    frames) is left out, as its frames are of the whole scenario."""
    out = dict(doc)

    def moved(rec: dict[str, Any]) -> dict[str, Any]:
        r = dict(rec)
        for k in FRAME_KEYS:
            if isinstance(r.get(k), int):
                r[k] = r[k] - start_frame if r[k] >= start_frame else None
        return r

    events = [moved(e) for e in doc.get("events", [])]
    out["events"] = [e for e in events if e["frame"] is not None and e["frame"] < n_frames]
    out["luggage"] = [moved(lg) for lg in doc.get("luggage", [])]
    out.pop("reference_check", None)
    out["clip"] = {"start_frame": start_frame, "frames": n_frames}
    return out


def shift_activities(acts: list[dict[str, Any]], t0: float, length: float) -> list[dict[str, Any]]:
    """Activity intervals (``t_start``/``t_end``, s from the scenario start) moved to the
    clip's clock and cut to ``[0, length]``; intervals wholly outside are dropped."""
    out = []
    for a in acts:
        s, e = a["t_start"] - t0, a["t_end"] - t0
        if e <= 0.0 or s >= length:
            continue
        out.append({**a, "t_start": round(max(s, 0.0), 6), "t_end": round(min(e, length), 6)})
    return out
