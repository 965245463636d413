"""Clips that start at an offset (sim/clip.py): frame range, clock and truth shifted
consistently with a run from the scenario's start."""

from __future__ import annotations

import copy
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from contracts.errors import VigilError
from scenarios.spec import spec_from_dict
from sim.camera_job import clip_frame_count, frame_count
from sim.clip import ClipNeeds, clip_origin, shift_activities, shift_events
from sim.generate import generate
from sim.sensors import SimNeeds
from tests.conftest import BASE


def test_origin_is_the_first_tick_on_a_frame():
    o = clip_origin(6.0, 20.0, 25.0, 25.0)
    assert (o.k0, o.start_frame, o.t0) == (150, 150, 6.0)
    o = clip_origin(6.01, 20.0, 25.0, 50.0)  # ticks at 50 Hz, frames at 25: tick 302
    assert (o.k0, o.start_frame, o.t0) == (302, 151, pytest.approx(6.04))
    for bad in (-1.0, 20.0, float("nan")):
        with pytest.raises(VigilError) as info:
            clip_origin(bad, 20.0, 25.0, 25.0)
        assert info.value.field == "start"


def test_a_clip_progress_bar_counts_the_clip_frames():
    # 20 s at 50 Hz ticks, 25 fps: 500 frames in all; a clip from 6.04 s (tick 302,
    # frame 151) renders 349 of them
    o = clip_origin(6.01, 20.0, 25.0, 50.0)
    assert frame_count(1000, 50.0, 25.0) == 500
    assert clip_frame_count(1000, o.k0, 50.0, 25.0) == 500 - o.start_frame == 349
    assert clip_frame_count(1000, 0, 50.0, 25.0) == 500


def test_clip_needs_pose_from_k0_with_the_clip_strides():
    needs = ClipNeeds(SimNeeds(pose=True, pose_strides=(2,), bodies=True), k0=5)
    assert [k for k in range(12) if needs.pose_at(k)] == [5, 7, 9, 11]
    assert needs.bodies


def test_shift_events_moves_frames_and_drops_the_outside():
    doc = {
        "events": [
            {"type": "loitering", "frame": 90, "start_frame": 40, "person_id": 1},
            {"type": "warning", "frame": 130, "luggage_id": 101},
            {"type": "alarm", "frame": 260, "luggage_id": 101},
        ],
        "luggage": [{"id": 101, "xy": [0, 0], "drop_frame": 20}],
        "reference_check": {"x": 1},
    }
    out = shift_events(doc, start_frame=50, n_frames=101)
    assert out["events"] == [
        {"type": "loitering", "frame": 40, "start_frame": None, "person_id": 1},
        {"type": "warning", "frame": 80, "luggage_id": 101},
    ]
    assert out["luggage"][0]["drop_frame"] is None and "reference_check" not in out
    assert out["clip"] == {"start_frame": 50, "frames": 101}
    assert doc["events"][0]["frame"] == 90  # the input is not changed


def test_shift_activities_cuts_to_the_clip():
    acts = [
        {"id": 1, "label": "walk", "t_start": 0.0, "t_end": 4.0},
        {"id": 1, "label": "stand", "t_start": 4.0, "t_end": 9.0},
        {"id": 2, "label": "walk", "t_start": 12.0, "t_end": 20.0},
    ]
    assert shift_activities(acts, 5.0, 6.0) == [
        {"id": 1, "label": "stand", "t_start": 0.0, "t_end": 4.0}
    ]


def test_generated_clip_is_the_full_run_shifted(tmp_path):
    """BASE (one owner, a bag set down at 5 s) truth-only 0-8 s against a rendered clip
    3-3.4 s: the clip's rows are the full run's rows from 3 s on, t and frame moved by
    3 s / 75 frames; 11 frames rendered; the bag on the floor before the clip."""
    d = copy.deepcopy(BASE)
    d["duration"] = 8.0
    spec = spec_from_dict(d)
    full, _ = generate(spec, tmp_path / "full", seed=0, render=False)
    clip, _ = generate(spec, tmp_path / "clip", seed=0, duration=3.4, start=3.0)
    man = json.loads((clip / "manifest.json").read_text())
    assert man["clip_start_s"] == 3.0 and man["duration_s"] == pytest.approx(0.4)
    assert man["ticks"] == 11 and man["sensors"][0]["frames"] == 11
    assert sorted(p.name for p in (clip / "cam" / "frames").iterdir())[-1] == "000010.jpg"
    a = pq.read_table(full / "truth" / "trajectories.parquet").to_pandas()
    b = pq.read_table(clip / "truth" / "trajectories.parquet").to_pandas()
    a = a[(a.frame >= 75) & (a.frame <= 85)].reset_index(drop=True)
    assert len(b) == len(a) > 0
    assert np.array_equal(b.frame.to_numpy(), a.frame.to_numpy() - 75)
    np.testing.assert_allclose(b.t.to_numpy(), a.t.to_numpy() - 3.0, atol=1e-9)
    np.testing.assert_array_equal(b[["x", "y"]].to_numpy(), a[["x", "y"]].to_numpy())
    boxes = pq.read_table(clip / "truth" / "boxes_cam.parquet").to_pandas()
    assert boxes.frame.min() >= 0 and boxes.frame.max() == 10
    ev = json.loads((clip / "truth" / "events.json").read_text())
    assert ev["clip"] == {"start_frame": 75, "frames": 11}
    with pytest.raises(VigilError, match="clip start"):
        generate(spec, tmp_path / "bad", seed=0, duration=3.0, start=3.0, render=False)
