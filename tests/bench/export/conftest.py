"""Datasets shared by the export tests (each generated once per session)."""

from __future__ import annotations

from pathlib import Path

import pytest

#: seconds of pets-s1 rendered for the export tests (person 1 enters at 1.8 s)
PETS_CLIP_S = 6.0


@pytest.fixture(scope="session")
def pets_clip(tmp_path_factory) -> Path:
    """The first 6 s of pets-s1 seed 0, rendered (151 frames, 720×576): person 1 walks in
    behind the kiosk (visible fraction from 0 to > 0.2), a background walker passes."""
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("pets-s1")
    out, _ = generate(
        spec, tmp_path_factory.mktemp("pets") / "pets-s1", seed=0, duration=PETS_CLIP_S,
        render=True, workers=1, cameras=["cam3"],
    )  # fmt: skip
    return out


#: a 10 × 10 m room, a waist-height laser that sees +inf (range_max 4 m < the walls),
#: −inf (range_min 0.8 m, a person standing 0.6 m in front) and NaN (5 % dropouts),
#: and a leg-level laser; one person stands, one walks across
LASER_ROOM = {
    "name": "laser-room",
    "description": "REP-117 readings of every kind, two scan heights",
    "duration": 5.0,
    "tick_hz": 20,
    "environment": {"name": "room", "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5}},
    "sensors": {
        "laser_caster": "analytic",
        "lasers": [
            {"name": "waist", "position": [0.0, 0.0], "height": 0.9, "range_min": 0.8,
             "range_max": 4.0, "dropout_prob": 0.05},
            {"name": "legs", "position": [-4.9, 0.0], "height": 0.3, "yaw_deg": 0},
        ],
    },
    "actors": [
        {"id": 7, "timeline": [{"enter": {"point": [0.6, 0.0]}},
                               {"stand": {"duration": 10.0, "face": [0.0, 0.0]}}]},
        {"id": 8, "timeline": [{"enter": {"point": [-3.0, -3.0]}}, {"walk": {"to": [[3.0, 3.0]]}}]},
    ],
}  # fmt: skip


@pytest.fixture(scope="session")
def laser_clip(tmp_path_factory) -> Path:
    """5 s of :data:`LASER_ROOM` (51 scans per laser), no camera."""
    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    out, _ = generate(spec_from_dict(LASER_ROOM), tmp_path_factory.mktemp("laser") / "room")
    return out


@pytest.fixture(scope="session")
def run_trackeval():
    """The function below, as a fixture (conftest modules are not importable)."""
    return _trackeval_pedestrian


def _trackeval_pedestrian(gt: Path, trackers: Path, name: str) -> dict:
    """TrackEval's MotChallenge2DBox on an unmodified mot export ``gt`` and the tracker
    ``trackers/<name>/data/<SEQ>.txt``: the COMBINED_SEQ pedestrian results
    (``HOTA``, ``CLEAR``, ``Identity`` dicts)."""
    import trackeval

    ev = trackeval.Evaluator({
        "USE_PARALLEL": False, "PRINT_RESULTS": False, "PRINT_CONFIG": False,
        "OUTPUT_SUMMARY": False, "OUTPUT_DETAILED": False, "PLOT_CURVES": False,
        "TIME_PROGRESS": False, "DISPLAY_LESS_PROGRESS": True, "BREAK_ON_ERROR": True,
    })  # fmt: skip
    ds = trackeval.datasets.MotChallenge2DBox({
        "GT_FOLDER": str(gt), "TRACKERS_FOLDER": str(trackers), "TRACKERS_TO_EVAL": [name],
        "SKIP_SPLIT_FOL": True, "BENCHMARK": "VIGIL", "SPLIT_TO_EVAL": "all",
        "PRINT_CONFIG": False,
    })  # fmt: skip
    metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR(), trackeval.metrics.Identity()]
    res, msg = ev.evaluate([ds], metrics)
    assert msg["MotChallenge2DBox"][name] == "Success", msg
    return res["MotChallenge2DBox"][name]["COMBINED_SEQ"]["pedestrian"]
