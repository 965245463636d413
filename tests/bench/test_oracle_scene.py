"""The oracle's scene: the persons whose feet are in the ground camera's image."""

from __future__ import annotations

import numpy as np

from bench.oracle_scene import in_view_tracks
from contracts.camera import PinholeCamera
from contracts.event_rules import in_view
from contracts.io import read_calibration, read_manifest, read_trajectories
from pipeline.events.tracks import GroundTracks
from scenarios.registry import resolve
from sim.generate import generate


def test_in_view_tracks_are_the_truth_persons_in_view(tmp_path) -> None:
    spec, _ = resolve("pets-s1")
    ds, _ = generate(spec, tmp_path / "ds", seed=0, duration=8.0, render=False, lasers=False)
    cam_entry = next(s for s in read_manifest(ds)["sensors"] if s["type"] == "camera")
    cam = PinholeCamera.from_dict(read_calibration(ds, cam_entry))
    bag = GroundTracks(frame=[5], t=[0.2], id=[101], kind=["luggage"], x=[0.2], y=[-0.4])
    got = in_view_tracks(ds, cam_entry, bag)
    t = read_trajectories(ds).to_pydict()
    rows = {}
    for f, i, k, x, y in zip(t["frame"], t["id"], t["type"], t["x"], t["y"], strict=True):
        if k == "person":
            rows.setdefault((f, i), (x, y))
    want = set()
    for (f, i), (x, y) in rows.items():
        uv, front = cam.project(np.array([[x, y, 0.0]]))
        if front[0] and 0 <= uv[0, 0] < cam.width and 0 <= uv[0, 1] < cam.height:
            want.add((f, i))
    human = got.kind == "human"
    assert want and {(int(f), int(i)) for f, i in zip(got.frame[human], got.id[human],
                                                       strict=True)} == want  # fmt: skip
    for f, i, x, y in zip(got.frame[human], got.id[human], got.x[human], got.y[human], strict=True):
        assert rows[(int(f), int(i))] == (x, y)
    assert list(got.id[~human]) == [101]
    # a camera that looks away from the floor sees nobody
    away = dict(read_calibration(ds, cam_entry))
    away["t"] = [0.0, 0.0, -100.0]
    assert in_view(PinholeCamera.from_dict(away), np.array([[0.0, 0.0]])).sum() == 0
