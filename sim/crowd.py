"""Crowd collision avoidance: a small vectorised, deterministic social-force model.

Scripted tracks say where each person *means* to go; when several walk through
the same door or cross paths they would overlap. This pass runs a guided
social-force model (Helbing & Molnár 1995, with the anisotropy of Helbing et
al. 2000) over the compiled tracks and writes the deflected paths back:

* each walking person is driven along its scripted path: velocity = the
  script's velocity + (script position − own position) / ``TAU_S`` (so without
  neighbours the error decays and the path *is* the script);
* every other present person within ``CUTOFF_M`` pushes with
  ``strength · exp((2r − d) / range) · w(φ)``, ``w = λ + (1 − λ)(1 + cos φ)/2``
  (people react more to those in front), capped at ``MAX_SPEED``; members of
  the same group, a following pair, a conversation or a ping-pong pair do not
  push each other (their formation is scripted);
* stationary people (sitting, standing, talking, playing, waiting) are
  obstacles but are not moved; the deflection fades in and out over
  ``TAPER_S`` at the ends of every walking interval, so entries, exits, seats
  and meeting points stay exactly where the script put them.

Why not ``pysocialforce`` (PyPI 1.1.2, 2020)? It simulates a fixed set of agents
with static goals (state array fixed at construction: no one enters or leaves,
no moving scripted targets), needs numba + llvmlite (~50 MB, seconds of JIT
warm-up per process) and a toml config, and is unmaintained; adapting it to
thousands of people entering and leaving along scripted paths would mean
rewriting its scene handling. The model here is ~100 lines of numpy over only
the people present, fully deterministic (no randomness at all), and costs a
few seconds for a 3.5-h courtyard session.

Frames: world ground plane, metres, seconds.
"""

from __future__ import annotations

import numpy as np

from scenarios.behaviours import CompiledScenario
from scenarios.budget import tick_count
from scenarios.models import Crowd, activity_classes
from scenarios.spec import ScenarioSpec

#: activity labels during which a person is steered (others are fixed obstacles): the
#: behaviours' "moving" activities (walk, leave, wander, meet, group, follow, fetch)
MOBILE = frozenset(k for k, v in activity_classes().items() if v == "moving")
TAU_S = 0.6
TAPER_S = 1.0
CUTOFF_M = 2.5
LAMBDA = 0.35
MAX_SPEED = 2.2
#: a steered person (``crowd.steer: generated``) keeps this far (m) from a bag on the
#: floor: beyond the 1-m second-party attendance radius of the PETS rules
BAG_KEEP_OUT_M = 1.2
#: deflections smaller than this (m) leave a track untouched
MIN_CHANGE_M = 0.01


def apply_social_force(
    spec: ScenarioSpec,
    compiled: CompiledScenario,
    duration: float,
    steered: set[int] | None = None,
) -> int:
    """Deflect walking people around each other; rewrites tracks in place.

    Args:
        steered: person ids that are steered (None: everyone). The others keep their
            scripted paths exactly and are obstacles to the steered, walking or not
            (``crowd.steer: generated``: the scripted actors are not steered, so the
            generated population gives way to them and their events stay put). Given,
            two companions of the same leader do not push each other either, and the
            steered keep :data:`BAG_KEEP_OUT_M` from every bag on the floor.

    Returns:
        the number of tracks changed.
    """
    cfg = spec.crowd
    assert cfg is not None
    dt = 1.0 / cfg.rate_hz
    n_steps = tick_count(duration, cfg.rate_hz)  # the count the budget check limits
    grid = np.arange(n_steps) * dt
    person, win, script, mobile = _agent_windows(compiled, grid, duration, dt)
    if steered is not None:
        for ag, pid in person.items():
            if pid not in steered:
                mobile[ag] = np.zeros_like(mobile[ag])
    # steering only the generated people is a newer mode: it also keeps groups' companions
    # from pushing each other (the default keeps the recorded scenes' tracks unchanged)
    exempt = _exempt_pairs(compiled, co_members=steered is not None)
    if not any(m.any() for m in mobile.values()):
        return 0
    keep_out = _bag_keep_out(compiled) if steered is not None else []
    out = _simulate_crowd(spec, n_steps, dt, person, win, script, mobile, exempt, keep_out)
    changed: set[int] = set()
    for aid in win:
        pid = person[aid]
        if _rewrite_track(compiled, grid, dt, pid, win[aid], script[aid], mobile[aid], out[aid]):
            changed.add(pid)
    return len(changed)


