import pytest

from pipeline.video.combine import CombineConfig, combine_trajectories, mean_iou
from pipeline.video.trajectory import Trajectory


def _traj(tid: int, frames, box_fn, kind: str = "") -> Trajectory:
    t = Trajectory(tid, kind=kind)
    for f in frames:
        t.add(f, box_fn(f))
    return t


def walker(f):
    return (10.0 + 2 * f, 20.0, 20.0, 50.0)


def test_mean_iou_closed_form() -> None:
    a = _traj(1, range(4), lambda f: (0, 0, 10, 10))
    b = _traj(2, range(2, 6), lambda f: (5, 0, 10, 10))
    assert mean_iou(a, b) == (pytest.approx(1 / 3), 2)
    assert mean_iou(a, _traj(3, range(10, 12), lambda f: (0, 0, 1, 1))) == (0.0, 0)


def test_human_supersedes_overlapping_blob_and_blob_fills_the_gaps() -> None:
    # The detector sees the person on frames 10–29 only; the blob tracker on 0–39.
    human = {7: _traj(7, range(10, 30), lambda f: (11.0 + 2 * f, 21.0, 19.0, 49.0), "human")}
    blob = {3: _traj(3, range(40), walker, "mobile")}
    out = combine_trajectories(human, blob)
    assert out.superseded == {3: 7}
    assert out.sources == {1: ("human", 7)}
    assert sorted(out.frames) == list(range(40))
    for f, objs in out.frames.items():
        (obj,) = objs
        assert obj.track_id == 1 and obj.kind == "human"
        assert obj.box == (walker(f) if f < 10 or f >= 30 else human[7].boxes[f])


def test_without_gap_filling_only_human_frames_remain() -> None:
    human = {7: _traj(7, range(10, 30), walker, "human")}
    blob = {3: _traj(3, range(40), walker, "mobile")}
    out = combine_trajectories(human, blob, CombineConfig(fill_gaps=False))
    assert sorted(out.frames) == list(range(10, 30))


def test_luggage_and_missed_people_come_from_the_blob_tracker() -> None:
    human = {1: _traj(1, range(20), walker, "human")}
    blob = {
        1: _traj(1, range(20), walker, "mobile"),  # the same person → superseded
        2: _traj(2, range(5, 20), lambda f: (100.0, 60.0, 12.0, 10.0), "luggage"),
        3: _traj(3, range(20), lambda f: (130.0 - f, 10.0, 15.0, 40.0), "mobile"),  # missed
    }
    out = combine_trajectories(human, blob)
    assert out.superseded == {1: 1}
    assert out.sources == {1: ("human", 1), 2: ("blob", 3), 3: ("blob", 2)}
    kinds = {o.track_id: o.kind for o in out.frames[10]}
    assert kinds == {1: "human", 2: "human", 3: "luggage"}
    assert [o.track_id for o in out.frames[0]] == [1, 2]


def test_merged_group_blob_is_explained_by_two_humans() -> None:
    """A blob covering two people (low IoU with each) is dropped where both are tracked."""
    h1 = _traj(1, range(20), lambda f: (10.0, 20.0, 20.0, 50.0), "human")
    h2 = _traj(2, range(20), lambda f: (32.0, 20.0, 20.0, 50.0), "human")
    group = _traj(5, range(25), lambda f: (10.0, 20.0, 42.0, 50.0), "mobile")
    out = combine_trajectories({1: h1, 2: h2}, {5: group})
    assert out.superseded == {}
    assert [o.track_id for o in out.frames[10]] == [1, 2]
    # After the human tracks end, the blob is all there is.
    assert [(o.kind, o.box) for o in out.frames[22]] == [("human", (10.0, 20.0, 42.0, 50.0))]


def test_luggage_next_to_a_person_is_not_suppressed() -> None:
    person = _traj(1, range(20), lambda f: (10.0, 20.0, 20.0, 50.0), "human")
    bag = _traj(4, range(20), lambda f: (15.0, 55.0, 10.0, 12.0), "luggage")  # inside the box
    out = combine_trajectories({1: person}, {4: bag})
    assert sorted(o.kind for o in out.frames[5]) == ["human", "luggage"]


def test_short_blob_only_tracks_are_dropped() -> None:
    blob = {1: _traj(1, range(4), walker, "mobile"), 2: _traj(2, range(6), walker, "mobile")}
    out = combine_trajectories({}, blob, CombineConfig(min_blob_frames=5))
    assert list(out.sources.values()) == [("blob", 2)]


def test_short_overlap_does_not_supersede() -> None:
    human = {1: _traj(1, range(3), walker, "human")}
    blob = {2: _traj(2, range(40), walker, "mobile")}
    out = combine_trajectories(human, blob, CombineConfig(min_common_frames=5))
    assert out.superseded == {}
    trajs = out.trajectories()
    assert sorted(len(t) for t in trajs.values()) == [3, 37]  # blob hidden where human is


def test_a_blob_of_one_persons_legs_is_superseded_as_a_part() -> None:
    """A legs blob (lower 40 % of the person's box, IoU 0.4 < 0.5) seen before the
    detector confirmed the person: one identity, the legs' extra frames first."""
    from pipeline.video.combine import mean_inside

    def person(f):
        return (10.0 + 2 * f, 20.0, 20.0, 50.0)

    def legs(f):
        return (12.0 + 2 * f, 50.0, 16.0, 20.0)  # inside the person's box

    human = {5: _traj(5, range(10, 40), person, "human")}
    blob = {2: _traj(2, range(0, 40), legs, "mobile")}
    assert mean_iou(human[5], blob[2])[0] == pytest.approx(320 / 1000)
    assert mean_inside(blob[2], human[5]) == (1.0, 30)
    out = combine_trajectories(human, blob)
    assert out.superseded == {2: 5} and out.sources == {1: ("human", 5)}
    assert sorted(out.frames) == list(range(40))
    assert out.frames[3] == [(1, "human", legs(3))] and out.frames[20][0].box == person(20)
    off = combine_trajectories(human, blob, CombineConfig(part_fraction=1.1))
    assert off.superseded == {} and len(off.sources) == 2  # the legs stay a second track
    # luggage is never a part of its owner
    bag = {2: _traj(2, range(0, 40), legs, "luggage")}
    assert combine_trajectories(human, bag).superseded == {}
