"""Result-file readers on tiny files: what is accepted and how it is read."""

from __future__ import annotations

import numpy as np
import pytest

from bench.result_files import (
    MOT_LUGGAGE_CLASS,
    read_events,
    read_ground_csv,
    read_laser_tracks,
    read_mot_results,
)
from contracts.errors import VigilError


def test_mot_six_columns_bom_blank_lines_and_classes(tmp_path):
    f = tmp_path / "t.txt"
    f.write_text("\ufeff1,3,10,20,5,8\n\n2.0,3,11,20,5,8\n")
    r = read_mot_results(f, 2)
    assert r.rows.frame.tolist() == [0, 1] and r.rows.id.tolist() == [3, 3]
    assert r.conf.tolist() == [1.0, 1.0] and r.cls.tolist() == [1, 1]
    np.testing.assert_array_equal(r.rows.box[1], [11, 20, 5, 8])
    f.write_text(f"1,3,10,20,5,8,0.5,-1,-1,-1\n1,4,1,2,3,4,0.9,{MOT_LUGGAGE_CLASS},-1,-1\n")
    r = read_mot_results(f, None)
    assert r.of_class(1).id.tolist() == [3] and r.of_class(MOT_LUGGAGE_CLASS).id.tolist() == [4]
    with pytest.raises(VigilError, match="outside the dataset"):
        read_mot_results(f, 0)


def test_ground_laser_and_events_read(tmp_path):
    g = tmp_path / "g.csv"
    g.write_text("t,frame,id,class,x,y\n0.04,1,7,luggage,1.5,-2\n")
    r = read_ground_csv(g, 5)
    assert (r.key.tolist(), r.id.tolist(), r.x.tolist(), r.cls.tolist()) == (
        [1],
        [7],
        [1.5],
        ["luggage"],
    )
    g.write_text("frame,id,x,y,class\n0,1,0,0,bicycle\n0,2,1,0,Cyclist\n1,3,0,1,pram\n")
    assert read_ground_csv(g, 5).cls.tolist() == ["bicycle", "bicycle", "pushchair"]
    g.write_text("frame,id,x,y,class\n0,1,0,0,dog\n")
    with pytest.raises(VigilError, match=r"line 2.*'dog' must be one of person, luggage"):
        read_ground_csv(g, 5)
    lt = tmp_path / "l.csv"
    lt.write_text("t,id,x,y\n0.1,2,0,1\n")
    assert read_laser_tracks(lt, (0.0, 1.0)).key.tolist() == [0.1]
    e = tmp_path / "e.json"
    e.write_text('{"events": [{"type": "alarm", "frame": 4.0, "luggage_id": 3}]}')
    doc = read_events(e, 5)
    assert doc["events"] == [{"type": "alarm", "frame": 4, "luggage_id": 3}]
    e.write_text('{"events": [{"type": "alarm", "frame": true}]}')
    with pytest.raises(VigilError, match=r"events\[0\]\.frame: True is not an integer"):
        read_events(e, 5)


def test_external_scene_events_need_no_luggage_id(tmp_path) -> None:
    e = tmp_path / "e.json"
    e.write_text('{"events": [{"type": "loitering", "frame": 4, "xy": [1.0, 2.0]}]}')
    assert read_events(e, 5)["events"] == [{"type": "loitering", "frame": 4, "xy": [1.0, 2.0]}]
    e.write_text('{"events": [{"type": "theft", "frame": 4, "xy": [1.0]}]}')
    with pytest.raises(VigilError, match=r"events\[0\]\.xy"):
        read_events(e, 5)
    e.write_text('{"events": [{"type": "dance", "frame": 4}]}')
    with pytest.raises(VigilError, match=r"events\[0\]\.type"):
        read_events(e, 5)
