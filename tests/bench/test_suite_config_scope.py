"""A suite pipeline's config is checked against the pipelines of the scenarios it runs on
(a video-only override restricted to camera scenes is valid beside a laser scene)."""

from __future__ import annotations

import pytest

from bench.suite import load_suite
from contracts.errors import VigilError

SUITE = """name: scope
scenarios: [pets-s1, {name: lab-pingpong, duration: 60}]
seeds: [0]
cameras: [cam3]
pipelines:
  - {name: vigil}
  - name: no-plausibility
    %s
    config: {plausibility: {enabled: false}}
"""


def test_a_video_override_restricted_to_camera_scenes_loads(tmp_path) -> None:
    p = tmp_path / "s.yaml"
    p.write_text(SUITE % "scenarios: [pets-s1]")
    suite, _ = load_suite(str(p))
    assert [pl.name for pl in suite.pipelines] == ["vigil", "no-plausibility"]


def test_the_same_override_on_a_laser_scene_is_refused(tmp_path) -> None:
    p = tmp_path / "s.yaml"
    p.write_text(SUITE % "")
    with pytest.raises(VigilError, match="unknown field of LaserPipelineConfig") as info:
        load_suite(str(p))
    assert info.value.field == "pipelines[1].config.plausibility"
