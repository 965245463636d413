"""Events, luggage rings and time-series plots of the rerun recording.

* ``events/truth`` (level ``INFO``) and ``events/pipeline`` (level ``WARN``) text logs, one
  line per event record, drawn generically from its ``type`` and its other fields (any
  event type, any fields: ``…_id`` fields are printed as ids, a pipeline bag with the
  truth bag scoring matched it to); ``events/activities`` (``DEBUG``) scripted activities.
  An event record with an ``xy`` is also marked in its side's 3-D view for 3 s
  (``world/events/<side>/<n>``).
* ``world/luggage/<id>/rings``: the 2 m (warning) and 3 m (alarm) rings of a truth bag
  from the frame it is set down until it is picked up.
* ``plots/posteriors/bag_<truth id>/…``: the pipeline's posteriors P(H | E) (0…1), one
  series per (model, bag track, person track), named with the truth bag they belong to,
  coloured by model (warning yellow and alarm red, as the 2 m and 3 m rings).
* ``plots/distances/bag_<truth id>/…``: owner distances in metres, the truth owner's
  (``truth``, in the bag's truth colour) and each pipeline (bag track, person track)
  pair's (in the bag's pipeline colour), named alike, so the truth and the pipeline series
  of one bag sit together in the legend.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from bench.rerun_style import Ties, id_color
from bench.rerun_tracks import indexes, segments

__all__ = [
    "event_text",
    "log_activities",
    "log_events",
    "log_posteriors",
    "log_truth_luggage",
]

#: text-log level of each side's events
LEVELS = {"truth": "INFO", "pipeline": "WARN"}
#: an event with a place stays marked in the 3-D views this long, s
MARK_S = 3.0
#: ring and posterior colours: the 2 m warning ring / warning model, the 3 m alarm ring /
#: alarm model; other models (drop_off, …) take :data:`OTHER_MODEL`
MODEL_COLORS = {"warning": (255, 200, 0), "alarm": (255, 60, 40)}
OTHER_MODEL = (90, 170, 255)


def _circle(center: tuple[float, float], r: float, n: int = 72) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, n)
    return np.stack([center[0] + r * np.cos(a), center[1] + r * np.sin(a), np.zeros(n)], axis=1)


def _value(key: str, v: Any, side: str, ties: Ties) -> str:
    if key == "luggage_id" and side == "pipeline" and v is not None:
        return ties.bag(int(v))
    if key == "luggage_ids" and side == "pipeline" and isinstance(v, list | tuple):
        return "[" + ", ".join(ties.bag(int(x)) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:.2f}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value("", x, side, ties) for x in v) + "]"
    return str(v)


def event_text(ev: Mapping[str, Any], side: str, ties: Ties | None = None) -> str:
    """One line for event record ``ev`` of ``side`` (``truth`` / ``pipeline``): its type,
    then every other field but ``frame`` (``luggage_id 8`` → ``luggage bag 101 (trk 8)``
    for a matched pipeline bag)."""
    ties = ties or Ties()
    parts = []
    for k, v in ev.items():
        if k in ("type", "frame") or v is None:
            continue
        name = k[:-3] if k.endswith("_id") else k
        name = name[:-4] if name.endswith("_ids") else name
        parts.append(f"{name} {_value(k, v, side, ties)}")
    return f"{side} {ev.get('type', 'event')}" + (": " + ", ".join(parts) if parts else "")


def log_events(
    rec: Any, events: list[Mapping[str, Any]], side: str, fps: float, ties: Ties | None = None
) -> int:
    """Text-log ``events`` at their ``frame`` under ``events/<side>``, and mark those with
    an ``xy`` in 3-D (``world/events/<side>/<n>``: a point labelled with the type, shown
    for :data:`MARK_S` seconds); returns how many events."""
    import rerun as rr

    evs = [e for e in events if "frame" in e]
    if not evs:
        return 0
    evs.sort(key=lambda e: int(e["frame"]))
    rec.send_columns(
        f"events/{side}",
        indexes=indexes(np.array([int(e["frame"]) for e in evs]), fps),
        columns=rr.TextLog.columns(
            text=[event_text(e, side, ties) for e in evs], level=[LEVELS[side]] * len(evs)
        ),
    )
    color = (255, 255, 255) if side == "truth" else (255, 150, 40)
    for n, e in enumerate(evs):
        xy = e.get("xy")
        if xy is None or len(xy) != 2:
            continue
        ent = f"world/events/{side}/{n}"
        f = int(e["frame"])
        rec.send_columns(
            ent,
            indexes=indexes(np.array([f]), fps),
            columns=rr.Points3D.columns(
                positions=[[float(xy[0]), float(xy[1]), 1.2]],
                labels=[f"{side} {e.get('type', 'event')}"],
                colors=[color],
                radii=[0.12],
            ),
        )
        rec.send_columns(
            ent,
            indexes=indexes(np.array([f + max(1, round(MARK_S * fps))]), fps),
            columns=rr.Clear.columns(is_recursive=[True]),
        )
    return len(evs)


def log_activities(rec: Any, activities: list[Mapping[str, Any]], fps: float) -> None:
    """Scripted activity segments as ``DEBUG`` lines of ``events/activities``."""
    import rerun as rr

    if not activities:
        return
    acts = sorted(activities, key=lambda a: float(a["t_start"]))
    rec.send_columns(
        "events/activities",
        indexes=indexes(np.array([round(float(a["t_start"]) * fps) for a in acts]), fps),
        columns=rr.TextLog.columns(
            text=[
                f"person {a['id']}: {a['label']} {a['t_start']:.1f}–{a['t_end']:.1f} s"
                for a in acts
            ],
            level=["DEBUG"] * len(acts),
        ),
    )


def _series(
    rec: Any,
    entity: str,
    frames: np.ndarray,
    values: np.ndarray,
    fps: float,
    name: str,
    color: tuple[int, int, int],
    width: float,
) -> None:
    import rerun as rr

    rec.log(entity, rr.SeriesLines(names=[name], colors=[color], widths=[width]), static=True)
    rec.send_columns(
        entity, indexes=indexes(frames, fps), columns=rr.Scalars.columns(scalars=values)
    )


def log_truth_luggage(
    rec: Any, truth: Mapping[str, Any], traj: Any, fps: float, step: int = 1
) -> list[str]:
    """Rings and the truth owner's distance of every truth bag; returns the entities."""
    import rerun as rr

    out: list[str] = []
    persons = traj[traj.type == "person"]
    for lug in truth.get("luggage", []):
        lid, xy, owner = int(lug["id"]), tuple(lug["xy"]), lug.get("owner_id")
        drop = int(lug.get("drop_frame") or 0)
        on_floor = traj[(traj.id == lid) & traj.carried_by.isna() & (traj.frame >= drop)]
        ring = f"world/luggage/{lid}/rings"
        rec.send_columns(
            ring,
            indexes=indexes(np.array([drop]), fps),
            columns=rr.LineStrips3D.columns(
                strips=[_circle(xy, 2.0), _circle(xy, 3.0)],
                colors=[MODEL_COLORS["warning"], MODEL_COLORS["alarm"]],
                labels=["2 m warning", "3 m alarm"],
                show_labels=[False, False],
                radii=[0.03, 0.03],
            ).partition([2]),
        )
        segs = segments(on_floor.frame.to_numpy(), step)
        if segs:
            last = segs[0][1]
            f = on_floor.frame.to_numpy()
            if f[last] < traj.frame.max():  # picked up again (or gone): rings off
                rec.send_columns(
                    ring,
                    indexes=indexes(np.array([f[last] + step]), fps),
                    columns=rr.Clear.columns(is_recursive=[True]),
                )
        out.append(ring)
        if owner is None:
            continue
        o = persons[(persons.id == owner) & (persons.frame >= drop)].sort_values("frame")
        if o.empty:
            continue
        d = np.hypot(o.x.to_numpy() - xy[0], o.y.to_numpy() - xy[1])
        ent = f"plots/distances/bag_{lid}/truth"
        _series(
            rec,
            ent,
            o.frame.to_numpy(),
            d,
            fps,
            f"bag {lid} truth: owner {owner}, m",
            id_color(lid, "truth"),
            3.0,
        )
        out.append(ent)
    return out


