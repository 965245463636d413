"""The ``concourse`` population (scenarios/concourse.py): determinism, PETS density, bag
clearance, the scripted actors untouched, and the closed form of "between camera and bag"."""

from __future__ import annotations

import numpy as np
import pytest

from contracts.camera import PinholeCamera
from contracts.event_rules import in_view
from contracts.pets_rules import pets_reference_events
from scenarios.concourse import between_reach, hides
from scenarios.population import expand_population
from scenarios.registry import resolve
from sim.simulate import Simulation

SEED = 1
FPS = 25.0


@pytest.fixture(scope="module")
def busy():
    spec, _ = resolve("pets-busy")
    return Simulation(spec, SEED, pose_people=False)


@pytest.fixture(scope="module")
def s7():
    spec, _ = resolve("pets-s7")
    return Simulation(spec, SEED, pose_people=False)


def _positions(sim, t):
    """id → (T, 2) positions at times ``t`` (NaN while absent)."""
    out = {}
    for aid, tr in sim.compiled.tracks.items():
        xy = np.full((len(t), 2), np.nan)
        here = tr.present(t)
        xy[here] = tr.position(t[here])
        out[aid] = xy
    return out


def test_expansion_is_deterministic_per_seed():
    spec, _ = resolve("pets-busy")
    a = expand_population(spec, 4, spec.duration).actors
    b = expand_population(spec, 4, spec.duration).actors
    c = expand_population(spec, 5, spec.duration).actors
    assert a == b
    assert a != c
    # a shorter session keeps a subset of the same people (the draws do not depend on it)
    short = expand_population(spec, 4, 20.0).actors
    assert 0 < len(short) < len(a) and all(x in a for x in short)


def test_pets_density_people_and_peak_in_view(busy):
    spec = busy.spec
    generated = [a for a in spec.actors if a.role == "passenger"]
    assert 54 <= len(generated) <= 60 and len(spec.actors) >= 45
    cam = PinholeCamera.from_spec(spec.sensors.cameras[0])
    t = np.arange(0.0, spec.duration, 0.2)
    pos = _positions(busy, t)
    seen = sum(in_view(cam, xy).astype(int) for xy in pos.values())
    assert seen.max() >= 15


def test_scripted_actors_and_their_events_are_unchanged(busy, s7):
    t = np.arange(0.0, s7.spec.duration, 1.0 / FPS)
    p7, pb = _positions(s7, t), _positions(busy, t)
    for aid in p7:
        np.testing.assert_array_equal(p7[aid], pb[aid])
    (drop,) = [e for e in busy.compiled.luggage_events if e.kind == "set_down"]
    start = int(np.searchsorted(t, drop.t))

    def events(pos):
        d = {k: np.where(t >= drop.t, np.hypot(*(xy - drop.xy).T), np.inf) for k, xy in pos.items()}
        d = {k: np.nan_to_num(v, nan=np.inf) for k, v in d.items()}
        others = np.stack([v for k, v in d.items() if k != drop.actor_id])
        return pets_reference_events(d[drop.actor_id], others, start, len(t) - 1, FPS)

    assert events(pb) == events(p7) and events(p7)["alarm"]


def test_generated_people_keep_clear_of_the_bag_but_pass_it(busy):
    t = np.arange(0.0, busy.spec.duration, 1.0 / FPS)
    (drop,) = [e for e in busy.compiled.luggage_events if e.kind == "set_down"]
    scripted = {1, 2, 3, 4, 5, 6, 11, 12}
    pos = _positions(busy, t)
    near = 0
    for aid, xy in pos.items():
        if aid in scripted:
            continue
        d = np.hypot(*(xy - drop.xy).T)
        assert np.nanmin(d, initial=np.inf) > 1.0, aid  # never attends (1 m), let alone 0.5
        near += bool(np.nanmin(d, initial=np.inf) <= 3.0)
    assert near >= 8
    cam = busy.spec.sensors.cameras[0]
    bag = (drop.xy[0], drop.xy[1], 0.3)
    down = t >= drop.t
    hiding = {
        aid
        for aid, xy in pos.items()
        if aid not in scripted and hides(cam.position, bag, xy[down]).any()
    }
    assert len(hiding) >= 3


def test_hides_closed_form():
    cam, bag = (10.0, 0.0, 5.0), (0.0, 0.0, 0.3)
    # the sight line is at 0.3 + 4.7 x / 10 m over the ground point (x, 0)
    pts = [(2.0, 0.0), (2.0, 0.2), (2.0, 0.4), (4.0, 0.0), (-1.0, 0.0), (np.nan, 0.0)]
    assert hides(cam, bag, pts, height=1.6, radius=0.25).tolist() == [
        True,  # ray at 1.24 m: through the body
        True,  # 0.2 m to the side: within the 0.25-m radius
        False,  # 0.4 m to the side: beside the line
        False,  # ray at 2.18 m: over the head
        False,  # behind the bag
        False,  # absent
    ]
    assert between_reach(cam, bag[:2], height=1.6) == pytest.approx(10 * 1.3 / 4.7)
    # a camera lower than the person: anywhere on the line hides the bag
    assert hides((10.0, 0.0, 1.0), bag, [(8.0, 0.0)]).tolist() == [True]
