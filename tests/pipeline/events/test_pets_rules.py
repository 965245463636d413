"""The exact PETS rule set (truth definition) on hand-made boolean/distance arrays."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.events.pets_rules import (
    bool_runs,
    pets_reference_events,
    second_party_attendance,
    unattended_event_indices,
)


def test_bool_runs() -> None:
    starts, stops = bool_runs([0, 1, 1, 0, 1, 0, 0, 1])
    np.testing.assert_array_equal(starts, [1, 4, 7])
    np.testing.assert_array_equal(stops, [3, 5, 8])


@pytest.mark.parametrize(("n_close", "attends"), [(49, False), (50, True), (120, True)])
def test_second_party_needs_two_seconds(n_close: int, attends: bool) -> None:
    d = np.full(300, 5.0)
    d[100 : 100 + n_close] = 0.9
    mask = second_party_attendance(d, fps=25.0)
    assert mask[100 : 100 + n_close].all() == attends
    assert mask.sum() == (n_close if attends else 0)


def test_second_party_is_per_person() -> None:
    # two passers-by each inside 1 m for 1.2 s, back to back: neither attends
    d = np.full((2, 200), 5.0)
    d[0, 50:80] = 0.5
    d[1, 80:110] = 0.5
    assert not second_party_attendance(d, fps=25.0).any()


def test_temporal_rule_basic_interrupt_refire_and_pickup() -> None:
    n = 10
    att = np.ones(60, dtype=bool)
    att[5:40] = False  # unattended from 5 → event at 15, run continues
    assert unattended_event_indices(att, 0, 59, n) == [15]
    att[12] = True  # interruption at 12: new run starts at 13 → event at 23
    assert unattended_event_indices(att, 0, 59, n) == [23]
    att2 = np.ones(60, dtype=bool)
    att2[2:14] = False
    att2[20:35] = False
    assert unattended_event_indices(att2, 0, 59, n) == [12]
    assert unattended_event_indices(att2, 0, 59, n, refire=True) == [12, 30]
    assert unattended_event_indices(att2, 0, 11, n) == []  # luggage gone at 11 < 12
    assert unattended_event_indices(att2, 0, 12, n) == [12]
    # a run that starts at the drop-off frame itself has no attended frame before it
    assert unattended_event_indices(np.zeros(60, dtype=bool), 0, 59, n) == []


def test_reference_events_for_owner_walking_away() -> None:
    fps = 25.0
    f = np.arange(2000)
    owner = np.where(f < 200, 0.5, 0.5 + (f - 200) / fps)  # 1 m/s from frame 200
    out = pets_reference_events(owner, np.zeros((0, f.size)), start=100, stop=1999, fps=fps)
    # > 2 m from frame 238, > 3 m from frame 263; + 750 frames
    assert out == {"warning": [988], "alarm": [1013]}
