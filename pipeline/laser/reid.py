"""Identity across gaps: tracklet stitching and re-identification by seat (world frame, m, s).

The tracker gives a new id to every person it picks up again: after an occlusion it
could not coast through, and after every visit when a person leaves the view and comes
back. :func:`reidentify` chains the cleaned tracks (``_clean_tracks`` of ``run.py``:
unobserved tails cut) into *persons* on two kinds of evidence, and the output's ``id``
is the person (the id of its first track), ``track`` the tracker's own id:

1. **Short gaps** (``stitch_max_gap_s``): track B starting ``g`` seconds after track A
   ended continues A when B's first position lies within ``stitch_radius_m +
   stitch_spread_m_s · g`` of A's last position extrapolated with A's end velocity
   (least-squares over its last ``velocity_window_s``, extrapolation capped at
   ``stitch_max_extrapolate_s``). Pairs are linked one-to-one, best (smallest
   distance / gate) first.
2. **Seats** (long gaps: people who leave the room and come back): a track's *seats*
   are the stretches where it stays within ``seat_radius_m`` of their mean for at least
   ``seat_min_s``. A person whose first seat lies within ``seat_match_m`` of a seat of
   an earlier person who has already left continues that person (nearest seat first,
   then the most recent). Assumption: one person per seat per session — right for the
   lab's desk workers (they come back to *their* desk), wrong for hot desks; a
   returning person who sits elsewhere, or never sits, gets a new identity (the
   evidence of their position is all a laser has; body size at waist height separates
   people too little to be used).

Where it cannot work: passers-by (corridor, courtyard) have no seat, and a person who
left the view through an exit is indistinguishable from the next one to enter there,
so only the short-gap rule applies to them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from numpy.typing import NDArray

from contracts import io as contracts_io
from contracts import schemas
from pipeline.config_model import NonNegFloat, PosFloat, config_dataclass

__all__ = [
    "ReidConfig",
    "Seat",
    "TrackSummary",
    "find_seats",
    "link_persons",
    "reidentify",
    "relabel_tracks",
    "summarize",
]


@config_dataclass
class ReidConfig:
    """Re-identification of tracks across gaps (metres, seconds; see :mod:`.reid`).

    Attributes:
        enabled: chain tracks into persons (False: ``id`` = ``track``).
        stitch_max_gap_s: longest gap between two tracks that the short-gap rule bridges.
        stitch_radius_m: gate of the short-gap rule at zero gap.
        stitch_spread_m_s: growth of that gate per second of gap.
        stitch_max_extrapolate_s: the end velocity is extrapolated over at most this.
        velocity_window_s: end velocity from the track's last this many seconds.
        seat_min_s: a seat is a stay of at least this long.
        seat_radius_m: a stay keeps within this of its mean position.
        seat_match_m: two seats closer than this are the same place.
        seats: the seat rule: ``"on"``, ``"off"``, or ``"auto"`` (the default): on
            indoors only (the environment as the activity stage decides it,
            :func:`pipeline.activity.run.environment_kind`). Outdoors people stand and
            talk for minutes at common spots, so "one person per seat" links strangers:
            on courtyard seed 1 (3.5 h, a tuning seed) IDF1 is 0.762 with the seat rule
            and 0.914 without it.
    """

    enabled: bool = True
    stitch_max_gap_s: NonNegFloat = 4.0
    stitch_radius_m: PosFloat = 0.6
    stitch_spread_m_s: NonNegFloat = 0.5
    stitch_max_extrapolate_s: NonNegFloat = 1.5
    velocity_window_s: PosFloat = 1.0
    seat_min_s: PosFloat = 60.0
    seat_radius_m: PosFloat = 0.35
    seat_match_m: PosFloat = 0.5
    seats: Literal["auto", "on", "off"] = "auto"


@dataclass(frozen=True)
class Seat:
    """A stay: ``t0``–``t1`` (s) within ``seat_radius_m`` of ``xy`` ``(2,)`` (world m)."""

    t0: float
    t1: float
    xy: NDArray[np.float64]


@dataclass
class TrackSummary:
    """What the linking rules need of one track (times s, positions world m).

    Attributes:
        id: tracker id.
        t0, t1: first and last row time.
        p0, p1: first and last position ``(2,)``; v1: end velocity ``(2,)`` m/s.
        seats: the track's stays, in time order.
    """

    id: int
    t0: float
    t1: float
    p0: NDArray[np.float64]
    p1: NDArray[np.float64]
    v1: NDArray[np.float64]
    seats: list[Seat] = field(default_factory=list)


def find_seats(
    t: NDArray[np.float64], xy: NDArray[np.float64], radius_m: float, min_s: float
) -> list[Seat]:
    """Stays of a trajectory ``t (N,)``, ``xy (N, 2)``: greedy maximal stretches whose
    points all lie within ``radius_m`` of the stretch's running mean, lasting ≥ ``min_s``."""
    out: list[Seat] = []
    n = t.size
    i = 0
    while i < n:
        s = xy[i].copy()
        k = 1
        j = i + 1
        while j < n:
            m = s / k
            if np.hypot(*(xy[j] - m)) > radius_m:
                break
            s += xy[j]
            k += 1
            j += 1
        if t[j - 1] - t[i] >= min_s:
            out.append(Seat(float(t[i]), float(t[j - 1]), s / k))
            i = j
        else:
            i += 1
    return out


