"""The scene event rules on hand-made arrays with closed-form answers."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from contracts.camera import PinholeCamera, look_at_rotation
from contracts.event_rules import (
    EVENT_FIELDS,
    PickUp,
    describe,
    fill_gaps,
    in_view,
    loitering_frames,
    loitering_mask,
    meeting_frames,
    removal_events,
    sort_events,
    split_frames,
    stay_seconds,
    stays,
    together_episodes,
)
from contracts.models.events import EventRecord

FPS = 25.0


def _mask(n: int, *runs: tuple[int, int]) -> np.ndarray:
    m = np.zeros(n, dtype=bool)
    for a, b in runs:
        m[a:b] = True
    return m


def test_fill_gaps_bridges_only_inner_short_gaps() -> None:
    m = _mask(20, (2, 5), (8, 10), (15, 20))
    np.testing.assert_array_equal(fill_gaps(m, 3), _mask(20, (2, 10), (15, 20)))
    assert not fill_gaps(m, 3)[:2].any()  # leading absence is no gap
    np.testing.assert_array_equal(fill_gaps(m, 0), m)


def test_stays_bridge_two_seconds() -> None:
    m = _mask(500, (0, 100), (150, 200), (251, 300))  # gaps of 50 frames (2 s), 51 frames
    assert stays(m, FPS) == [(0, 200), (251, 300)]


def test_stay_seconds_counts_the_current_frame() -> None:
    s = stay_seconds(_mask(10, (2, 5)), FPS)
    np.testing.assert_allclose(s[2:5], [0.04, 0.08, 0.12])
    assert np.isnan(s[:2]).all() and np.isnan(s[5:]).all()


@pytest.mark.parametrize(
    ("n_frames", "expected"), [(1525, [(1500, 0)]), (1500, []), (1501, [(1500, 0)])]
)
def test_loitering_at_the_sixty_second_mark(n_frames: int, expected: list) -> None:
    # present 61 s → one event 60 s after entering; exactly 60 s (1500 frames) → none
    present = _mask(2000, (0, n_frames))
    assert loitering_frames(loitering_mask(present, FPS), present, FPS) == expected


def test_loitering_once_and_with_the_stay_start() -> None:
    present = _mask(5000, (100, 1700), (1800, 3500))  # 4 s gap: two stays, both long
    assert loitering_frames(loitering_mask(present, FPS), present, FPS) == [(1600, 100)]
    short_gap = _mask(3000, (100, 900), (940, 1700))  # 1.6 s gap bridged: one stay
    assert loitering_frames(loitering_mask(short_gap, FPS), short_gap, FPS) == [(1600, 100)]


def test_together_episodes_need_five_seconds() -> None:
    tog = _mask(1000, (100, 224), (300, 425), (460, 470))  # 4.96 s; 5 s; a 1.4-s gap
    assert together_episodes(tog, FPS) == [(300, 425)]
    bridged = _mask(1000, (300, 400), (425, 450))  # a 1-s break is bridged
    assert together_episodes(bridged, FPS) == [(300, 450)]


def test_meeting_and_split() -> None:
    both = _mask(2000, (0, 2000))
    tog = _mask(2000, (500, 1000))
    assert meeting_frames(tog, both, FPS) == [500]
    assert split_frames(tog, both, FPS) == [1000]
    # together from the start of the joint presence: no meeting; leaving together: no split
    both2 = _mask(2000, (500, 1000))
    assert meeting_frames(tog, both2, FPS) == []
    assert split_frames(tog, both2, FPS) == []
    # apart for only 0.6 s before: no meeting
    assert meeting_frames(tog, _mask(2000, (485, 2000)), FPS) == []


def test_non_owner_pick_up_is_a_theft_at_its_frame() -> None:
    ev = removal_events([PickUp(101, 700, 2, 1, (0.5, -0.5))], FPS)
    assert ev == [
        {"type": "theft", "frame": 700, "luggage_id": 101, "owner_id": 1, "person_id": 2,
         "xy": [0.5, -0.5]}
    ]  # fmt: skip


def test_owner_pick_up_and_unknown_owner_are_no_theft() -> None:
    assert removal_events([PickUp(101, 700, 1, 1), PickUp(102, 800, 3, None)], FPS) == []


def test_bag_swap_replaces_two_thefts() -> None:
    pu = [PickUp(101, 1000, 2, 1, (0.0, 0.0)), PickUp(102, 1200, 1, 2, (1.0, 0.0))]
    ev = removal_events(pu, FPS)
    assert [e["type"] for e in ev] == ["bag_swap"]
    assert ev[0]["frame"] == 1200
    assert ev[0]["luggage_ids"] == [101, 102] and ev[0]["person_ids"] == [2, 1]
    assert ev[0]["xy"] == [0.5, 0.0]
    far = [PickUp(101, 1000, 2, 1), PickUp(102, 1000 + 751, 1, 2)]  # 30.04 s apart
    assert [e["type"] for e in removal_events(far, FPS)] == ["theft", "theft"]


def test_sort_events_frame_then_type_order() -> None:
    ev = [{"type": "alarm", "frame": 5}, {"type": "loitering", "frame": 5},
          {"type": "warning", "frame": 5}, {"type": "meeting", "frame": 1}]  # fmt: skip
    assert [e["type"] for e in sort_events(ev)] == ["meeting", "warning", "alarm", "loitering"]


def test_in_view_inside_the_image_and_in_front() -> None:
    pos = np.array([0.0, -5.0, 5.0])
    R = look_at_rotation(pos, np.array([0.0, 0.0, 0.0]))
    cam = PinholeCamera("c", 640, 480, 25.0, np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]]),
                        np.zeros(5), R, -R @ pos)  # fmt: skip
    got = in_view(cam, [[0.0, 0.0], [50.0, 0.0], [0.0, -20.0], [np.nan, np.nan]])
    np.testing.assert_array_equal(got, [True, False, False, False])


def test_event_record_needs_the_ids_of_its_type() -> None:
    EventRecord.model_validate({"type": "loitering", "frame": 3, "person_id": 1})
    EventRecord.model_validate({"type": "warning", "frame": 3, "luggage_id": 1})
    for doc, field in (
        ({"type": "loitering", "frame": 3}, "person_id"),
        ({"type": "meeting", "frame": 3, "person_ids": [1]}, "person_ids"),
        ({"type": "alarm", "frame": 3}, "luggage_id"),
        ({"type": "bag_swap", "frame": 3, "person_ids": [1, 2]}, "luggage_ids"),
    ):
        with pytest.raises(ValidationError) as exc:
            EventRecord.model_validate(doc)
        assert exc.value.errors()[0]["loc"] == (field,)
    assert set(EVENT_FIELDS) == set(EventRecord.model_fields["type"].annotation.__args__)


def test_describe_any_type() -> None:
    ev = {"type": "theft", "frame": 3, "luggage_id": 101, "owner_id": 1, "person_id": 2}
    assert describe(ev) == "theft: luggage_id 101, owner_id 1, person_id 2"
    assert describe({"type": "meeting", "person_ids": [1, 2]}) == "meeting: person_ids [1, 2]"
    assert describe({"type": "alarm"}) == "alarm"
