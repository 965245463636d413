"""Spec fields of the look: dressing sets, the varied appearance, carry styles."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from contracts.errors import VigilError
from scenarios.appearance import Appearance, look_rng, vary
from scenarios.spec import spec_from_dict, spec_to_dict

BIN = {"kind": "bin", "center": [2.0, -2.0], "size": [0.45, 0.45, 0.85]}


def test_dressing_joins_the_props_once(base_spec):
    d = copy.deepcopy(base_spec)
    d["scene"] = {"dressings": {"pets": [BIN]}}
    assert len(spec_from_dict(d).environment.props) == 1  # not chosen: nothing added
    d["scene"]["dressing"] = "pets"
    spec = spec_from_dict(d)
    assert [p.kind for p in spec.environment.props] == ["pillar", "bin"]
    again = spec_from_dict(spec_to_dict(spec))  # a saved spec reloads the same
    assert again == spec


def test_unknown_dressing_is_one_line_naming_the_field(base_spec):
    d = copy.deepcopy(base_spec)
    d["scene"] = {"dressing": "nope", "dressings": {"pets": [BIN]}}
    with pytest.raises(VigilError, match=r"scene\.dressing 'nope'"):
        spec_from_dict(d)


def test_dressing_boxes_glass_is_transparent_and_the_rest_opaque():
    from scenarios.spec import Prop
    from sim.props import dressing_boxes

    bal = dressing_boxes(Prop(kind="balustrade", center=(0, 0), size=(3.0, 0.08, 1.0)))
    assert [b.material for b in bal].count("glass") == 1
    assert sum(b.label == "post" for b in bal) == 3  # every 1.5 m over 3 m: 3 posts
    assert max(b.center[2] + b.size[2] / 2 for b in bal) == pytest.approx(1.0)
    sign = Prop(kind="sign", center=(1.0, 2.0), size=(0.06, 1.6, 0.4), elevation=2.5)
    a, b = dressing_boxes(sign), dressing_boxes(sign)
    assert a == b and sum(x.label == "sign_text" for x in a) >= 10  # seeded lettering
    assert min(x.center[2] - x.size[2] / 2 for x in a if x.label == "sign") == pytest.approx(2.5)


def test_vary_is_per_person_and_keeps_fixed_colours():
    base = Appearance((30, 40, 90), (35, 35, 45), (200, 160, 120), (30, 25, 20), 1.7, 1.0)
    one = vary(base, look_rng(3, 7))
    assert one == vary(base, look_rng(3, 7))
    assert one != vary(base, look_rng(4, 7)) or one != vary(base, look_rng(3, 8))
    looks = [vary(base, look_rng(0, k)) for k in range(60)]
    assert len({a.top.kind if a.top else "plain" for a in looks}) >= 4
    assert len({a.hair_style for a in looks}) == 4
    assert len({a.skin for a in looks}) > 30  # a continuous range of skin tones

    class Fixed:
        skin, hair = (10, 20, 30), None

    assert vary(base, look_rng(1, 1), fixed=Fixed).skin == (10, 20, 30)
    assert set(base.to_dict()) == {"shirt", "trousers", "skin", "hair", "height", "build"}
    assert "top" in one.to_dict()


def test_carry_styles_place_the_bag_where_it_is_carried():
    from sim.luggage import LUGGAGE_TYPES, carried_pose

    lt = LUGGAGE_TYPES["suitcase"]
    hand = carried_pose(lt, 0.0, 0.0, 0.0, 1.75, "hand")
    pull = carried_pose(lt, 0.0, 0.0, 0.0, 1.75, "pull")
    shoulder = carried_pose(lt, 0.0, 0.0, 0.0, 1.75, "shoulder")
    assert hand[1, 3] < 0 < shoulder[1, 3]  # right hand, left hip
    assert pull[0, 3] < -0.3  # behind
    sx, sy, sz = (v / 2 for v in lt.size)
    corners = np.array([[x, y, z, 1] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    z = (pull @ corners.T)[2]
    assert z.min() == pytest.approx(0.0, abs=1e-9)  # rolled on its lower edge
    assert (
        carried_pose(lt, 1, 2, 0.3, 1.8).tolist() == carried_pose(lt, 1, 2, 0.3, 1.8, None).tolist()
    )


def test_look_knob_level_zero_is_a_no_op_and_one_turns_everything_on():
    from scenarios.look import apply_look
    from scenarios.registry import resolve

    spec, _ = resolve("pets-s7")
    d = spec_to_dict(spec)
    before = copy.deepcopy(d)
    apply_look(d, 0)
    assert d == before
    apply_look(d, 1.0)
    on = spec_from_dict(d)
    assert on.appearance.style == "varied" and on.scene.dressing == "pets"
    assert len(on.environment.props) > len(spec.environment.props)
    assert on.lighting.drift is not None and len(on.lighting.sun_patches) == 2
    assert on.scene.camera_jitter_px == 1.0
