"""Luggage classification, co-located luggage merging and the plausibility filter."""

from __future__ import annotations

import numpy as np

from pipeline.video.combine import CombinedObject, CombinedTracks
from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.plausibility import (
    LuggageConfig,
    PlausibilityConfig,
    StitchConfig,
    classify_luggage,
    filter_implausible,
    join_hole_fragments,
    merge_colocated_luggage,
    merge_duplicates,
    stitch_tracks,
)
from pipeline.video.trajectory import Trajectory


def _mapper() -> GroundPlaneMapper:
    """Camera at (1, −8, 4) m looking at (0, 2, 0), no distortion."""
    c = np.array([1.0, -8.0, 4.0])
    z = np.array([0.0, 2.0, 0.0]) - c
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    r = np.stack([x, np.cross(z, x), z])
    return GroundPlaneMapper(
        {"K": [[800, 0, 360], [0, 800, 288], [0, 0, 1]], "R": r.tolist(), "t": (-r @ c).tolist()}
    )


def _box(mapper: GroundPlaneMapper, x: float, y: float, height_m: float, width_px: float):
    """Image box (x, y, w, h) px whose bottom-centre is the image of ground point (x, y) and
    whose top is the image of the point ``height_m`` above it."""
    foot, head = mapper.world_to_image(np.array([[x, y, 0.0], [x, y, height_m]]))
    h = float(foot[1] - head[1])
    return (float(foot[0] - width_px / 2), float(head[1]), float(width_px), h)


def test_merge_colocated_luggage_joins_the_same_place_only() -> None:
    bag = (100.0, 200.0, 20.0, 30.0)
    moved = (101.0, 201.0, 20.0, 30.0)  # IoU ≈ 0.87 with ``bag``
    elsewhere = (300.0, 200.0, 20.0, 30.0)
    trajs = {
        4: Trajectory(4, {f: bag for f in range(10, 20)}, "luggage"),
        7: Trajectory(7, {f: moved for f in range(15, 40)}, "luggage"),
        9: Trajectory(9, {f: elsewhere for f in range(0, 5)}, "luggage"),
        2: Trajectory(2, {f: bag for f in range(0, 5)}, "mobile"),
    }
    out = merge_colocated_luggage(trajs, 0.5)
    assert sorted(out) == [2, 4, 9]
    assert out[4].frames == list(range(10, 40))
    assert out[4].boxes[15] == bag and out[4].boxes[30] == moved  # smaller id wins overlaps
    assert out[9].frames == list(range(5)) and out[2].kind == "mobile"
    assert sorted(merge_colocated_luggage(trajs, 0.0)) == [2, 4, 7, 9]


def test_classify_luggage_gives_one_track_for_a_bag_whose_track_was_recreated() -> None:
    m = _mapper()
    bag = _box(m, 0.0, 2.0, 0.5, 20.0)
    walker = [_box(m, -3.0 + 0.05 * f, 2.0, 1.75, 30.0) for f in range(60)]
    trajs = {
        1: Trajectory(1, {f: bag for f in range(0, 50)}),
        2: Trajectory(2, {f: bag for f in range(60, 120)}),  # lost and re-created
        3: Trajectory(3, dict(enumerate(walker))),
    }
    off = {"backtrack_contain": 0.0, "forward_contain": 0.0}
    out = classify_luggage(trajs, m, LuggageConfig(**off))
    luggage = [t for t in out.values() if t.kind == "luggage"]
    assert len(luggage) == 1
    assert luggage[0].frames == list(range(50)) + list(range(60, 120))
    assert out[3].kind == "mobile"
    split = classify_luggage(trajs, m, LuggageConfig(**off, merge_iou=0.0))
    assert sum(t.kind == "luggage" for t in split.values()) == 2
    # with the forward extension the frames the walker's blob hid the bag are the bag's
    filled = classify_luggage(trajs, m, LuggageConfig(backtrack_contain=0.0))
    (bag_track,) = [t for t in filled.values() if t.kind == "luggage"]
    assert bag_track.frames[0] == 0 and bag_track.frames[-1] == 119
    assert set(range(50)) <= set(bag_track.frames)


