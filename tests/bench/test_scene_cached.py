"""Scene events re-run on a cell's cached tracks, scored against its truth (tiny cell)."""

from __future__ import annotations

import json

import numpy as np

from bench.scene_cached import cell_scores, main
from pipeline.video.run import write_ground_tracks

from ..pipeline.events.conftest import build_tracks


def _cell(tmp_path, truth_frame: int):
    cell = tmp_path / "pets-x-seed3"
    (cell / "run-a").mkdir(parents=True)
    (cell / "dataset" / "truth").mkdir(parents=True)
    f = np.arange(0, 1525)  # one person present 61 s: loitering at frame 1500
    xy = np.zeros((f.size, 2))
    path = cell / "run-a" / "tracks_ground.parquet"
    write_ground_tracks(build_tracks({1: ("human", f, xy)}), path)
    truth = {"event_types": ["warning", "alarm", "loitering"],
             "events": [{"type": "loitering", "frame": truth_frame, "person_id": 7}]}  # fmt: skip
    (cell / "dataset" / "truth" / "events.json").write_text(json.dumps(truth))
    return cell


def test_loitering_on_cached_tracks_scored_against_the_truth(tmp_path, capsys) -> None:
    cell = _cell(tmp_path, truth_frame=1490)
    sc = cell_scores(cell)
    assert sc is not None and sc["loitering"]["missed"] == 0 and sc["loitering"]["false"] == 0
    assert [m["error_frames"] for m in sc["loitering"]["matched"]] == [10]
    assert cell_scores(tmp_path / "nothing") is None
    assert main([str(cell)]) == 0
    assert "| pets-x | loitering | 1 | 0 | 0 | 10 | 10 | 1/1 |" in capsys.readouterr().out
