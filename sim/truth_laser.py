"""Interaction and anomaly truth (``truth/interactions.json``, ``truth/anomalies.json``).

Interactions come from the compiled behaviour tracks — the script itself, so
their intervals are exact:

* ``walking_together`` — a ``walk_with`` step (a group member beside its leader);
* ``following`` — a ``follow`` step (the follower and the followed);
* ``conversation`` — a ``talk`` step (every pair of the talking group);
* ``pingpong`` — the two players; every rally is one entry of ``blocks`` and
  ``intervals`` merges rallies separated by at most :data:`PINGPONG_MERGE_S` (the
  pauses in which one fetches the ball and the other waits, and the rests between
  games, are part of the game).

Each entry: ``{"kind", "ids": [a, b] (a < b), "intervals": [[t0, t1], ...]}``
with times in seconds clipped to the session. Anomalies are the windows the
spec's ``burst`` generators produced (e.g. a class letting out), with the ids of
the people in them.
"""

from __future__ import annotations

from typing import Any

#: ping-pong rallies closer than this (s) are one interaction interval (longer than a
#: rest between games: walk aside, stand 15-40 s, walk to the other end)
PINGPONG_MERGE_S = 60.0


def _merge(iv: list[tuple[float, float]], gap: float) -> list[list[float]]:
    out: list[list[float]] = []
    for a, b in sorted(iv):
        if out and a <= out[-1][1] + gap:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return out


def interactions_document(sim: Any) -> dict[str, Any]:
    pairs: dict[tuple[str, int, int], list[tuple[float, float]]] = {}
    for aid, tr in sim.compiled.tracks.items():
        end = min(tr.t_exit, sim.duration)
        for t0, t1, kind, other in tr.interactions:
            t1 = min(t1, end)
            if t1 <= t0 or t0 >= sim.duration:
                continue
            key = (kind, min(aid, other), max(aid, other))
            pairs.setdefault(key, []).append((round(t0, 6), round(t1, 6)))
    items = []
    for (kind, a, b), iv in sorted(pairs.items(), key=lambda kv: (kv[0][1], kv[0][2], kv[0][0])):
        entry: dict[str, Any] = {"kind": kind, "ids": [a, b]}
        if kind == "pingpong":
            entry["blocks"] = _merge(iv, 0.0)
            entry["intervals"] = _merge(iv, PINGPONG_MERGE_S)
        else:
            entry["intervals"] = _merge(iv, 0.0)
        items.append(entry)
    return {
        "interactions": items,
        "kinds": ["walking_together", "following", "conversation", "pingpong"],
        "units": "seconds from scenario start",
    }


def anomalies_document(sim: Any) -> dict[str, Any]:
    return {
        "anomalies": [dict(a) for a in sim.expansion.anomalies],
        "units": "seconds from scenario start",
    }