def test_luggage_lasts_until_the_blob_holding_it_leaves() -> None:
    """A picker's blob swallows the bag's at frame 50 (the bag's own stretch ends), stands
    on it until frame 79, then walks off with it: the luggage track ends at frame 79."""
    m = _mapper()
    bag = _box(m, 0.0, 2.0, 0.5, 20.0)
    stand = _box(m, 0.0, 2.0, 1.75, 45.0)
    walk = [_box(m, 0.5 * k, 2.0 + 0.5 * k, 1.75, 45.0) for k in range(1, 40)]
    trajs = {
        1: Trajectory(1, {f: bag for f in range(0, 50)}),
        2: Trajectory(2, {**{f: stand for f in range(50, 80)},
                          **{80 + k: b for k, b in enumerate(walk)}}),
    }  # fmt: skip
    out = classify_luggage(trajs, m, LuggageConfig(backtrack_contain=0.0))
    lug = [t for t in out.values() if t.kind == "luggage"]
    assert len(lug) == 1 and lug[0].frames == list(range(80))
    short = classify_luggage(trajs, m, LuggageConfig(backtrack_contain=0.0, forward_contain=0.0))
    assert [t.frames for t in short.values() if t.kind == "luggage"] == [list(range(50))]


def _combined(objs: dict[int, list[CombinedObject]], sources: dict[int, tuple[str, int]]):
    return CombinedTracks(frames=objs, sources=sources)


def test_blob_person_on_a_bag_is_dropped_but_a_detected_one_is_kept() -> None:
    m = _mapper()
    bag = _box(m, 0.0, 2.0, 0.5, 20.0)
    on_bag = _box(m, 0.1, 2.05, 1.2, 30.0)  # ground point 0.11 m from the bag's
    beside = _box(m, 1.0, 2.0, 1.75, 30.0)  # 1 m away
    frames = {
        f: [
            CombinedObject(1, "luggage", bag),
            CombinedObject(2, "human", on_bag),
            CombinedObject(3, "human", on_bag),
            CombinedObject(4, "human", beside),
        ]
        for f in range(12)
    }
    sources = {1: ("blob", 1), 2: ("blob", 2), 3: ("human", 1), 4: ("blob", 3)}
    cfg = PlausibilityConfig(min_height_ratio=0.3, duplicate_iou=1.1, contain_fraction=1.1)
    out, stats = filter_implausible(_combined(frames, sources), m, cfg)
    assert {o.track_id for o in out.frames[0]} == {1, 3, 4}
    assert stats["on_luggage"] == 12 and stats["tracks_removed"] == 1
    off = PlausibilityConfig(
        min_height_ratio=0.3, duplicate_iou=1.1, contain_fraction=1.1, on_luggage_m=0.0
    )
    out, stats = filter_implausible(_combined(frames, sources), m, off)
    assert {o.track_id for o in out.frames[0]} == {1, 2, 3, 4} and stats["on_luggage"] == 0


def test_person_height_test_uses_the_camera_model() -> None:
    m = _mapper()
    frames = {
        f: [
            CombinedObject(1, "human", _box(m, 0.0, 2.0, 1.75, 30.0)),  # a standing person
            CombinedObject(2, "human", _box(m, 2.0, 2.0, 0.6, 30.0)),  # a fragment
            CombinedObject(3, "human", _box(m, -2.0, 2.0, 3.0, 30.0)),  # a ghost
        ]
        for f in range(12)
    }
    sources = {k: ("blob", k) for k in (1, 2, 3)}
    out, stats = filter_implausible(_combined(frames, sources), m, PlausibilityConfig())
    assert {o.track_id for o in out.frames[0]} == {1}
    assert stats["too_small"] == 12 and stats["too_large"] == 12


