import pytest

from pipeline.video.combine import CombinedObject
from pipeline.video.mot_io import MotRow, read_mot, rows_from_frames, write_mot


def test_round_trip_and_format(tmp_path) -> None:
    rows = [
        MotRow(1, 2, (10.5, 20.25, 30.0, 60.125), 0.9),
        MotRow(0, 3, (1.0, 2.0, 3.0, 4.0)),
        MotRow(0, 1, (5.0, 6.0, 7.0, 8.0), 0.5),
    ]
    path = tmp_path / "run" / "tracks.txt"
    write_mot(path, rows)
    lines = path.read_text().splitlines()
    assert lines[0] == "1,1,5.000,6.000,7.000,8.000,0.5000,-1,-1,-1"  # frame is 1-based
    assert [ln.split(",")[:2] for ln in lines] == [["1", "1"], ["1", "3"], ["2", "2"]]
    back = read_mot(path)
    assert back == sorted(rows, key=lambda r: (r.frame, r.track_id))


def test_rows_from_combined_frames(tmp_path) -> None:
    frames = {4: [CombinedObject(1, "human", (1.0, 2.0, 3.0, 4.0))], 2: []}
    rows = rows_from_frames(frames)
    assert rows == [MotRow(4, 1, (1.0, 2.0, 3.0, 4.0), 1.0)]
    write_mot(tmp_path / "a.txt", rows, frame_offset=0)
    assert (tmp_path / "a.txt").read_text().startswith("4,1,")


def test_read_tolerates_six_columns_and_blank_lines(tmp_path) -> None:
    p = tmp_path / "gt.txt"
    p.write_text("3,7,1,2,3,4\n\n")
    assert read_mot(p) == [MotRow(2, 7, (1.0, 2.0, 3.0, 4.0), 1.0)]


def test_read_rejects_malformed_lines(tmp_path) -> None:
    p = tmp_path / "bad.txt"
    p.write_text("1,2,3\n")
    with pytest.raises(ValueError, match=":1:"):
        read_mot(p)
    p.write_text("1,x,3,4,5,6\n")
    with pytest.raises(ValueError, match=":1:"):
        read_mot(p)
