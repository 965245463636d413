import numpy as np
import pytest

from pipeline.video.blob_tracker import BlobTracker, BlobTrackerConfig, association_matrix
from pipeline.video.synthetic import MovingRect

RED = (40, 40, 220)
BLUE = (220, 60, 30)
GREEN = (40, 200, 40)


def _centre(box) -> np.ndarray:
    x, y, w, h = box
    return np.array([x + w / 2, y + h / 2])


def _run(tracker: BlobTracker, frames_blobs) -> list[list]:
    return [tracker.update(b) for b in frames_blobs]


def test_association_matrix_is_eq1() -> None:
    blobs = [(0, 0, 10, 10), (50, 50, 10, 40)]
    objs = [(2, 2, 10, 10), (55, 50, 100, 100), (200, 200, 5, 5)]
    m = association_matrix(blobs, objs, tau=0.3)
    np.testing.assert_array_equal(m, [[True, False, False], [False, True, False]])


def test_one_to_one_keeps_identities(scene_blobs) -> None:
    rects = [
        MovingRect((10, 20, 16, 30), (2, 0), RED),
        MovingRect((120, 60, 20, 24), (-2, 0.5), BLUE),
    ]
    out = _run(BlobTracker(), scene_blobs(rects, 30))
    final = {t.track_id: t for t in out[-1]}
    assert sorted(final) == [1, 2]
    for tid, rect in zip([1, 2], rects, strict=True):
        np.testing.assert_allclose(_centre(final[tid].box), _centre(rect.box_at(29)), atol=1.0)
        assert final[tid].event == "one-to-one"
    # Every confirmed frame reported the same two ids; velocity was learned.
    assert all({t.track_id for t in o} == {1, 2} for o in out[3:])
    np.testing.assert_allclose(final[1].velocity, (2, 0), atol=0.2)


def test_tracks_are_created_and_removed(scene_blobs) -> None:
    rects = [
        MovingRect((10, 20, 16, 30), (2, 0), RED, start=0, end=9),
        MovingRect((100, 60, 20, 24), (0, 1), BLUE, start=5),
    ]
    tracker = BlobTracker(BlobTrackerConfig(max_missed=4, init_frames=2))
    reported, alive = [], []
    for blobs in scene_blobs(rects, 20):
        reported.append([t.track_id for t in tracker.update(blobs)])
        alive.append(sorted(t.track_id for t in tracker._tracks))
    assert reported[0] == []  # tentative on its first frame
    assert reported[1] == [1]
    assert reported[5] == [1]  # the new object is tentative
    assert reported[6] == reported[9] == [1, 2]
    assert reported[10] == [2]  # missed objects are not reported ...
    assert alive[10] == alive[13] == [1, 2]  # ... but kept for K = 4 missed frames
    assert alive[14] == [2]
    # history backfills the tentative first frame
    assert tracker.history[2].first_frame == 5
    assert tracker.history[1].frames == list(range(10))


def test_track_removed_after_exactly_k_missed(scene_blobs) -> None:
    rects = [MovingRect((10, 20, 16, 30), (1, 0), RED, end=9)]
    tracker = BlobTracker(BlobTrackerConfig(max_missed=3))
    blobs = scene_blobs(rects, 16)
    alive = []
    for b in blobs:
        tracker.update(b)
        alive.append(len(tracker._tracks))
    assert alive[9:16] == [1, 1, 1, 1, 0, 0, 0]


def test_split_object_is_merged_into_one_box(scene_blobs) -> None:
    # A stripe of background cuts the rectangle into two blobs from frame 8 on.
    whole = MovingRect((20, 20, 20, 60), (2, 0), GREEN, end=7)
    cut = MovingRect((36, 20, 20, 60), (2, 0), GREEN, start=8, stripe=(26, 8))
    frames = scene_blobs([whole, cut], 20)
    assert len(frames[10]) == 2  # the object really is two blobs
    tracker = BlobTracker()
    out = _run(tracker, frames)
    for o in out[8:]:
        assert [t.track_id for t in o] == [1]
        assert o[0].event == "merge"
    # the merge's separate blobs are recorded as the track's parts, the frames before not
    assert sorted(tracker.parts) == [1] and min(tracker.parts[1]) >= 8
    assert sorted(map(tuple, tracker.parts[1][10])) == sorted(b.box for b in frames[10])
    w, h = out[-1][0].box[2:]
    assert (w, h) == pytest.approx((20, 60), abs=1.5)
    np.testing.assert_allclose(_centre(out[-1][0].box), _centre(cut.box_at(19)), atol=1.5)


