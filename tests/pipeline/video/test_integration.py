"""End-to-end on a tiny synthetic sequence: background → blobs → blob tracker, a fake
detector → human tracker, combination, ground plane and MOT output."""

import numpy as np

from pipeline.video import (
    BackgroundConfig,
    BlobExtractor,
    BlobTracker,
    BlobTrackerConfig,
    Detection,
    GroundPlaneMapper,
    HumanTracker,
    MedianBackground,
    combine_trajectories,
    read_mot,
    rows_from_frames,
    smooth_track,
    write_mot,
)
from pipeline.video.synthetic import MovingRect, ShadowRegion, render_frame


def test_person_drops_bag(background_image, tmp_path) -> None:
    n_train, n = 20, 60
    person = MovingRect((10, 30, 16, 50), (2, 0), (40, 40, 220), start=n_train)
    bag = MovingRect((0, 66, 10, 14), (2, 0), (40, 200, 40), start=n_train, end=n_train + 14)
    dropped = MovingRect((30, 66, 10, 14), (0, 0), (40, 200, 40), start=n_train + 15)
    shadow = ShadowRegion((4, 46, 24, 8), ratio=0.6, follow=0)  # under the person's feet
    rects = [person, bag, dropped]
    rng = np.random.default_rng(9)
    bg = MedianBackground(BackgroundConfig(n_train=n_train, scale=0.5))
    extractor = BlobExtractor(min_area=40)
    blob_tracker = BlobTracker(BlobTrackerConfig(luggage_min_age=15))
    human_tracker = HumanTracker()
    for f in range(n_train + n):
        frame = render_frame(background_image, rects, f, [shadow], rng=rng)
        fg = bg.update(frame)
        if not fg.ready:
            continue
        blobs = extractor(fg.mask, frame)
        blob_tracker.update(blobs, frame=f)
        # fake detector: fires on the person, but misses every 8th frame
        dets = [Detection(person.box_at(f), 1.0)] if f % 8 else []
        human_tracker.update(dets, frame, frame_index=f, fg_mask=fg.mask)

    combined = combine_trajectories(human_tracker.history, blob_tracker.history)
    kinds = {}
    for objs in combined.frames.values():
        for o in objs:
            kinds.setdefault(o.track_id, set()).add(o.kind)
    assert sorted(tuple(sorted(k)) for k in kinds.values()) == [("human",), ("luggage",)]
    luggage_id = next(i for i, k in kinds.items() if k == {"luggage"})
    lug_boxes = [
        o.box for objs in combined.frames.values() for o in objs if o.track_id == luggage_id
    ]
    np.testing.assert_allclose(np.median(lug_boxes, axis=0), dropped.box, atol=2)
    human_id = next(i for i, k in kinds.items() if k == {"human"})
    assert combined.sources[human_id] == ("human", 1)
    assert list(combined.superseded.values()) == [1]  # the person's blob track
    assert len(human_tracker.history) == 1
    last = max(combined.frames)
    (h_obj,) = [o for o in combined.frames[last] if o.track_id == human_id]
    np.testing.assert_allclose(h_obj.box, person.box_at(last), atol=3)

    # Ground plane: a camera 10 m up looking down, f = 100 px → 0.1 m per px.
    R = np.diag([1.0, -1.0, -1.0])
    cal = {
        "K": [[100, 0, 80], [0, 100, 60], [0, 0, 1]],
        "dist": [0] * 5,
        "R": R.tolist(),
        "t": (-R @ [0, 0, 10.0]).tolist(),
        "width": 160,
        "height": 120,
    }
    traj = combined.trajectories()[luggage_id]
    _, boxes = traj.as_arrays()
    xy = smooth_track(GroundPlaneMapper(cal).boxes_to_ground(boxes), size=5)
    np.testing.assert_allclose(
        np.median(xy, axis=0), [(35 - 80) * 0.1, -(80 - 60) * 0.1], atol=0.25
    )

    path = tmp_path / "tracks.txt"
    write_mot(path, rows_from_frames(combined.frames))
    rows = read_mot(path)
    assert len(rows) == sum(len(v) for v in combined.frames.values())
    assert {r.track_id for r in rows} == set(kinds)
