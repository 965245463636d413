"""The oracle's scene: the persons the ground camera films (the truth's presence rule)."""

from __future__ import annotations

import json

import numpy as np

from bench.oracle_scene import in_view_tracks
from contracts import event_rules as rules
from contracts.camera import PinholeCamera
from contracts.io import read_calibration, read_manifest, read_trajectories
from pipeline.events.tracks import GroundTracks
from scenarios.registry import resolve
from sim.generate import generate
from sim.truth_scene import occluder_boxes


def test_in_view_tracks_are_the_filmed_persons(tmp_path) -> None:
    spec, _ = resolve("pets-s1")
    ds, _ = generate(spec, tmp_path / "ds", seed=0, duration=8.0, render=False, lasers=False)
    cam_entry = next(s for s in read_manifest(ds)["sensors"] if s["type"] == "camera")
    cam = PinholeCamera.from_dict(read_calibration(ds, cam_entry))
    bag = GroundTracks(frame=[5], t=[0.2], id=[101], kind=["luggage"], x=[0.2], y=[-0.4])
    got = in_view_tracks(ds, cam_entry, bag)
    t = read_trajectories(ds).to_pydict()
    rows: dict[tuple[int, int], tuple[float, float, str]] = {}
    for f, i, k, x, y, p in zip(t["frame"], t["id"], t["type"], t["x"], t["y"], t["posture"],
                                strict=True):  # fmt: skip
        if k == "person":
            rows[(f, i)] = (x, y, p)  # the last tick of the frame
    heights = {o["id"]: o["appearance"]["height"]
               for o in json.loads((ds / "truth/objects.json").read_text())["objects"]
               if o["type"] == "person"}  # fmt: skip
    boxes = occluder_boxes(spec.environment)
    want, root_in = set(), set()
    for pid in sorted({i for _, i in rows}):
        frames = sorted(f for f, i in rows if i == pid)
        xy = np.array([rows[(f, pid)][:2] for f in frames])
        h = [rules.posture_height(heights[pid], rows[(f, pid)][2]) for f in frames]
        mask = np.zeros(max(frames) + 1, dtype=bool)
        mask[frames] = rules.filmed(cam, xy, np.asarray(h), boxes)
        mask = rules.drop_glimpses(mask, cam.fps)
        want |= {(f, pid) for f in frames if mask[f]}
        root_in |= {(f, pid) for f, v in zip(frames, rules.in_view(cam, xy), strict=True) if v}
    human = got.kind == "human"
    have = {(int(f), int(i)) for f, i in zip(got.frame[human], got.id[human], strict=True)}
    assert want and have == want
    for f, i, x, y in zip(got.frame[human], got.id[human], got.x[human], got.y[human], strict=True):
        assert rows[(int(f), int(i))][:2] == (x, y)
    assert list(got.id[~human]) == [101]
    # pets-s1's owner enters behind an occluder: in the image by its root point over a
    # second before the camera films it
    first_root = min(f for f, i in root_in if i == 1)
    first_filmed = min(f for f, i in have if i == 1)
    assert first_filmed - first_root > 25