def _agent_windows(
    compiled: CompiledScenario, grid: np.ndarray, duration: float, dt: float
) -> tuple[
    dict[int, int], dict[int, tuple[int, int]], dict[int, np.ndarray], dict[int, np.ndarray]
]:
    """One agent per visit (a person who leaves and comes back is absent in between).

    Args:
        grid: (n_steps,) simulation times, s, spaced ``dt``.

    Returns:
        per agent: person id, window ``[k0, k1)`` on the grid, scripted positions
        ``(k1 - k0, 2)`` m, and mobile mask ``(k1 - k0,)``.
    """
    person: dict[int, int] = {}  # agent -> person id
    win: dict[int, tuple[int, int]] = {}
    script: dict[int, np.ndarray] = {}
    mobile: dict[int, np.ndarray] = {}
    for aid, tr in compiled.tracks.items():
        for t_in, t_out in tr.presence():
            k0 = int(np.searchsorted(grid, t_in - 1e-9, side="left"))
            k1 = int(np.searchsorted(grid, min(t_out, duration + dt) - 1e-9, side="left"))
            if k1 <= k0:
                continue
            ag = len(person)
            person[ag] = aid
            ts = grid[k0:k1]
            win[ag] = (k0, k1)
            script[ag] = tr.position(ts)
            mobile[ag] = np.fromiter((tr.activity(float(t)) in MOBILE for t in ts), bool, len(ts))
    return person, win, script, mobile


def _bag_keep_out(compiled: CompiledScenario) -> list[tuple[float, float, float, float]]:
    """``(x m, y m, from s, to s)`` of every bag lying on the floor (set down until picked
    up), the discs the steered people keep out of."""
    out = []
    for e in compiled.luggage_events:
        if e.kind == "set_down":
            ups = [
                u.t
                for u in compiled.luggage_events
                if u.kind == "pick_up" and u.luggage_id == e.luggage_id and u.t > e.t
            ]
            out.append((e.xy[0], e.xy[1], e.t, min(ups, default=np.inf)))
    return out


def _exempt_pairs(compiled: CompiledScenario, co_members: bool = False) -> set[tuple[int, int]]:
    """Person-id pairs ``(low, high)`` scripted to interact: they do not repel. With
    ``co_members`` also every two companions walking with the same leader (their
    formation is scripted too; without it two companions a metre apart push each other
    out of it)."""
    exempt: set[tuple[int, int]] = set()
    by_leader: dict[int, set[int]] = {}
    for aid, tr in compiled.tracks.items():
        for _t0, _t1, kind, other in tr.interactions:
            exempt.add((min(aid, other), max(aid, other)))
            if kind == "walking_together":
                by_leader.setdefault(other, set()).add(aid)
    if co_members:
        for members in by_leader.values():
            for a in members:
                for b in members:
                    if a < b:
                        exempt.add((a, b))
    return exempt


def _simulate_crowd(
    spec: ScenarioSpec,
    n_steps: int,
    dt: float,
    person: dict[int, int],
    win: dict[int, tuple[int, int]],
    script: dict[int, np.ndarray],
    mobile: dict[int, np.ndarray],
    exempt: set[tuple[int, int]],
    keep_out: list[tuple[float, float, float, float]] | None = None,
) -> dict[int, np.ndarray]:
    """Step the agents through the grid (step ``dt`` s) under the social force; a steered
    agent never enters a ``keep_out`` disc ``(x m, y m, from s, to s)`` of radius
    :data:`BAG_KEEP_OUT_M` while it is there (it is put back on the disc's edge).

    Returns:
        per agent, its simulated positions over its window, ``(k1 - k0, 2)`` m.
    """
    cfg = spec.crowd
    assert cfg is not None
    starts: dict[int, list[int]] = {}
    for aid, (k0, _k1) in win.items():
        starts.setdefault(k0, []).append(aid)
    pos: dict[int, np.ndarray] = {}
    out: dict[int, np.ndarray] = {aid: script[aid].copy() for aid in win}
    active: list[int] = []
    f = spec.environment.floor
    lo = np.array([f.x_min + 0.15, f.y_min + 0.15])
    hi = np.array([f.x_max - 0.15, f.y_max - 0.15])
    for k in range(n_steps):
        for aid in starts.get(k, []):
            active.append(aid)
            pos[aid] = script[aid][0].copy()
        active = [a for a in active if win[a][1] > k]
        if not active:
            continue
        if len(active) == 1:  # alone: no one to avoid, the tracking error just decays
            a = active[0]
            i = k - win[a][0]
            sa = script[a]
            s_next = sa[min(i + 1, len(sa) - 1)]
            if mobile[a][i]:
                x = pos[a]
                out[a][i] = x
                pos[a] = x + (s_next - sa[i]) + (sa[i] - x) * (dt / TAU_S)
            else:
                pos[a] = s_next.copy()
            continue
        n = len(active)
        j = np.array([k - win[a][0] for a in active])
        X = np.stack([pos[a] for a in active])
        S = np.stack([script[a][i] for a, i in zip(active, j, strict=True)])
        mob = np.array([mobile[a][i] for a, i in zip(active, j, strict=True)])
        S_next = np.stack(
            [script[a][min(i + 1, len(script[a]) - 1)] for a, i in zip(active, j, strict=True)]
        )
        X = np.where(mob[:, None], X, S)  # stationary people sit where the script says
        v_script = (S_next - S) / dt
        v = v_script + (S - X) / TAU_S
        if n > 1 and mob.any():
            v = v + _repulsion(cfg, X, v_script, [person[a] for a in active], exempt)
        speed = np.linalg.norm(v, axis=1)
        cap = np.maximum(MAX_SPEED, 1.2 * np.linalg.norm(v_script, axis=1))
        v = v * np.minimum(1.0, cap / np.maximum(speed, 1e-9))[:, None]
        X_new = np.clip(X + v * dt, lo, hi)
        for cx, cy, t0, t1 in keep_out or ():
            if t0 <= k * dt <= t1:
                d = X_new - (cx, cy)
                r = np.hypot(d[:, 0], d[:, 1])
                inside = mob & (r < BAG_KEEP_OUT_M)
                if inside.any():
                    scale = BAG_KEEP_OUT_M / np.maximum(r[inside], 1e-9)
                    X_new[inside] = (cx, cy) + d[inside] * scale[:, None]
        for i, a in enumerate(active):
            out[a][j[i]] = X[i] if mob[i] else S[i]
            pos[a] = X_new[i] if mob[i] else S_next[i]
    return out


