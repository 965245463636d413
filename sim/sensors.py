"""Sensors as views of a simulation: the :class:`Sensor` protocol and the sensor registry.

A sensor observes the simulation and never changes it (as a kubric ``View`` observes its
scene). :func:`sim.generate.generate` builds one sensor per entry of the spec's
``sensors`` block (:func:`build_sensors`), asks each what it needs
(:meth:`Sensor.needs`), combines the needs (:func:`combine_needs`) into the
:class:`SimNeeds` the :class:`~sim.simulate.Simulation` is built with, then hands every
tick's state to every sensor (:meth:`Sensor.on_tick`) and finally lets each write its
files (:meth:`Sensor.finish`, which returns the sensor's manifest entries).

Adding a sensor type: one module with a class implementing :class:`Sensor` and a
factory ``(spec, context) -> list[Sensor]``, plus one entry in :data:`SENSOR_FACTORIES`
(and, if a pipeline consumes it, one row in :data:`contracts.sensors.SENSOR_ROUTES`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from contracts.sensors import load

__all__ = [
    "SENSOR_FACTORIES",
    "GenerateContext",
    "Sensor",
    "SensorNeeds",
    "SimNeeds",
    "build_sensors",
    "combine_needs",
]


@dataclass(frozen=True)
class SensorNeeds:
    """What one sensor needs from the simulation.

    Attributes:
        pose: articulated person poses (``PersonState.poses``) are needed.
        pose_strides: with ``pose``, pose only at ticks ``k`` with ``k % s == 0`` for some
            ``s`` in this tuple; ``None`` = at every tick.
        bodies: pybullet person bodies (``True`` needed, ``False`` must not exist, since
            they would be hit by rays meant for another model; ``None`` no preference).
    """

    pose: bool = False
    pose_strides: tuple[int, ...] | None = None
    bodies: bool | None = None


@dataclass(frozen=True)
class SimNeeds:
    """The combined needs a :class:`~sim.simulate.Simulation` runs with.

    Attributes:
        pose: compute person part poses at all (some tick).
        pose_strides: pose only at ticks divisible by one of these (``None`` = every tick).
        bodies: create pybullet bodies for the people present.
    """

    pose: bool = False
    pose_strides: tuple[int, ...] | None = None
    bodies: bool = False

    def pose_at(self, k: int) -> bool:
        """Whether people are posed at tick ``k``."""
        if not self.pose:
            return False
        return self.pose_strides is None or any(k % s == 0 for s in self.pose_strides)


def combine_needs(needs: Sequence[SensorNeeds]) -> SimNeeds:
    """One :class:`SimNeeds` from every sensor's needs.

    Posing: at every tick if one posing sensor needs every tick, else at the union of
    the strides. Bodies: only if some sensor needs them (``True``; the pybullet laser
    caster). A camera poses people but casts no pybullet rays, so it gets none (they
    would only cost the ticks' body moves; they live in the ray world and never touch
    the physics, :mod:`sim.world`).
    """
    posing = [n for n in needs if n.pose]
    strides: tuple[int, ...] | None = None
    if posing and all(n.pose_strides is not None for n in posing):
        strides = tuple(sorted({s for n in posing for s in n.pose_strides or ()}))
    bodies = any(n.bodies is True for n in needs)
    return SimNeeds(pose=bool(posing), pose_strides=strides, bodies=bodies)


class Sensor(Protocol):
    """A view of the simulation that records one or more dataset sensors."""

    def needs(self) -> SensorNeeds:
        """What this sensor needs from the simulation (read before it is built)."""
        ...

    def start(self, sim: Any, writer: Any) -> None:
        """Called once with the built simulation and the dataset writer, before the
        first tick."""
        ...

    def on_tick(self, state: Any) -> None:
        """Observe one tick's :class:`~sim.simulate.TickState` (after its physics and
        posing; ``state.world`` is not used: the sensor reads ``sim.world``)."""
        ...

    def finish(self, writer: Any) -> list[dict[str, Any]]:
        """Write the sensor's files into ``writer``; returns its manifest ``sensors``
        entries (one per recorded device)."""
        ...

    def abort(self) -> None:
        """Release workers after a failure (files are discarded with the partial
        dataset)."""
        ...

    def timing(self) -> dict[str, float]:
        """Seconds spent by this sensor, by stage (merged into the generate timing)."""
        ...

    def summary(self) -> dict[str, Any]:
        """Counts for the generate summary (e.g. ``frames``, ``laser_rays``)."""
        ...


@dataclass(frozen=True)
class GenerateContext:
    """What sensor factories get from :func:`sim.generate.generate`.

    Attributes:
        seed: the dataset seed; duration: override of the spec duration, s (or None).
        render: camera frames are rendered; lasers: laser scans are written.
        workers: camera rendering processes; laser_caster: caster override or None.
        frame_sink: a :class:`sim.camera_job.FrameSink` or None.
        cameras: names of the cameras written (None: every camera of the spec).
        render_profile: the camera render profile (:data:`sim.render_fast.PROFILES`):
            "default" (byte-stable) or "fast" (opt-in, :mod:`sim.render_fast`).
    """

    seed: int
    duration: float | None
    render: bool = True
    lasers: bool = True
    workers: int = 1
    laser_caster: str | None = None
    frame_sink: Any = None
    cameras: tuple[str, ...] | None = None
    render_profile: str = "default"


#: spec ``sensors`` field → ``"module:factory"``; a factory ``(spec, GenerateContext)``
#: returns the sensors of that field (possibly none). Order = manifest order.
SENSOR_FACTORIES: dict[str, str] = {
    "cameras": "sim.camera_job:camera_sensors",
    "lasers": "sim.laser:laser_sensors",
}


def build_sensors(spec: Any, ctx: GenerateContext) -> list[Sensor]:
    """Every sensor of ``spec``, in :data:`SENSOR_FACTORIES` order."""
    out: list[Sensor] = []
    for ref in SENSOR_FACTORIES.values():
        out.extend(load(ref)(spec, ctx))
    return out
