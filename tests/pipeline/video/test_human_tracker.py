import math

import cv2
import numpy as np
import pytest

from pipeline.video.detector import Detection
from pipeline.video.human_tracker import (
    Affinity,
    ColourModel,
    HumanTracker,
    HumanTrackerConfig,
    assign,
    colour_offset,
)
from pipeline.video.synthetic import MovingRect, render_frame

GREEN = (30, 200, 40)
T = 5


def _frames(background, rects, n, seed=0):
    rng = np.random.default_rng(seed)
    return [render_frame(background, rects, f, rng=rng) for f in range(n)]


def _centre(box):
    x, y, w, h = box
    return np.array([x + w / 2, y + h / 2])


def test_track_starts_after_exactly_t_consistent_responses(background_image) -> None:
    person = MovingRect((20, 40, 16, 36), (2, 0.5), GREEN)
    frames = _frames(background_image, [person], 12)
    tracker = HumanTracker(HumanTrackerConfig(window=T))
    outs = [tracker.update([Detection(person.box_at(f), 1.0)], frames[f]) for f in range(12)]
    assert [len(o) for o in outs[: T - 1]] == [0] * (T - 1)
    assert [o[0].track_id for o in outs[T - 1 :]] == [1] * (12 - T + 1)
    assert outs[T - 1][0].init_conf > 0.9
    # The T initialising frames are in the history.
    assert tracker.history[1].frames == list(range(12))


def test_fewer_than_t_responses_never_start_a_track(background_image) -> None:
    """The paper's rule (no miss allowed): a miss every T frames never lets a hypothesis
    collect T responses."""
    person = MovingRect((20, 40, 16, 36), (2, 0.5), GREEN)
    frames = _frames(background_image, [person], 20)
    tracker = HumanTracker(HumanTrackerConfig(window=T, hypothesis_max_miss=0))
    for f in range(20):
        dets = [Detection(person.box_at(f), 1.0)] if f % T != T - 1 else []  # gap every T
        assert tracker.update(dets, frames[f]) == []


def test_a_hypothesis_survives_single_misses(background_image) -> None:
    """With one miss allowed, the same responses (a miss every T frames) start a track on
    the T-th response (frame T: responses at 0–3 and 5), and the missed frame of the
    hypothesis is in the history, interpolated between the responses around it."""
    person = MovingRect((20, 40, 16, 36), (2, 0.5), GREEN)
    frames = _frames(background_image, [person], 20)
    tracker = HumanTracker(HumanTrackerConfig(window=T, hypothesis_max_miss=1))
    started = None
    for f in range(20):
        dets = [Detection(person.box_at(f), 1.0)] if f % T != T - 1 else []
        if tracker.update(dets, frames[f]) and started is None:
            started = f
    assert started == T
    hist = tracker.history[1]
    assert hist.frames[: T + 1] == list(range(T + 1))
    # Frame 4 (missed) is halfway between the responses of frames 3 and 5: x = 20 + 2·4.
    assert hist.boxes[T - 1][0] == pytest.approx(20 + 2 * (T - 1))


def test_two_misses_in_a_row_end_a_hypothesis(background_image) -> None:
    person = MovingRect((20, 40, 16, 36), (2, 0.5), GREEN)
    frames = _frames(background_image, [person], 21)
    tracker = HumanTracker(HumanTrackerConfig(window=T, hypothesis_max_miss=1))
    for f in range(21):
        dets = [Detection(person.box_at(f), 1.0)] if f % 6 < 4 else []  # 4 on, 2 off
        assert tracker.update(dets, frames[f]) == []


