"""Human tracks cut where they jump from one blob track to another
(:func:`pipeline.video.combine.split_identity_switches`)."""

from __future__ import annotations

from pipeline.video.combine import CombineConfig, split_identity_switches
from pipeline.video.trajectory import Trajectory

A = (100.0, 100.0, 40.0, 100.0)  # person a stands here
B = (200.0, 100.0, 40.0, 100.0)  # person b


def _blob(tid: int, box, frames, kind: str = "mobile") -> Trajectory:
    return Trajectory(tid, {f: box for f in frames}, kind)


def test_a_track_that_jumps_to_a_companion_is_cut_where_it_jumps() -> None:
    # a is there 0–199, b 50–199; the human track follows a until 99, then b
    blob = {1: _blob(1, A, range(200)), 2: _blob(2, B, range(50, 200))}
    h = Trajectory(7, {f: A if f < 100 else B for f in range(200)}, "human")
    out, cuts = split_identity_switches({7: h}, blob, CombineConfig())
    assert cuts == {7: [8]}
    assert out[7].frames == list(range(100)) and out[8].frames == list(range(100, 200))
    assert set(out[8].boxes.values()) == {B}


def test_no_cut_when_the_first_blob_ends_or_the_second_begins_at_the_change() -> None:
    cfg = CombineConfig()
    h = Trajectory(1, {f: A if f < 100 else B for f in range(200)}, "human")
    # a blob track broken in two (its first piece ends at the change) is not a switch
    ends = {1: _blob(1, A, range(100)), 2: _blob(2, B, range(50, 200))}
    assert split_identity_switches({1: h}, ends, cfg)[1] == {}
    # nor is a person the blob tracker gives a new id at the change
    begins = {1: _blob(1, A, range(200)), 2: _blob(2, B, range(100, 200))}
    assert split_identity_switches({1: h}, begins, cfg)[1] == {}


def test_short_excursions_and_the_off_switch_keep_the_track_whole() -> None:
    blob = {1: _blob(1, A, range(200)), 2: _blob(2, B, range(200))}
    # 10 frames on b (< switch_min_frames) and back: one track
    h = Trajectory(1, {f: B if 90 <= f < 100 else A for f in range(200)}, "human")
    assert split_identity_switches({1: h}, blob, CombineConfig())[1] == {}
    jump = Trajectory(1, {f: A if f < 100 else B for f in range(200)}, "human")
    assert split_identity_switches({1: jump}, blob, CombineConfig(switch_min_frames=0))[1] == {}
    # two jumps (a → b → a) give two cuts
    back = Trajectory(1, {f: B if 60 <= f < 120 else A for f in range(200)}, "human")
    out, cuts = split_identity_switches({1: back}, blob, CombineConfig())
    assert cuts == {1: [2, 3]} and out[3].frames[0] == 120


def test_no_cut_when_the_blob_tracker_swaps_or_follows_one_person_twice() -> None:
    cfg = CombineConfig()
    h = Trajectory(1, {f: A if f < 100 else B for f in range(200)}, "human")
    blob = {1: _blob(1, A, range(200)), 2: _blob(2, B, range(50, 200))}
    # a goes on only as a static ghost on a bag (the luggage classification took it)
    people = {1: _blob(1, A, range(100)), 9: _blob(9, A, range(100, 200), "luggage")}
    assert split_identity_switches({1: h}, blob, cfg, people=people)[1] == {}
    assert split_identity_switches({1: h}, blob, cfg, people=blob)[1] == {1: [2]}
    # a and b overlap by half before the change: legs and torso of one person
    torso = (100.0, 50.0, 40.0, 100.0)
    twice = {1: _blob(1, A, range(200)), 2: _blob(2, torso, range(50, 200))}
    h2 = Trajectory(1, {f: A if f < 100 else torso for f in range(200)}, "human")
    assert split_identity_switches({1: h2}, twice, cfg)[1] == {}


def test_a_person_sized_blob_joins_two_detections_of_one_person() -> None:
    from pipeline.video.combine import join_through_blobs

    cfg = CombineConfig()
    # the detector sees the person 0–49 and 150–199; their blob track goes on throughout
    blob = {3: _blob(3, A, range(200))}
    early = Trajectory(1, {f: A for f in range(50)}, "human")
    late = Trajectory(2, {f: A for f in range(150, 200)}, "human")
    out, joins = join_through_blobs({1: early, 2: late}, blob, cfg, person_blobs={3})
    assert joins == {1: [2]} and sorted(out) == [1]
    assert out[1].frames == [*range(50), *range(150, 200)]
    # not a person-sized blob (a bag carried by one, then by another): kept apart
    assert join_through_blobs({1: early, 2: late}, blob, cfg, person_blobs=set())[1] == {}
    # two tracks that coexist are two people
    both = Trajectory(2, {f: A for f in range(40, 200)}, "human")
    assert join_through_blobs({1: early, 2: both}, blob, cfg, person_blobs={3})[1] == {}
    off = CombineConfig(join_blobs=False)
    assert join_through_blobs({1: early, 2: late}, blob, off, person_blobs={3})[1] == {}


def test_no_cut_when_the_first_blob_stays_on_a_bag_beside_the_luggage_track() -> None:
    """The owner's blob (a: him and his bag) stays on the bag as he walks off, while a
    separate luggage track already holds the bag; the human track, on him, passes to b.
    a's frames after the change coincide with the bag's box (IoU 0.76), so a does not
    live on as a person: no cut. With the rule off (> 1) the track is cut."""
    bag = (100.0, 170.0, 42.0, 30.0)
    ghost = (98.0, 166.0, 46.0, 36.0)  # a's box on the bag, IoU 1260 / 1656 = 0.76
    h = Trajectory(1, {f: A if f < 100 else B for f in range(200)}, "human")
    blob = {
        1: Trajectory(1, {f: A if f < 100 else ghost for f in range(200)}, "mobile"),
        2: _blob(2, B, range(50, 200)),
    }
    people = {**blob, 9: _blob(9, bag, range(60, 200), "luggage")}
    assert split_identity_switches({1: h}, blob, CombineConfig(), people=people)[1] == {}
    off = CombineConfig(switch_bag_iou=1.5)
    assert split_identity_switches({1: h}, blob, off, people=people)[1] == {1: [2]}