def _repulsion(
    cfg: Crowd,
    X: np.ndarray,
    v_script: np.ndarray,
    persons: list[int],
    exempt: set[tuple[int, int]],
) -> np.ndarray:
    """Social-force velocity term ``(n, 2)`` m/s on ``n`` agents at ``X`` ``(n, 2)`` m
    walking at scripted velocities ``v_script`` ``(n, 2)`` m/s; ``persons`` are their
    person ids (pairs in ``exempt`` do not repel)."""
    n = len(X)
    r2 = 2 * cfg.radius_m
    diff = X[:, None, :] - X[None, :, :]  # (n, n, 2) from j to i
    dist = np.sqrt((diff**2).sum(axis=2)) + np.eye(n)
    # two people on the same spot (a follower entering where its leader did):
    # push apart along a fixed direction instead of dividing by zero
    same = dist < 1e-6
    dist = np.where(same, 1e-6, dist)
    nrm = np.where(same[..., None], np.array([0.0, 1.0]), diff / dist[..., None])
    heading = v_script / np.maximum(np.linalg.norm(v_script, axis=1), 1e-6)[:, None]
    cos_phi = -(nrm * heading[:, None, :]).sum(axis=2)
    w = LAMBDA + (1 - LAMBDA) * (1 + cos_phi) / 2
    mag = cfg.strength * np.exp((r2 - dist) / cfg.range_m) * w
    mag[dist > CUTOFF_M] = 0.0
    np.fill_diagonal(mag, 0.0)
    if exempt:
        for a_i in range(n):
            a = persons[a_i]
            for b_i in range(a_i + 1, n):
                b = persons[b_i]
                if (min(a, b), max(a, b)) in exempt:
                    mag[a_i, b_i] = mag[b_i, a_i] = 0.0
    return (mag[..., None] * nrm).sum(axis=1)


def _rewrite_track(
    compiled: CompiledScenario,
    grid: np.ndarray,
    dt: float,
    pid: int,
    window: tuple[int, int],
    script: np.ndarray,
    m: np.ndarray,
    simulated: np.ndarray,
) -> bool:
    """Blend one agent's simulated positions ``(L, 2)`` m into person ``pid``'s key
    frames; returns whether the track changed (offset at least ``MIN_CHANGE_M``)."""
    k0, _k1 = window
    if not m.any():
        return False
    # taper: weight rises from 0 to 1 over TAPER_S away from any non-mobile sample
    # or window edge, so stationary intervals and entry/exit points are exact
    idx = np.arange(len(m))
    fixed = np.flatnonzero(~m)
    edges = np.concatenate([[-1, len(m)], fixed])
    edges.sort()
    pos_e = np.searchsorted(edges, idx)
    gap = np.minimum(idx - edges[pos_e - 1], edges[np.minimum(pos_e, len(edges) - 1)] - idx)
    wgt = np.clip((gap - 1) * dt / TAPER_S, 0.0, 1.0)
    wgt[~m] = 0.0
    off = (simulated - script) * wgt[:, None]
    if np.abs(off).max() < MIN_CHANGE_M:
        return False
    tr = compiled.tracks[pid]
    ts = grid[k0 : k0 + len(m)]
    kt = np.asarray(tr.key_t, float)
    kxy = np.asarray(tr.key_xy, float).reshape(-1, 2)
    w_at_keys = np.interp(kt, ts, wgt, left=0.0, right=0.0)
    keep = w_at_keys <= 0.0
    samp = wgt > 0
    new_t = np.concatenate([kt[keep], ts[samp]])
    new_xy = np.concatenate([kxy[keep], (script + off)[samp]])
    order = np.argsort(new_t, kind="stable")
    tr.key_t = [float(x) for x in new_t[order]]
    tr.key_xy = [(float(x), float(y)) for x, y in new_xy[order]]
    return True