def test_hypothesis_spans_a_missed_update(background_image) -> None:
    """Detector every 5th frame, the update of frame 15 without a response: the
    hypothesis predicts across the 10-frame gap, starts on its T-th response (frame 25),
    its history has the missed update's box halfway between its neighbours, and the
    Kalman filter of the started track was stepped once per update (it then follows the
    walker, 1 px/frame, without lag)."""
    person = MovingRect((20, 40, 16, 36), (1, 0.0), GREEN)
    tracker = HumanTracker(HumanTrackerConfig(window=T, hypothesis_max_miss=1))
    started = None
    for f in range(0, 60, 5):
        dets = [] if f == 15 else [Detection(person.box_at(f), 1.0)]
        frame = render_frame(background_image, [person], f, rng=np.random.default_rng(f))
        if tracker.update(dets, frame, frame_index=f) and started is None:
            started = f
    assert started == 25
    hist = tracker.history[1]
    assert hist.frames[:6] == [0, 5, 10, 15, 20, 25]
    assert hist.boxes[15][0] == pytest.approx(20 + 15)
    (track,) = tracker._tracks
    assert track.kf.box[0] == pytest.approx(person.box_at(55)[0], abs=1.5)


@pytest.mark.parametrize(("theta_init", "starts"), [(0.3, True), (0.97, False)])
def test_init_conf_threshold(background_image, theta_init: float, starts: bool) -> None:
    """Jittery responses (size ±15 %) give InitConf ≈ 0.6–0.8: above 0.3, below 0.97."""
    person = MovingRect((20, 40, 16, 36), (2, 0.0), GREEN)
    frames = _frames(background_image, [person], 10)
    tracker = HumanTracker(HumanTrackerConfig(window=T, theta_init=theta_init))
    started = False
    for f in range(10):
        x, y, w, h = person.box_at(f)
        s = 1.15 if f % 2 else 0.87
        det = Detection((x, y, w * s, h * s), 1.0)
        started |= bool(tracker.update([det], frames[f]))
    assert started is starts


def test_meanshift_follows_the_patch_when_detections_stop(background_image) -> None:
    # Detected for 10 frames moving right; then undetected, it turns and moves down-left.
    n = 30
    boxes = []
    for f in range(n):
        if f < 10:
            boxes.append((20 + 3 * f, 30, 16, 30))
        else:
            boxes.append((47 - 2 * (f - 9), 30 + 2 * (f - 9), 16, 30))
    rng = np.random.default_rng(1)
    tracker = HumanTracker(HumanTrackerConfig(window=T))
    errs = []
    for f, b in enumerate(boxes):
        frame = render_frame(background_image, [MovingRect(b, colour=GREEN)], 0, rng=rng)
        out = tracker.update([Detection(b, 1.0)] if f < 10 else [], frame)
        if f >= 10:
            (t,) = out
            assert t.source == "meanshift" and t.lost == f - 9
            errs.append(np.linalg.norm(_centre(t.box) - _centre(b)))
    assert max(errs) < 4.0
    # A pure constant-velocity prediction would be far off by now.
    assert np.linalg.norm(_centre(boxes[-1]) - _centre((47 + 3 * 20, 30, 16, 30))) > 50


@pytest.mark.parametrize("measured", [True, False])
def test_history_records_detections_without_filter_lag(background_image, measured) -> None:
    # standing still for 10 frames, then walking right at 8 px per detector frame
    person = [(20 + 8 * max(0, f - 9), 40, 16, 36) for f in range(25)]
    rng = np.random.default_rng(3)
    tracker = HumanTracker(HumanTrackerConfig(window=T, record_measured=measured))
    for b in person:
        frame = render_frame(background_image, [MovingRect(b, colour=GREEN)], 0, rng=rng)
        tracker.update([Detection(b, 1.0)], frame)
    hist = tracker.history[1]
    lag = [abs(hist.boxes[f][0] - person[f][0]) for f in range(12, 25)]
    if measured:
        assert max(lag) == 0.0
    else:  # the constant-velocity filter needs a few frames to pick up the speed
        assert max(lag) > 2.0