def test_luggage_floating_inside_a_person_is_dropped_but_a_bag_at_the_feet_is_kept() -> None:
    m = _mapper()
    person = _box(m, 0.0, 2.0, 1.75, 40.0)
    x, y, w, h = person
    torso = (x + 5.0, y + 0.1 * h, w - 10.0, 0.45 * h)  # bottom 0.45 h above the feet
    at_feet = (x + 5.0, y + 0.7 * h, w - 10.0, 0.3 * h)  # bottom on the person's bottom
    frames = {
        f: [
            CombinedObject(1, "human", person),
            CombinedObject(2, "luggage", torso),
            CombinedObject(3, "luggage", at_feet),
        ]
        for f in range(12)
    }
    sources = {1: ("human", 1), 2: ("blob", 2), 3: ("blob", 3)}
    out, stats = filter_implausible(_combined(frames, sources), m, PlausibilityConfig())
    assert {o.track_id for o in out.frames[0]} == {1, 3}
    assert stats["floating_luggage"] == 12


def test_duplicate_tracks_of_one_person_get_one_identity() -> None:
    m = _mapper()
    a = {f: _box(m, -2.0 + 0.04 * f, 2.0, 1.75, 30.0) for f in range(0, 60)}
    b = {f: _box(m, -2.0 + 0.04 * f + 0.05, 2.0, 1.75, 30.0) for f in range(20, 90)}
    far = {f: _box(m, -2.0 + 0.04 * f, 3.0, 1.75, 30.0) for f in range(20, 90)}  # 1 m away
    frames: dict[int, list[CombinedObject]] = {}
    for tid, boxes in ((1, a), (2, b), (3, far)):
        for f, bx in boxes.items():
            frames.setdefault(f, []).append(CombinedObject(tid, "human", bx))
    sources = {1: ("blob", 1), 2: ("human", 1), 3: ("human", 2)}
    out, mapping = merge_duplicates(_combined(frames, sources), m, StitchConfig())
    assert mapping == {2: 1}
    traj = out.trajectories()
    assert sorted(traj) == [1, 3] and traj[1].frames == list(range(90))
    assert traj[1].boxes[30] == b[30]  # the human-tracker box wins a common frame
    assert traj[1].boxes[10] == a[10]
    _, none = merge_duplicates(_combined(frames, sources), m, StitchConfig(duplicate_iou=1.1))
    assert none == {}


def test_stitching_extrapolates_a_walker_across_an_occlusion() -> None:
    m = _mapper()
    v = 0.06  # m/frame (1.5 m/s)
    a = {f: _box(m, -3.0 + v * f, 2.0, 1.75, 30.0) for f in range(0, 40)}
    b = {f: _box(m, -3.0 + v * f, 2.0, 1.75, 30.0) for f in range(60, 100)}  # 20-frame gap
    frames: dict[int, list[CombinedObject]] = {}
    for tid, boxes in ((1, a), (2, b)):
        for f, bx in boxes.items():
            frames.setdefault(f, []).append(CombinedObject(tid, "human", bx))
    sources = {1: ("human", 1), 2: ("human", 2)}
    # the ends are 1.26 m apart (> 0.75 m) but meet when each is moved over half the gap
    _, joined = stitch_tracks(_combined(frames, sources), m, StitchConfig())
    assert joined == {2: 1}
    _, apart = stitch_tracks(_combined(frames, sources), m, StitchConfig(velocity_frames=0))
    assert apart == {}


def test_cut_tail_drops_the_undetected_end_of_a_human_track() -> None:
    from pipeline.video.run import cut_tail

    traj = Trajectory(1, {f: (0.0, 0.0, 10.0, 20.0) for f in range(100)}, "human")
    assert cut_tail(traj, 40, 50).frames == list(range(91))
    assert cut_tail(traj, None, 50).frames == list(range(100))
    assert cut_tail(traj, 99, 0).frames == list(range(100))


