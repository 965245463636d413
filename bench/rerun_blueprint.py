"""The default blueprint of a vigil recording: truth and pipeline side by side.

Layout (columns, left to right)::

    truth                     | pipeline                   | plots and events
    2-D: <cam> truth boxes    | 2-D: <cam> pipeline boxes  | posteriors P(H|E), 0…1
         (+ instance mask)    |                            | distances, m
    3-D: truth world          | 3-D: pipeline world        | events

One 2-D row per camera (tabs when there are several). Without a run (a dataset alone) the
pipeline column is left out. Laser datasets have no 2-D views; their scans are in both
3-D views, coloured by truth id on the left and by pipeline track on the right. The 3-D
views open on an orbit eye above the floor's south edge, looking at its centre
(:func:`eye_for_floor`); the time panel plays the ``frame`` timeline at the data's rate.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["blueprint", "eye_for_floor"]


def eye_for_floor(floor: Mapping[str, float], zoom_out: float = 1.0) -> dict[str, list[float]]:
    """Eye position and target (world m) framing the floor rectangle ``floor`` (x_min,
    x_max, y_min, y_max): the target is the floor's centre, the eye is south of it
    (−y) and above, at a distance proportional to the floor's larger side (times
    ``zoom_out``: 1 for a view about as wide as high, more for a tall narrow one)."""
    cx = (floor["x_min"] + floor["x_max"]) / 2
    cy = (floor["y_min"] + floor["y_max"]) / 2
    span = max(floor["x_max"] - floor["x_min"], floor["y_max"] - floor["y_min"], 1.0)
    k = span * zoom_out
    return {"position": [cx, cy - 0.75 * k, 0.85 * k], "look_target": [cx, cy, 0.0]}


def _world_contents(cams: Sequence[str], lasers: Sequence[str], side: str) -> list[str]:
    other = "pipeline" if side == "truth" else "truth"
    rules = ["+ world/**", f"- world/{other}/**", f"- world/events/{other}/**"]
    if side != "truth":
        rules.append("- world/luggage/**")
    for c in cams:
        rules += [f"- world/{c}/image/{other}/**", f"- world/{c}/image/mask"]
    for las in lasers:
        rules.append(f"- world/lasers/{las}/{other}")
    return [r for r in rules if r]


def blueprint(
    cams: Sequence[str],
    lasers: Sequence[str],
    floor: Mapping[str, float],
    fps: float,
    has_run: bool,
    has_posteriors: bool,
    has_distances: bool,
) -> Any:
    """The :mod:`rerun.blueprint` of a recording (see the module docstring)."""
    import rerun.blueprint as rrb

    eye = eye_for_floor(floor, 1.0 if cams else 1.7)  # no 2-D row: tall 3-D views
    sides = ["truth", "pipeline"] if has_run else ["truth"]
    columns: list[Any] = []
    for side in sides:
        other = "pipeline" if side == "truth" else "truth"
        views: list[Any] = []
        cam_views = [
            rrb.Spatial2DView(
                origin=f"world/{c}/image",
                contents=["+ $origin/**", f"- $origin/{other}/**"]
                + (["- $origin/mask"] if side == "pipeline" else []),
                name=f"{c}: {side} boxes" + (" + mask" if side == "truth" else ""),
            )
            for c in cams
        ]
        if len(cam_views) == 1:
            views.append(cam_views[0])
        elif cam_views:
            views.append(rrb.Tabs(*cam_views))
        views.append(
            rrb.Spatial3DView(
                origin="world",
                contents=_world_contents(cams, lasers, side),
                name=f"{side} world",
                eye_controls=rrb.EyeControls3D(
                    kind=rrb.Eye3DKind.Orbital, eye_up=[0.0, 0.0, 1.0], **eye
                ),
            )
        )
        columns.append(rrb.Vertical(*views))
    right: list[Any] = []
    if has_posteriors:
        right.append(
            rrb.TimeSeriesView(
                origin="plots/posteriors",
                name="posteriors P(H|E)",
                axis_y=rrb.ScalarAxis(range=(0.0, 1.0), zoom_lock=True),
            )
        )
    if has_distances:
        right.append(rrb.TimeSeriesView(origin="plots/distances", name="owner distance, m"))
    right.append(rrb.TextLogView(origin="events", name="events"))
    columns.append(rrb.Vertical(*right))
    shares = [2.0] * len(sides) + [1.4]
    return rrb.Blueprint(
        rrb.Horizontal(*columns, column_shares=shares),
        rrb.TimePanel(state="collapsed", timeline="frame", fps=fps),
        collapse_panels=True,
    )