def test_meanshift_keeps_the_detected_size_when_detections_stop(background_image) -> None:
    # Detected for 10 frames while growing 1 px/frame (walking towards the camera), then
    # undetected for 30 frames at a constant size: the box must keep the last detected size
    # instead of extrapolating the growth (which would reach 30 + 9 + 30 = 69 px).
    rng = np.random.default_rng(2)
    tracker = HumanTracker(HumanTrackerConfig(window=T, max_lost=40, theta_end=1.0))
    for f in range(40):
        b = (40, 20, 16, 21 + min(f, 9))
        frame = render_frame(background_image, [MovingRect(b, colour=GREEN)], 0, rng=rng)
        out = tracker.update([Detection(b, 1.0)] if f < 10 else [], frame)
    (t,) = out
    assert t.source == "meanshift"
    assert abs(t.box[3] - 30) < 3.0 and abs(t.box[2] - 16) < 2.0


def test_end_conf_terminates_after_t_lost_frames_when_the_person_vanishes(
    background_image,
) -> None:
    person = MovingRect((20, 40, 16, 36), (2, 0.5), GREEN, end=14)
    frames = _frames(background_image, [person], 30)
    tracker = HumanTracker(HumanTrackerConfig(window=T, theta_end=0.5))
    alive = []
    for f in range(30):
        dets = [Detection(person.box_at(f), 1.0)] if f < 10 else []
        out = tracker.update(dets, frames[f])
        alive.append(len(out))
        if 10 <= f < 10 + T - 1:
            assert math.isnan(out[0].end_conf)  # not computed before T lost frames
        if f == 13:
            assert out[0].source == "meanshift"
    # Frames 10–14: the patch is still there → mean shift keeps the track (EndConf low).
    assert alive[: T - 1] == [0] * (T - 1)
    assert all(a == 1 for a in alive[T - 1 : 15])
    # It vanishes at frame 15; EndConf averages the last T similarities, so it crosses 0.5
    # after about T/2 frames without the patch and well before T + 1.
    assert alive[15 + T + 1 :] == [0] * (30 - 15 - T - 1)
    assert tracker.history[1].last_frame < 15 + T + 1


def test_end_conf_is_low_while_the_fallback_sees_the_person(background_image) -> None:
    person = MovingRect((20, 40, 16, 36), (1, 0.5), GREEN)
    frames = _frames(background_image, [person], 40)
    tracker = HumanTracker(HumanTrackerConfig(window=T, max_lost=100))
    for f in range(40):
        out = tracker.update([Detection(person.box_at(f), 1.0)] if f < 10 else [], frames[f])
    (t,) = out
    assert t.lost == 30 and t.end_conf < 0.2


def test_max_lost_ends_a_track_even_if_colour_matches(background_image) -> None:
    person = MovingRect((40, 40, 16, 36), (0, 0), GREEN)
    frames = _frames(background_image, [person], 25)
    tracker = HumanTracker(HumanTrackerConfig(window=T, max_lost=8))
    alive = [
        len(tracker.update([Detection(person.box_at(f), 1.0)] if f < 10 else [], frames[f]))
        for f in range(25)
    ]
    assert alive[10:18] == [1] * 8 and alive[18:] == [0] * 7


def test_two_people_keep_their_identities(background_image) -> None:
    a = MovingRect((10, 20, 16, 36), (3, 0), GREEN)
    b = MovingRect((130, 50, 16, 36), (-3, 0), (200, 40, 40))  # passes a (boxes overlap)
    frames = _frames(background_image, [a, b], 40)
    tracker = HumanTracker()
    id_of_a = []
    for f in range(40):
        dets = [Detection(b.box_at(f), 1.0), Detection(a.box_at(f), 1.0)]
        out = tracker.update(dets, frames[f])
        ca = _centre(a.box_at(f))
        id_of_a.append([t.track_id for t in out if np.linalg.norm(_centre(t.box) - ca) < 2])
    assert len(out) == 2
    assert all(ids == id_of_a[-1] for ids in id_of_a[T - 1 :]) and len(id_of_a[-1]) == 1