def test_a_fragment_in_a_hole_of_a_track_takes_its_identity() -> None:
    """Track 1 walks (0.02 m/frame) on frames 0–99 but has no box on 30–69, where track 2
    (a second human track on the same person) has it, sharing 5 frames at each end;
    track 3, another person 1 m beside, coexists with track 1 and keeps its id."""
    m = _mapper()

    def at(f: int, y: float = 2.0):
        return _box(m, -1.0 + 0.02 * f, y, 1.75, 30.0)

    frames: dict[int, list[CombinedObject]] = {}
    spans = {1: [*range(0, 30), *range(70, 100)], 2: range(25, 75), 3: range(40, 90)}
    for tid, fr in spans.items():
        for f in fr:
            frames.setdefault(f, []).append(
                CombinedObject(tid, "human", at(f, 3.0 if tid == 3 else 2.0))
            )
    sources = {k: ("human", k) for k in spans}
    out, mapping = join_hole_fragments(_combined(frames, sources), m, StitchConfig())
    assert mapping == {2: 1} and set(out.sources) == {1, 3}
    tr = out.trajectories()
    assert sorted(tr[1].boxes) == list(range(100)) and tr[1].boxes[27] == at(27)
    # a second person who coexists with track 1 over the whole span is not a fragment
    frames_b = {f: [*objs, CombinedObject(4, "human", at(f, 2.5))] for f, objs in frames.items()
                if 10 <= f <= 90}  # fmt: skip
    frames_b.update({f: objs for f, objs in frames.items() if not 10 <= f <= 90})
    _, mapping_b = join_hole_fragments(_combined(frames_b, {**sources, 4: ("human", 4)}), m,
                                       StitchConfig())  # fmt: skip
    assert 4 not in mapping_b
    # far from the hole's edges (2 m) it is someone else
    far = {f: [o._replace(box=at(f, 4.0)) if o.track_id == 2 else o for o in objs]
           for f, objs in frames.items()}  # fmt: skip
    assert join_hole_fragments(_combined(far, sources), m, StitchConfig())[1] == {}


def test_a_fragment_alternating_with_a_track_inside_its_span_takes_its_identity() -> None:
    """The per-frame duplicate rule let two tracks of one walker alternate: 1 on 0–29,
    45–54, 70–99; 2 on 25–44 and 55–74 (5 shared frames at each switch)."""
    m = _mapper()
    spans = {1: [*range(0, 30), *range(45, 55), *range(70, 100)],
             2: [*range(25, 45), *range(55, 75)]}  # fmt: skip
    frames: dict[int, list[CombinedObject]] = {}
    for tid, fr in spans.items():
        for f in fr:
            box = _box(m, -1.0 + 0.02 * f, 2.0, 1.75, 30.0)
            frames.setdefault(f, []).append(CombinedObject(tid, "human", box))
    out, mapping = join_hole_fragments(_combined(frames, {1: ("human", 1), 2: ("human", 2)}),
                                       m, StitchConfig())  # fmt: skip
    assert mapping == {2: 1} and sorted(out.trajectories()[1].boxes) == list(range(100))


def test_growth_is_measured_per_scale_so_a_near_person_does_not_grow() -> None:
    m = _mapper()
    # a person walking from far away (y = 8 m) to near the camera (y = −3 m): near the
    # camera their box is many times the track's median area, but not per H_exp²
    frames = {
        f: [CombinedObject(1, "human", _box(m, 0.0, 8.0 - 0.1 * f, 1.75, 0.0))] for f in range(110)
    }
    for f, objs in frames.items():  # a width of a quarter of the height (+ a bag early on)
        x, y, _, h = objs[0].box
        w = h * (0.5 if f >= 100 else 0.25)
        frames[f] = [CombinedObject(1, "human", (x - w / 2, y, w, h))]
    tracks = CombinedTracks(frames=frames, sources={1: ("human", 1)})
    kept, stats = filter_implausible(tracks, m, PlausibilityConfig())
    assert stats["grown"] == 0 and len(kept.trajectories()[1].frames) == 110
    _, stats = filter_implausible(tracks, m, PlausibilityConfig(growth_per_scale=False))
    assert stats["grown"] >= 10
    # a box only 3 × as wide is not a runaway (a suitcase pulled beside); one twice as
    # wide and tall (4 × the area at its own scale) is dropped
    x, y, w, h = frames[50][0].box
    frames[50] = [CombinedObject(1, "human", (x - w, y, 3 * w, h))]
    _, stats = filter_implausible(
        CombinedTracks(frames=frames, sources={1: ("human", 1)}), m, PlausibilityConfig()
    )
    assert stats["grown"] == 0
    frames[50] = [CombinedObject(1, "human", (x - w / 2, y - h, 2 * w, 2 * h))]
    _, stats = filter_implausible(
        CombinedTracks(frames=frames, sources={1: ("human", 1)}), m, PlausibilityConfig()
    )
    assert stats["grown"] == 1


