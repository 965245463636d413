"""Scene event truth from simulator states (hand-made tick states, closed-form answers)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from contracts.camera import PinholeCamera, look_at_rotation
from sim.truth_events import events_document
from sim.truth_scene import SceneSummary, scene_events

FPS = 25.0


def _camera() -> PinholeCamera:
    """Looks down at the origin from 30 m: sees |x|, |y| up to about 10 m."""
    pos = np.array([0.0, -0.01, 30.0])
    R = look_at_rotation(pos, np.zeros(3))
    K = np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
    return PinholeCamera("cam", 640, 480, FPS, K, np.zeros(5), R, -R @ pos)


def _person(pid: int, x: float, y: float = 0.0) -> SimpleNamespace:
    return SimpleNamespace(id=pid, x=x, y=y, kind="person")


def _bag(lid: int, x: float, carried_by: int | None) -> SimpleNamespace:
    pose = np.eye(4)
    pose[0, 3] = x
    return SimpleNamespace(id=lid, pose=pose, carried_by=carried_by)


def _run(states: list[tuple[list, list]], owners: dict[int, int]) -> list[dict]:
    s = SceneSummary(len(states), FPS)
    for f, (persons, bags) in enumerate(states):
        s.add(SimpleNamespace(persons=persons, luggage=bags), f)
    return scene_events(s, _camera(), owners)


def test_person_in_view_61_s_loiters_at_60_s_out_of_view_never() -> None:
    states = [([_person(1, 0.0), _person(2, 50.0)], []) for _ in range(1525)]
    ev = _run(states, {})
    assert [(e["type"], e["frame"], e["person_id"]) for e in ev] == [("loitering", 1500, 1)]
    assert ev[0]["start_frame"] == 0


def _pick_up_states(picker: int) -> list[tuple[list, list]]:
    """1 carries bag 101 in, sets it down at frame 10, steps away; ``picker`` takes it at 300."""
    out = []
    for f in range(400):
        carrier = 1 if f < 10 else (picker if f >= 300 else None)
        out.append(
            ([_person(1, 3.0 if f >= 10 else 0.0), _person(2, -0.5)], [_bag(101, 0.0, carrier)])
        )
    return out


def test_non_owner_pick_up_is_a_theft_at_the_pick_up_frame() -> None:
    ev = _run(_pick_up_states(picker=2), {101: 1})
    assert [(e["type"], e["frame"]) for e in ev] == [("theft", 300)]
    assert ev[0]["person_id"] == 2 and ev[0]["owner_id"] == 1 and ev[0]["xy"] == [0.0, 0.0]


def test_owner_pick_up_is_no_theft() -> None:
    assert _run(_pick_up_states(picker=1), {101: 1}) == []


def test_meeting_of_two_people_in_view() -> None:
    states = [
        ([_person(1, 0.0), _person(2, 1.0 if 200 <= f < 400 else 5.0)], []) for f in range(600)
    ]
    ev = _run(states, {})
    assert [(e["type"], e["frame"], e["person_ids"]) for e in ev] == [
        ("meeting", 200, [1, 2]),
        ("group_split", 400, [1, 2]),
    ]


def test_document_keeps_left_luggage_records_and_lists_types() -> None:
    scene = [{"type": "loitering", "frame": 1500, "person_id": 1, "start_frame": 0, "xy": [0, 0]}]
    old = events_document([])
    new = events_document([], scene=scene)
    assert old["events"] == [] and old["event_types"] == ["warning", "alarm"]
    assert new["events"] == scene and "theft" in new["event_types"]
    assert new["events_format"] == 2


def test_a_prop_between_camera_and_person_delays_the_stay() -> None:
    """Person 1 stands behind a tall box (between it and the camera above) for 100
    frames, then steps out: the stay starts when the camera films them."""
    box = np.array([[0.0, 0.0, 10.0, 3.0, 3.0, 2.0, 0.0]])  # a roof over the origin
    states = [([_person(1, 0.0 if f < 100 else 5.0)], []) for f in range(1700)]
    s = SceneSummary(len(states), FPS)
    for f, (persons, bags) in enumerate(states):
        s.add(SimpleNamespace(persons=persons, luggage=bags), f)
    ev = scene_events(s, _camera(), {}, heights={1: 1.8}, boxes=box)
    assert [(e["type"], e["frame"], e["start_frame"]) for e in ev] == [("loitering", 1600, 100)]
    assert scene_events(s, _camera(), {}, heights={1: 1.8})[0]["start_frame"] == 0


def test_rederive_rewrites_only_the_events_of_a_dataset(tmp_path, base_spec) -> None:
    import json

    from contracts.errors import VigilError
    from scenarios.spec import spec_from_dict
    from sim.generate import generate
    from sim.rederive_truth import rederive

    spec = spec_from_dict({**base_spec, "duration": 2.0})
    ds, _ = generate(spec, tmp_path / "ds", seed=0, render=False, lasers=False)
    events = ds / "truth" / "events.json"
    good = events.read_bytes()
    events.write_text(json.dumps({**json.loads(good), "events": []}))
    traj = (ds / "truth" / "trajectories.parquet").read_bytes()
    assert rederive(ds) is True and events.read_bytes() == good
    assert (ds / "truth" / "trajectories.parquet").read_bytes() == traj
    man = json.loads((ds / "manifest.json").read_text())
    from contracts.io import sha256_file

    assert man["files"]["truth/events.json"] == sha256_file(events)
    (ds / "truth" / "trajectories.parquet").write_bytes(traj[:-1] + b"x")
    with pytest.raises(VigilError, match="trajectories"):
        rederive(ds)