def test_affinity_closed_form() -> None:
    aff = Affinity(pos_sigma=0.5, size_sigma=0.3)
    assert aff((0, 0, 10, 20), (0, 0, 10, 20)) == pytest.approx(1.0)
    # centre distance 10 px, mean height 20 → d / (0.5·20) = 1 → exp(−½)
    assert aff((0, 0, 10, 20), (10, 0, 10, 20)) == pytest.approx(math.exp(-0.5))
    p = np.array([[1.0, 0.0]], np.float32)
    q = np.array([[0.0, 1.0]], np.float32)
    assert aff((0, 0, 10, 20), (0, 0, 10, 20), p, q) == 0.0


def test_config_validation() -> None:
    with pytest.raises(ValueError):
        HumanTrackerConfig(window=1)
    with pytest.raises(ValueError):
        HumanTrackerConfig(theta_init=1.5)


DARK = (12, 12, 12)  # below ColourModel.min_value: no usable hue (dark trousers)


def _shirt_and_trousers(x: float, y: float) -> list[MovingRect]:
    """A 16 × 36 px standing person: green upper half, dark lower half."""
    return [MovingRect((x, y, 16, 18), colour=GREEN), MovingRect((x, y + 18, 16, 18), colour=DARK)]


def test_colour_offset_is_the_coloured_half(background_image) -> None:
    """Only the upper half carries the model's colour: its centroid is a quarter of the
    box height above the box centre, on the centre column."""
    rng = np.random.default_rng(2)
    frame = render_frame(background_image, _shirt_and_trousers(40, 30), 0, rng=rng)
    hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
    box = (40.0, 30.0, 16.0, 36.0)
    colour = ColourModel()
    fg = np.zeros(frame.shape[:2], np.uint8)
    fg[30:66, 40:56] = 255
    off = colour_offset(colour.histogram(hsv, box, fg), hsv, fg, box, colour)
    assert off is not None
    assert off[0] == pytest.approx(0.0, abs=0.03)
    assert off[1] == pytest.approx(-0.25, abs=0.03)
    assert colour_offset(np.zeros((1, 1), np.float32), hsv, fg, box, colour) is None


@pytest.mark.parametrize(("offset", "stays"), [(True, True), (False, False)])
def test_meanshift_box_keeps_the_feet(background_image, offset: bool, stays: bool) -> None:
    """A person standing still, detected for 10 frames, then not: mean shift centres its
    window on the green shirt; without the offset the box jumps up by a quarter of its
    height (its bottom, the ground point, above the feet), with it the box stays."""
    box = (40.0, 30.0, 16.0, 36.0)
    fg = np.zeros(background_image.shape[:2], np.uint8)
    fg[30:66, 40:56] = 255
    rng = np.random.default_rng(4)
    tracker = HumanTracker(HumanTrackerConfig(window=T, meanshift_offset=offset))
    for f in range(20):
        frame = render_frame(background_image, _shirt_and_trousers(40, 30), 0, rng=rng)
        out = tracker.update([Detection(box, 1.0)] if f < 10 else [], frame, fg_mask=fg)
    (t,) = out
    assert t.source == "meanshift"
    assert (abs(t.box[1] - box[1]) < 1.5) is stays


def _upper(box, fraction=0.75, width=0.6):
    x, y, w, h = box
    return (x + w * (1 - width) / 2, y, w * width, h * fraction)


@pytest.mark.parametrize(("absorb", "tracks"), [(0.6, 1), (2.0, 2)])
def test_a_second_box_inside_a_track_is_absorbed(background_image, absorb, tracks) -> None:
    """From frame 3 on the detector also returns an upper-body box on the tracked person
    (0.75 of its height, 0.6 of its width: IoU 0.45 with the body box, below
    ``duplicate_iou``, so it starts a hypothesis; it lies wholly inside the body box).
    It is absorbed by the track; with the rule off (> 1) it becomes a second track on
    the same person."""
    person = MovingRect((20, 40, 16, 36), (2, 0.5), GREEN)
    frames = _frames(background_image, [person], 20)
    tracker = HumanTracker(HumanTrackerConfig(window=T, absorb_overlap=absorb))
    for f in range(20):
        box = person.box_at(f)
        dets = [Detection(box, 1.0)] + ([Detection(_upper(box), 0.5)] if f >= 3 else [])
        out = tracker.update(dets, frames[f])
    assert len(out) == tracks
    assert len(tracker.history) == tracks