def summarize(
    tid: int,
    tt: NDArray[np.float64],
    xy: NDArray[np.float64],
    cfg: ReidConfig,
    seats: bool = True,
) -> TrackSummary:
    """:class:`TrackSummary` of one track: times ``tt (N,)`` s in order, ``xy (N, 2)`` m;
    ``seats`` False: none are looked for (the seat rule is off)."""
    w = tt >= tt[-1] - cfg.velocity_window_s
    v = np.zeros(2)
    if w.sum() >= 2 and np.ptp(tt[w]) > 0:
        tc = tt[w] - tt[w].mean()
        v = (tc[:, None] * (xy[w] - xy[w].mean(axis=0))).sum(axis=0) / (tc * tc).sum()
    # a seat needs ~1 Hz positions only: subsample long tracks for speed
    step = max(1, int(tt.size // max(1.0, (tt[-1] - tt[0]))))
    found = find_seats(tt[::step], xy[::step], cfg.seat_radius_m, cfg.seat_min_s) if seats else []
    return TrackSummary(int(tid), float(tt[0]), float(tt[-1]), xy[0], xy[-1], v, found)


def seats_used(cfg: ReidConfig, environment: str) -> bool:
    """Whether the seat rule applies in ``environment`` (``"indoor"``/``"outdoor"``)."""
    return cfg.seats == "on" or (cfg.seats == "auto" and environment == "indoor")


def relabel_tracks(
    path: str | Path, cfg: ReidConfig, environment: str = "indoor"
) -> dict[int, int]:
    """Rewrite a laser ``tracks_ground.parquet`` in place with ``id`` = the person and a
    ``track`` column (the tracker's id), row group by row group (memory: one track at a
    time for the summaries, one row group for the rewrite). With ``cfg.enabled`` False
    ``track`` = ``id``; the seat rule per :func:`seats_used` of ``environment``.
    Returns ``{track: person}``."""
    from .track_stream import iter_tracks

    path = Path(path)
    use = seats_used(cfg, environment)
    tracks = [summarize(tid, t, xy, cfg, use) for tid, (t, xy) in iter_tracks(path) if t.size]
    person = link_persons(tracks, cfg) if cfg.enabled else {tr.id: tr.id for tr in tracks}
    pf = contracts_io.open_table(path, "tracks_ground")
    tmp = path.with_name(f".{path.name}.reid-{os.getpid()}")
    n_groups = pf.metadata.num_row_groups
    try:
        with pq.ParquetWriter(tmp, schemas.TRACKS_GROUND_LASER_PERSONS) as w:
            for g in range(n_groups):
                tab = pf.read_row_group(g)
                if "track" in tab.column_names:  # relabelled before: its ids are the tracks
                    tab = tab.drop_columns(["track"])
                ids = tab.column("id").to_numpy()
                pid = np.array([person.get(int(i), int(i)) for i in ids], dtype=np.int64)
                tab = tab.set_column(tab.schema.get_field_index("id"), "id", pa.array(pid))
                tab = tab.append_column(schemas.TRACK, pa.array(ids, pa.int64()))
                w.write_table(tab.cast(schemas.TRACKS_GROUND_LASER_PERSONS))
            if n_groups == 0:
                empty = pf.read()
                if "track" not in empty.column_names:
                    empty = empty.append_column(schemas.TRACK, pa.array([], pa.int64()))
                w.write_table(empty.cast(schemas.TRACKS_GROUND_LASER_PERSONS))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return person


def _summaries(cols: dict[str, NDArray], cfg: ReidConfig, seats: bool = True) -> list[TrackSummary]:
    ids, t, x, y = cols["id"], cols["t"], cols["x"], cols["y"]
    order = np.lexsort((t, ids))
    sid = ids[order]
    out = []
    for seg in np.split(order, np.flatnonzero(np.diff(sid)) + 1):
        if seg.size == 0:
            continue
        tt = t[seg]
        xy = np.stack([x[seg], y[seg]], axis=1)
        out.append(summarize(int(ids[seg[0]]), tt, xy, cfg, seats))
    return out


def link_persons(tracks: list[TrackSummary], cfg: ReidConfig) -> dict[int, int]:
    """``{track id: person id}`` by the two rules of the module docstring; a person is
    numbered by its first track's id."""
    by_id = {tr.id: tr for tr in tracks}
    nxt: dict[int, int] = {}
    prv: dict[int, int] = {}
    # 1. short gaps, best ratio first
    pairs = []
    ends = sorted(tracks, key=lambda tr: tr.t1)
    starts = sorted(tracks, key=lambda tr: tr.t0)
    s0 = np.array([tr.t0 for tr in starts])
    for a in ends:
        lo = int(np.searchsorted(s0, a.t1, side="right"))
        hi = int(np.searchsorted(s0, a.t1 + cfg.stitch_max_gap_s, side="right"))
        for b in starts[lo:hi]:
            g = b.t0 - a.t1
            pred = a.p1 + a.v1 * min(g, cfg.stitch_max_extrapolate_s)
            d = float(np.hypot(*(b.p0 - pred)))
            gate = cfg.stitch_radius_m + cfg.stitch_spread_m_s * g
            if d < gate:
                pairs.append((d / gate, a.t1, a.id, b.id))
    for _, _, a, b in sorted(pairs):
        if a not in nxt and b not in prv:
            nxt[a], prv[b] = b, a
    # chains of tracks = persons after rule 1
    chains: list[list[int]] = []
    for tr in starts:
        if tr.id in prv:
            continue
        ch = [tr.id]
        while ch[-1] in nxt:
            ch.append(nxt[ch[-1]])
        chains.append(ch)
    # 2. seats: chains in order of start; a chain whose first seat matches a seat of an
    # earlier person that has ended continues that person
    persons: list[dict] = []  # {"id", "t1", "seats"}
    person_of: dict[int, int] = {}
    for ch in sorted(chains, key=lambda c: by_id[c[0]].t0):
        seats = [s for k in ch for s in by_id[k].seats]
        t0, t1 = by_id[ch[0]].t0, by_id[ch[-1]].t1
        best = None
        if seats:
            first = seats[0].xy
            for p in persons:
                if p["t1"] >= t0 or not p["seats"]:
                    continue
                dd = min(float(np.hypot(*(s.xy - first))) for s in p["seats"])
                if dd < cfg.seat_match_m:
                    key = (dd, -p["t1"])
                    if best is None or key < best[0]:
                        best = (key, p)
        if best is None:
            p = {"id": ch[0], "t1": t1, "seats": list(seats)}
            persons.append(p)
        else:
            p = best[1]
            p["t1"] = t1
            p["seats"].extend(seats)
        for k in ch:
            person_of[k] = p["id"]
    return person_of


def reidentify(
    cols: dict[str, NDArray], cfg: ReidConfig, environment: str = "indoor"
) -> dict[str, NDArray]:
    """Track columns ``frame, t, id, x, y, observed`` → the same rows with ``id`` the
    person and a new column ``track`` (the tracker's id); the seat rule per
    :func:`seats_used` of ``environment``."""
    out = dict(cols)
    out["track"] = cols["id"].copy()
    if not cfg.enabled or cols["id"].size == 0:
        return out
    person = link_persons(_summaries(cols, cfg, seats_used(cfg, environment)), cfg)
    ids = cols["id"]
    u, inv = np.unique(ids, return_inverse=True)
    out["id"] = np.array([person[int(k)] for k in u.tolist()], dtype=np.int64)[inv]
    return out