def test_merged_blob_of_two_colours_is_split_keeping_identities(scene_blobs) -> None:
    # Red (taller) and blue pass through each other; blue is drawn on top.
    red = MovingRect((10, 30, 20, 50), (3, 0), RED)
    blue = MovingRect((130, 45, 20, 24), (-3, 0), BLUE)
    n = 42
    frames = scene_blobs([red, blue], n)
    merged = [f for f in range(n) if len(frames[f]) == 1]
    assert len(merged) >= 8  # they really form one blob for a while
    out = _run(BlobTracker(BlobTrackerConfig(max_missed=5)), frames)
    ids_before = {t.track_id: t for t in out[merged[0] - 1]}
    assert sorted(ids_before) == [1, 2]
    assert any(t.event == "split" for o in out for t in o)
    for f in range(merged[0], n):
        by_id = {t.track_id: t for t in out[f]}
        assert sorted(by_id) == [1, 2], f
        np.testing.assert_allclose(_centre(by_id[1].box)[0], _centre(red.box_at(f))[0], atol=3)
        np.testing.assert_allclose(_centre(by_id[2].box)[0], _centre(blue.box_at(f))[0], atol=3)


@pytest.mark.parametrize("same_colour", [False, True])
def test_split_by_appearance_alone(scene_blobs, same_colour: bool) -> None:
    """Without the spatial prior, only colour separates the objects of a merged blob: it works
    for two colours and (control) cannot work for two objects of the same colour."""
    red = MovingRect((10, 30, 20, 50), (3, 0), RED)
    blue = MovingRect((130, 45, 20, 24), (-3, 0), RED if same_colour else BLUE)
    frames = scene_blobs([red, blue], 30)
    merged = [f for f in range(30) if len(frames[f]) == 1]
    out = _run(BlobTracker(BlobTrackerConfig(spatial_prior=False)), frames)
    errors = []
    for f in merged:
        by_id = {t.track_id: t for t in out[f]}
        if sorted(by_id) != [1, 2]:
            errors.append(np.inf)
            continue
        errors.append(
            max(
                abs(_centre(by_id[1].box)[0] - _centre(red.box_at(f))[0]),
                abs(_centre(by_id[2].box)[0] - _centre(blue.box_at(f))[0]),
            )
        )
    if same_colour:
        assert max(errors) > 5
    else:
        assert max(errors) <= 3


def test_static_rect_is_luggage_and_moving_is_not(scene_blobs) -> None:
    bag = MovingRect((100, 80, 14, 12), (0, 0), GREEN)
    walker = MovingRect((10, 20, 16, 36), (1.5, 0.5), RED)
    cfg = BlobTrackerConfig(luggage_min_age=20)
    out = _run(BlobTracker(cfg), scene_blobs([bag, walker], 40))
    by_id = {t.track_id: t for t in out[-1]}
    kinds = {tid: t.kind for tid, t in by_id.items()}
    bag_id = min(by_id, key=lambda i: abs(_centre(by_id[i].box)[0] - 107))
    walker_id = next(i for i in by_id if i != bag_id)
    assert kinds[bag_id] == "luggage"
    assert kinds[walker_id] == "mobile"
    assert by_id[bag_id].mobility < 0.1
    assert by_id[walker_id].mobility > 1.0
    young = {t.track_id: t.kind for t in out[10]}
    assert young[bag_id] == "unknown"


def test_dropped_bag_leaves_the_carrier_track(scene_blobs) -> None:
    """Case-4 guard: a bag left behind becomes its own (luggage) track instead of
    stretching the carrier's box."""
    # The bag is carried on the trailing side and set down at frame 10.
    person = MovingRect((20, 30, 16, 50), (2, 0), RED)
    bag = MovingRect((10, 66, 10, 14), (2, 0), GREEN, end=9)
    dropped = MovingRect((30, 66, 10, 14), (0, 0), GREEN, start=10)
    cfg = BlobTrackerConfig(luggage_min_age=15)
    out = _run(BlobTracker(cfg), scene_blobs([person, bag, dropped], 45))
    final = {t.track_id: t for t in out[-1]}
    assert len(final) == 2
    carrier = final[1]
    assert carrier.box[2] < 24  # not stretched over the bag
    np.testing.assert_allclose(_centre(carrier.box), _centre(person.box_at(44)), atol=2)
    bag_track = next(t for t in final.values() if t.track_id != 1)
    assert bag_track.kind == "luggage"
    np.testing.assert_allclose(_centre(bag_track.box), _centre(dropped.box_at(44)), atol=1.5)