def log_posteriors(rec: Any, post: Any, ground: Any, ties: Ties, fps: float) -> list[str]:
    """The run's posteriors (``posteriors.parquet`` frame) and, from its ground tracks, the
    distance of each (bag track, person track) pair; returns the entities."""
    out: list[str] = []
    pos: dict[int, Any] = {}
    if ground is not None and len(ground):
        pos = {
            int(i): g.drop_duplicates("frame").set_index("frame")[["x", "y"]]
            for i, g in ground.groupby("id")
        }
    for (model, lid, hid), grp in post.groupby(["model", "luggage_id", "human_id"]):
        lid, hid = int(lid), int(hid)
        grp = grp.sort_values("frame")
        bag = f"bag_{ties.luggage[lid]}" if lid in ties.luggage else f"trk_{lid}"
        color = MODEL_COLORS.get(str(model), OTHER_MODEL)
        owner = f"trk {hid}" + (f" = person {ties.owners[hid]}" if hid in ties.owners else "")
        ent = f"plots/posteriors/{bag}/{model}_trk{lid}_trk{hid}"
        _series(
            rec,
            ent,
            grp.frame.to_numpy(),
            grp.posterior.to_numpy(float),
            fps,
            f"{model}: {ties.bag(lid)} · {owner}",
            color,
            2.0,
        )
        out.append(ent)
    pairs = post[["luggage_id", "human_id"]].drop_duplicates().itertuples(index=False)
    for lid, hid in pairs:
        lid, hid = int(lid), int(hid)
        if lid not in pos or hid not in pos:
            continue
        j = pos[lid].join(pos[hid], how="inner", lsuffix="_b", rsuffix="_p").sort_index()
        if j.empty:
            continue
        d = np.hypot(j.x_b - j.x_p, j.y_b - j.y_p).to_numpy(float)
        bag = f"bag_{ties.luggage[lid]}" if lid in ties.luggage else f"trk_{lid}"
        owner = f"trk {hid}" + (f" = person {ties.owners[hid]}" if hid in ties.owners else "")
        ent = f"plots/distances/{bag}/pipeline_trk{lid}_trk{hid}"
        _series(
            rec,
            ent,
            j.index.to_numpy(np.int64),
            d,
            fps,
            f"{ties.bag(lid)} pipeline: {owner}, m",
            id_color(ties.luggage.get(lid, lid), "pipeline"),
            1.5,
        )
        out.append(ent)
    return out