def test_a_person_beside_a_track_is_not_absorbed(background_image) -> None:
    """A second person appearing beside a tracked one, their boxes overlapping by a third
    of a box (a group walking side by side), gets a track of their own."""
    a = MovingRect((20, 40, 16, 36), (1, 0), GREEN)
    b = MovingRect((31, 40, 16, 36), (1, 0), (200, 40, 40))  # 5 of 16 px in common
    frames = _frames(background_image, [a, b], 16)
    tracker = HumanTracker(HumanTrackerConfig(window=T))
    for f in range(16):
        dets = [Detection(a.box_at(f), 1.0)] + ([Detection(b.box_at(f), 1.0)] if f >= 4 else [])
        out = tracker.update(dets, frames[f])
    assert len(out) == 2


def test_a_box_twice_the_height_does_not_absorb(background_image) -> None:
    """A track box over two people (twice a person's height) holds a new walker's box
    wholly, but the heights are too far apart to be one person: he gets his own track."""
    big = MovingRect((20, 20, 32, 72), (0, 0), GREEN)
    small = (28.0, 50.0, 16.0, 36.0)  # inside the big box, half its height
    frames = _frames(background_image, [big], 16)
    tracker = HumanTracker(HumanTrackerConfig(window=T))
    for f in range(16):
        dets = [Detection(big.box_at(f), 1.0)] + ([Detection(small, 1.0)] if f >= 4 else [])
        out = tracker.update(dets, frames[f])
    assert len(out) == 2


def test_assign_does_not_trade_a_strong_pair_for_two_weak_ones() -> None:
    """Track 0 lost its person; its neighbour's detection (column 0) is within the gate of
    both tracks, a third person's (column 1) only of track 1. Maximising the number of
    pairs first gives track 0 the neighbour's detection and track 1 the third person's
    (0.41 + 0.42 above a 0.2 gate); maximising Σ (a − gate) keeps the strong pair and
    leaves track 0 unmatched (0.71 > 0.21 + 0.22)."""
    a = np.array([[0.41, 0.11], [0.91, 0.42]])
    assert assign(a, 0.2) == [(1, 0)]
    assert sorted(assign(a, 0.2, unmatched=False)) == [(0, 0), (1, 1)]
    # a pair below the gate is never made; an empty side gives no pair
    assert assign(np.array([[0.19]]), 0.2) == []
    assert assign(np.zeros((0, 3)), 0.2) == []
    # rows and columns that all pass: the best total, one pair per row and column
    assert sorted(assign(np.array([[0.9, 0.8], [0.85, 0.3]]), 0.2)) == [(0, 1), (1, 0)]


def _beside(x: float) -> tuple[float, float, float, float]:
    """A still 16 × 36 px person box at column ``x`` px."""
    return (x, 40.0, 16.0, 36.0)


