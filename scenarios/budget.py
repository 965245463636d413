"""Up-front budget checks: how much work and memory a run asks for, before any of it.

Every limit here is documented in the README ("Limits"). A request over a limit ends in
one :class:`~contracts.errors.VigilError` naming the field (``duration``, ``--duration``,
``tick_hz``, ``population``, ``sensors.cameras``, ...), raised before anything large is
allocated. The checks are closed-form in the spec (a few multiplications per generator),
except :func:`check_object_ticks`, which reads the compiled presence intervals (one pair
of numbers per actor) before the per-tick motion arrays are built.

The quantities:

* **ticks** = ``floor(duration × tick_hz) + 1``, the simulation steps (the same count
  :class:`sim.simulate.Simulation` runs); the social-force model steps
  ``duration × crowd.rate_hz`` times and counts against the same limit.
* **actors**: declared actors plus the expected number the ``population`` generators
  create for the session (Poisson arrivals × the largest party size; burst, desk-worker
  and ping-pong counts).
* **object-ticks** = Σ over people of the ticks from their first entry to their last
  exit, plus ``ticks`` per luggage item: the rows of ``truth/trajectories.parquet`` and
  the size of the per-tick motion arrays (about 40 bytes each). In a scene with luggage,
  the left-luggage truth also holds a dense per-frame track of every person, which
  counts as ``persons × frames``.
* **camera frames** = Σ over cameras of ``floor(duration × fps) + 1``, when rendering;
  **laser readings** = Σ over lasers of scans × beams, when lasers are written.
* **keyframes**: the motion keyframes compiled from the timelines
  (:func:`scenarios.behaviours.compile_scenario` stops at :data:`MAX_KEYFRAMES`, so a
  step that never ends — a ping-pong rally of 10⁹ s, steps of 10⁻⁹ m — is one error).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from contracts.errors import VigilError
from scenarios.models import (
    MAX_DURATION_S,
    Burst,
    Concourse,
    DeskWorkers,
    PoissonRoutes,
    ScenarioSpec,
)

#: most simulation ticks of one run (duration × tick_hz): 5.8 days at 20 Hz
MAX_TICKS = 10_000_000
#: most actors of one run, declared plus expected from the population generators
MAX_ACTORS = 20_000
#: most object-ticks of one run (people's ticks from entry to exit, luggage × ticks)
MAX_OBJECT_TICKS = 5_000_000
#: most motion keyframes of one compiled scenario (the 3-h lab needs about 67,000)
MAX_KEYFRAMES = 500_000
#: most rendered frames of one run, summed over its cameras (11 h at 25 fps)
MAX_CAMERA_FRAMES = 1_000_000
#: most laser range readings of one run (scans × beams over its lasers; the 3.5-h
#: courtyard has 91 million)
MAX_LASER_READINGS = 1_000_000_000


def tick_count(duration: float, hz: float) -> int:
    """Steps of a session: ``floor(duration × hz) + 1`` (as :class:`sim.simulate.Simulation`)."""
    return math.floor(duration * hz + 1e-9) + 1


def check_duration(value: Any, field: str = "duration") -> float:
    """``value`` as a session length in seconds: a finite number in (0, MAX_DURATION_S].

    Raises:
        VigilError: naming ``field`` (``--duration`` for the command-line override).
    """
    try:
        d = float(value)
    except (TypeError, ValueError, OverflowError):
        raise VigilError(
            f"must be a number of seconds (got {str(value)[:40]!r})", field=field
        ) from None
    if not math.isfinite(d) or d <= 0:
        raise VigilError(f"must be a positive, finite number of seconds (got {d:g})", field=field)
    if d > MAX_DURATION_S:
        raise VigilError(
            f"{d:g} s is longer than the limit of {MAX_DURATION_S:g} s (11.6 days)", field=field
        )
    return d


def expected_generated_actors(spec: ScenarioSpec, duration: float) -> float:
    """Expected number of people the ``population`` generators create in ``duration`` s
    (an upper estimate: every Poisson party counted at the largest group size)."""
    total = 0.0
    for g in spec.population:
        if isinstance(g, PoissonRoutes):
            t_end = min(g.t_end if g.t_end is not None else math.inf, duration)
            window = max(0.0, t_end - g.t_start)
            arrivals = sum(r.rate_per_min for r in g.routes) / 60.0 * window
            per_party = 1.0 + g.group_prob * (max(g.group_size) - 1) + g.follow_prob
            total += arrivals * per_party
        elif isinstance(g, Burst):
            total += g.count if g.at < duration else 0
        elif isinstance(g, DeskWorkers):
            total += g.count
        elif isinstance(g, Concourse):  # at most ``people``, arrivals after the end dropped
            total += g.people
        else:  # pingpong: two players and a spectator
            total += 3
    return total


def check_session(
    spec: ScenarioSpec, duration: float | None = None, field: str = "duration"
) -> None:
    """Ticks, social-force steps and actors of a session of ``duration`` s (None: the
    spec's) against the limits; ``field`` names where the duration came from.

    Raises:
        VigilError: the first limit exceeded, naming the field to change.
    """
    d = check_duration(spec.duration if duration is None else duration, field)
    ticks = tick_count(d, spec.tick_hz)
    if ticks > MAX_TICKS:
        raise VigilError(
            f"{d:g} s at tick_hz {spec.tick_hz:g} is {ticks:,} ticks, more than the limit of "
            f"{MAX_TICKS:,}; shorten the session or lower tick_hz",
            field=field,
        )
    if spec.crowd is not None and spec.crowd.enabled:
        steps = tick_count(d, spec.crowd.rate_hz)
        if steps > MAX_TICKS:
            raise VigilError(
                f"{d:g} s at {spec.crowd.rate_hz:g} Hz is {steps:,} social-force steps, more "
                f"than the limit of {MAX_TICKS:,}",
                field="crowd.rate_hz",
            )
    actors = len(spec.actors) + expected_generated_actors(spec, d)
    if actors > MAX_ACTORS:
        raise VigilError(
            f"{d:g} s would create about {actors:,.0f} actors, more than the limit of "
            f"{MAX_ACTORS:,}; lower the arrival rates or shorten the session",
            field="population" if spec.population else "actors",
        )


def check_rendering(
    spec: ScenarioSpec,
    duration: float | None = None,
    field: str = "duration",
    cameras: Sequence[str] | None = None,
) -> None:
    """Rendered frames × cameras (those named ``cameras``; None: all) of a session
    against :data:`MAX_CAMERA_FRAMES`.

    Raises:
        VigilError: naming ``sensors.cameras``.
    """
    d = check_duration(spec.duration if duration is None else duration, field)
    cams = [c for c in spec.sensors.cameras if cameras is None or c.name in cameras]
    frames = sum(tick_count(d, cam.fps) for cam in cams)
    if frames > MAX_CAMERA_FRAMES:
        n = len(cams)
        raise VigilError(
            f"{d:g} s with {n} camera(s) is {frames:,} frames to render, more than the limit "
            f"of {MAX_CAMERA_FRAMES:,}; shorten the session, drop cameras or use --no-render",
            field="sensors.cameras",
        )


def check_lasers(
    spec: ScenarioSpec, duration: float | None = None, field: str = "duration"
) -> None:
    """Laser readings (scans × beams, summed over lasers) against :data:`MAX_LASER_READINGS`.

    Raises:
        VigilError: naming ``sensors.lasers``.
    """
    d = check_duration(spec.duration if duration is None else duration, field)
    total = 0
    for las in spec.sensors.lasers:
        total += tick_count(d, las.rate_hz) * las.n_beams
    if total > MAX_LASER_READINGS:
        n = len(spec.sensors.lasers)
        raise VigilError(
            f"{d:g} s with {n} laser(s) is {total:,} range readings, more than the limit of "
            f"{MAX_LASER_READINGS:,}; shorten the session, drop lasers or use --no-lasers",
            field="sensors.lasers",
        )


def check_budget(
    spec: ScenarioSpec,
    duration: float | None = None,
    render: bool = True,
    field: str = "duration",
    lasers: bool = True,
    cameras: Sequence[str] | None = None,
) -> None:
    """Every up-front check of a run: :func:`check_session`, :func:`check_rendering` when
    ``render`` (of the cameras named ``cameras``; None: all) and :func:`check_lasers`
    when ``lasers``."""
    check_session(spec, duration, field)
    if render:
        check_rendering(spec, duration, field, cameras)
    if lasers:
        check_lasers(spec, duration, field)


def check_object_ticks(
    presence: Iterable[tuple[float, float]],
    n_luggage: int,
    duration: float,
    tick_hz: float,
    frame_hz: float,
) -> int:
    """Object-ticks of a compiled session against :data:`MAX_OBJECT_TICKS`.

    Args:
        presence: per person, (first entry, last exit) in s (exit may be inf).
        n_luggage: luggage items (each counts every tick).
        duration: session length, s; tick_hz: simulation rate, Hz.
        frame_hz: rate of the left-luggage truth series (the first camera's fps, else
            ``tick_hz``); with luggage, ``persons × frames`` counts against the limit too.

    Returns:
        the object-ticks.

    Raises:
        VigilError: naming ``actors`` (or ``luggage``).
    """
    ticks = tick_count(duration, tick_hz)
    total = n_luggage * ticks
    persons = 0
    for t_in, t_out in presence:
        persons += 1
        span = min(t_out, duration) - max(t_in, 0.0)
        if span >= 0:
            total += min(ticks, math.floor(span * tick_hz) + 2)
    if total > MAX_OBJECT_TICKS:
        raise VigilError(
            f"{total:,} object-ticks (people and luggage present × ticks) over {duration:g} s, "
            f"more than the limit of {MAX_OBJECT_TICKS:,}; shorten the session or lower tick_hz",
            field="actors",
        )
    series = persons * tick_count(duration, frame_hz) if n_luggage else 0
    if series > MAX_OBJECT_TICKS:
        raise VigilError(
            f"left-luggage truth needs {persons} person tracks × "
            f"{tick_count(duration, frame_hz):,} frames = {series:,} samples, more than the "
            f"limit of {MAX_OBJECT_TICKS:,}; shorten the session",
            field="luggage",
        )
    return total