def test_a_blob_of_a_person_and_the_bag_beside_him_is_cut_at_the_bag() -> None:
    """The owner's blob still holds his bag as he steps from it to a seat: the box is cut
    at the bag's edge, so its ground point is his, not half-way to the bag."""
    m = _mapper()
    bag = _box(m, 0.6, 2.0, 0.5, 24.0)
    person = _box(m, 0.0, 2.0, 1.75, 30.0)
    x0, x1 = person[0], bag[0] + bag[2]
    merged = (x0, person[1], x1 - x0, bag[1] + bag[3] - person[1])
    lone = _box(m, 0.6, 2.0, 0.55, 28.0)  # a blob on the bag only: nothing beside it
    frames = {
        f: [
            CombinedObject(1, "luggage", bag),
            CombinedObject(2, "human", merged),
            CombinedObject(3, "human", lone),
        ]
        for f in range(12)
    }
    sources = {1: ("blob", 1), 2: ("blob", 2), 3: ("blob", 3)}
    cfg = PlausibilityConfig(min_height_ratio=0.2, duplicate_iou=1.1, trim_luggage_width=0.2)
    out, stats = filter_implausible(_combined(frames, sources), m, cfg)
    (cut,) = [o.box for o in out.frames[0] if o.track_id == 2]
    assert np.isclose(cut[0], x0) and np.isclose(cut[0] + cut[2], bag[0])
    assert 3 not in {o.track_id for o in out.frames[0]}  # still dropped as on the bag
    assert stats["trimmed_luggage"] == 12
    g = m.boxes_to_ground([cut, merged])
    assert abs(g[0, 0]) < abs(g[1, 0])  # nearer the person's x = 0 than the merged box
    off = PlausibilityConfig(min_height_ratio=0.2, duplicate_iou=1.1, trim_luggage_width=0.0)
    out, stats = filter_implausible(_combined(frames, sources), m, off)
    assert [o.box for o in out.frames[0] if o.track_id == 2] == [merged]
    assert stats["trimmed_luggage"] == 0


def test_a_human_box_that_is_the_bag_is_dropped_even_where_the_bag_box_is_missing() -> None:
    """A human track's last frames filled from the blob its person left on the bag: where
    the combination kept that box instead of the bag's, the bag's median box still stands
    there, and the box coinciding with it (IoU ≥ bag_iou) is no person."""
    m = _mapper()
    bag = _box(m, 0.6, 2.0, 0.5, 24.0)
    person = _box(m, -1.0, 2.0, 1.75, 30.0)
    on_bag = (bag[0] - 2.0, bag[1] - 6.0, bag[2] + 4.0, bag[3] + 6.0)  # IoU ≈ 0.7
    frames = {f: [CombinedObject(1, "luggage", bag), CombinedObject(2, "human", person)]
              for f in range(20)}  # fmt: skip
    for f in range(20, 24):  # the bag's box dropped for the coinciding human box
        frames[f] = [CombinedObject(2, "human", on_bag)]
    frames[24] = [CombinedObject(1, "luggage", bag)]
    sources = {1: ("blob", 1), 2: ("human", 1)}
    cfg = PlausibilityConfig(min_height_ratio=0.2, duplicate_iou=1.1)
    out, stats = filter_implausible(_combined(frames, sources), m, cfg)
    assert all(f not in out.frames for f in range(20, 24)) and stats["on_luggage"] == 4
    off = PlausibilityConfig(min_height_ratio=0.2, duplicate_iou=1.1, bag_iou=1.1)
    out, _ = filter_implausible(_combined(frames, sources), m, off)
    assert [o.box for o in out.frames[21]] == [on_bag]
