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
        render=True, workers=1,
    )  # fmt: skip
    return out


@pytest.fixture(scope="session")
def laser_clip(tmp_path_factory) -> Path:
    """20 s of the corridor (two lasers at 0.9 m, people walking both ways), no camera."""
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("corridor")
    out, _ = generate(spec, tmp_path_factory.mktemp("laser") / "corridor", seed=0, duration=20.0)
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