@pytest.mark.parametrize(("unmatched", "switched"), [(True, False), (False, True)])
def test_a_track_without_its_detection_does_not_take_its_neighbours(
    background_image, unmatched: bool, switched: bool
) -> None:
    """Three people in a row, 26 px (0.72 box heights) apart: neighbours' affinity
    exp(−½ (26 / 18)²) = 0.35 (colour off), above the 0.2 gate; 52 px apart, 0.015.
    The left and the middle one are tracked; on frame 8 the left one is not detected and
    the right one appears. Neither track switches (the left one falls back to mean
    shift); pairing as many as possible gives the left track the middle person and the
    middle track the right one."""
    xs = (20.0, 46.0, 72.0)
    people = [MovingRect(_beside(x), (0, 0), GREEN) for x in xs]
    frames = _frames(background_image, people, 10)
    cfg = HumanTrackerConfig(
        window=T, unmatched_option=unmatched, affinity=Affinity(colour_weight=0.0)
    )
    tracker = HumanTracker(cfg)
    for f in range(8):
        out = tracker.update([Detection(_beside(x), 1.0) for x in xs[:2]], frames[f])
    assert [round(t.box[0]) for t in out] == [20, 46]
    out = tracker.update([Detection(_beside(x), 1.0) for x in xs[1:]], frames[8])
    left, middle = out
    assert (tracker.history[left.track_id].boxes[8][0] == xs[1]) is switched
    assert (tracker.history[middle.track_id].boxes[8][0] == xs[2]) is switched
    assert (left.source == "meanshift") is not switched


@pytest.mark.parametrize(("gate_init", "taken"), [(True, False), (False, True)])
def test_a_hypothesis_does_not_take_a_neighbours_response(
    background_image, gate_init: bool, taken: bool
) -> None:
    """A walker with four responses (frames 0–3) is not detected on frame 4, where a
    neighbour appears 26 px beside his extrapolated box (affinity 0.35, colour off:
    within the 0.2 gate, below θ_init = 0.5). The hypothesis misses that frame and
    starts a track on the walker alone with his response of frame 5; with the plain gate
    it takes the neighbour's box as its fifth response and starts a track with it."""
    walker = MovingRect((20, 40, 16, 36), (2, 0), GREEN)
    frames = _frames(background_image, [walker], 8)
    cfg = HumanTrackerConfig(
        window=T, hypothesis_gate_init=gate_init, affinity=Affinity(colour_weight=0.0)
    )
    tracker = HumanTracker(cfg)
    for f in range(6):
        if f == 4:
            x, y, w, h = walker.box_at(4)
            dets = [Detection((x + 26.0, y, w, h), 1.0)]
        else:
            dets = [Detection(walker.box_at(f), 1.0)]
        tracker.update(dets, frames[f])
    first = tracker.history[1].boxes
    assert (first[4][0] == walker.box_at(4)[0] + 26.0) is taken
    if not taken:
        assert first[4][0] == pytest.approx(walker.box_at(4)[0])  # interpolated
        assert 1 in tracker.history and tracker.history[1].frames[-1] == 5


@pytest.mark.parametrize(("joint", "taken"), [(True, False), (False, True)])
def test_a_track_does_not_take_a_detection_its_neighbours_hypothesis_explains(
    background_image, joint: bool, taken: bool
) -> None:
    """A tracked walker and, from frame 6, a neighbour 26 px beside him (affinity 0.35 to
    the track, colour off) whose hypothesis has three responses. On frame 9 the walker is
    not detected: in one assignment the neighbour's detection goes to his hypothesis
    (affinity 1) and the track falls back to mean shift; tracks first, the track takes
    it (0.35 > gate) and the hypothesis misses."""
    walker = (20.0, 40.0, 16.0, 36.0)
    neighbour = (46.0, 40.0, 16.0, 36.0)
    people = [MovingRect(walker, (0, 0), GREEN), MovingRect(neighbour, (0, 0), GREEN)]
    frames = _frames(background_image, people, 10)
    cfg = HumanTrackerConfig(
        window=T, joint_association=joint, affinity=Affinity(colour_weight=0.0)
    )
    tracker = HumanTracker(cfg)
    for f in range(9):
        dets = [Detection(walker, 1.0)] + ([Detection(neighbour, 1.0)] if f >= 6 else [])
        out = tracker.update(dets, frames[f])
    assert len(out) == 1
    (track,) = tracker.update([Detection(neighbour, 1.0)], frames[9])
    assert (tracker.history[track.track_id].boxes[9] == neighbour) is taken
    assert (track.source == "meanshift") is not taken
