"""Identity across gaps (pipeline.laser.reid): short-gap stitching and seats."""

from __future__ import annotations

import numpy as np

from pipeline.laser.reid import ReidConfig, find_seats, reidentify, seats_used


def _cols(tracks):
    """Track columns from ``[(id, t (N,), xy (N, 2))]``."""
    ids = np.concatenate([np.full(t.size, i) for i, t, _ in tracks]).astype(np.int64)
    t = np.concatenate([t for _, t, _ in tracks])
    xy = np.concatenate([xy for *_, xy in tracks])
    return {
        "frame": np.round(t * 10).astype(np.int64),
        "t": t,
        "id": ids,
        "x": xy[:, 0],
        "y": xy[:, 1],
        "observed": np.ones(t.size, bool),
    }


def _walk(t0, t1, p0, p1, hz=10.0):
    t = np.arange(t0, t1 + 1e-9, 1 / hz)
    a = (t - t0) / (t1 - t0)
    return t, np.asarray(p0, float) + a[:, None] * (np.asarray(p1, float) - p0)


def _visit(seat, t0, sit_s, door=(-4.0, 0.0)):
    """Walk 4 s from the door to ``seat``, sit ``sit_s`` s, walk back 4 s."""
    ta, xa = _walk(t0, t0 + 4, door, seat)
    tb, xb = _walk(t0 + 4.1, t0 + 4 + sit_s, seat, seat)
    tc, xc = _walk(t0 + 4.1 + sit_s, t0 + 8 + sit_s, seat, door)
    return np.concatenate([ta, tb, tc]), np.concatenate([xa, xb, xc])


def _person_of(out):
    return {int(k): int(v) for k, v in zip(out["track"], out["id"], strict=True)}


def test_a_person_who_returns_to_their_seat_gets_their_identity_back():
    cfg = ReidConfig()
    rng = np.random.default_rng(3)
    t1, xy1 = _visit((2.0, 3.0), 0.0, 600.0)
    t2, xy2 = _visit((2.05, 2.95), 1500.0, 300.0)  # back after 15 min, same desk
    t3, xy3 = _visit((-2.0, -3.0), 2500.0, 200.0)  # someone else, another desk
    tracks = [
        (1, t1, xy1 + rng.normal(0, 0.02, xy1.shape)),
        (2, t2, xy2 + rng.normal(0, 0.02, xy2.shape)),
        (3, t3, xy3 + rng.normal(0, 0.02, xy3.shape)),
    ]
    out = reidentify(_cols(tracks), cfg)
    assert _person_of(out) == {1: 1, 2: 1, 3: 3}
    assert out["t"].size == sum(t.size for _, t, _ in tracks)  # rows kept, only relabelled


def test_the_seat_rule_is_indoors_only_by_default():
    assert seats_used(ReidConfig(), "indoor") and not seats_used(ReidConfig(), "outdoor")
    assert seats_used(ReidConfig(seats="on"), "outdoor")
    assert not seats_used(ReidConfig(seats="off"), "indoor")
    t1, xy1 = _visit((2.0, 3.0), 0.0, 600.0)
    t2, xy2 = _visit((2.05, 2.95), 1500.0, 300.0)  # the same spot 15 min later
    cols = _cols([(1, t1, xy1), (2, t2, xy2)])
    assert _person_of(reidentify(cols, ReidConfig(), "indoor")) == {1: 1, 2: 1}
    assert _person_of(reidentify(cols, ReidConfig(), "outdoor")) == {1: 1, 2: 2}


def test_one_who_returns_elsewhere_after_a_long_time_does_not():
    t1, xy1 = _visit((2.0, 3.0), 0.0, 600.0)
    t2, xy2 = _visit((-2.0, 3.0), 3000.0, 300.0)  # 4 m from the first desk
    out = reidentify(_cols([(1, t1, xy1), (2, t2, xy2)]), ReidConfig())
    assert _person_of(out) == {1: 1, 2: 2}


def test_two_people_at_one_desk_at_the_same_time_stay_two():
    t1, xy1 = _visit((2.0, 3.0), 0.0, 600.0)
    t2, xy2 = _visit((2.1, 3.0), 300.0, 600.0)  # sits beside while the first is there
    out = reidentify(_cols([(1, t1, xy1), (2, t2, xy2)]), ReidConfig())
    assert _person_of(out) == {1: 1, 2: 2}


def test_short_gap_is_stitched_along_the_walking_direction_only():
    # 1.2 m/s east; lost 1.5 s (1.8 m further on); a third track starts behind
    ta, xa = _walk(0.0, 5.0, (0.0, 0.0), (6.0, 0.0))
    tb, xb = _walk(6.5, 9.0, (7.8, 0.0), (10.8, 0.0))
    tc, xc = _walk(6.5, 9.0, (4.0, 0.0), (1.0, 0.0))  # 3.8 m from the prediction
    out = reidentify(_cols([(1, ta, xa), (2, tb, xb), (3, tc, xc)]), ReidConfig())
    assert _person_of(out) == {1: 1, 2: 1, 3: 3}
    off = reidentify(_cols([(1, ta, xa), (2, tb, xb)]), ReidConfig(enabled=False))
    assert _person_of(off) == {1: 1, 2: 2}
    late = reidentify(_cols([(1, ta, xa), (2, tb + 10.0, xb)]), ReidConfig())
    assert _person_of(late) == {1: 1, 2: 2}  # 11.5 s later: not a short gap


def test_find_seats():
    t = np.arange(0, 200.0, 1.0)
    xy = np.zeros((t.size, 2))
    xy[:50, 0] = np.linspace(-5, 0, 50)  # walk in
    xy[150:, 0] = np.linspace(0, 5, 50)  # walk out
    seats = find_seats(t, xy, 0.35, 60.0)
    assert len(seats) == 1
    assert 42 <= seats[0].t0 <= 50 and 150 <= seats[0].t1 <= 156  # ±0.35 m of the stay
    assert np.hypot(*seats[0].xy) < 0.1
    assert find_seats(t, xy, 0.35, 120.0) == []


def test_relabel_rewrites_the_parquet_with_person_ids_and_the_track_column(tmp_path):
    import pyarrow.parquet as pq

    from pipeline.laser.reid import relabel_tracks
    from pipeline.laser.track_stream import write_tracks

    t1, xy1 = _visit((2.0, 3.0), 0.0, 120.0)
    t2, xy2 = _visit((2.0, 3.0), 400.0, 120.0)
    cols = _cols([(1, t1, xy1), (5, t2, xy2)])
    order = np.lexsort((cols["id"], cols["frame"]))
    path = tmp_path / "tracks_ground.parquet"
    write_tracks({k: v[order] for k, v in cols.items()}, path)
    assert relabel_tracks(path, ReidConfig()) == {1: 1, 5: 1}
    tab = pq.read_table(path)
    assert tab.column_names[-1] == "track"
    assert set(tab.column("id").to_pylist()) == {1}
    assert sorted(set(tab.column("track").to_pylist())) == [1, 5]
    assert tab.num_rows == cols["id"].size
    relabel_tracks(path, ReidConfig(enabled=False))  # a second pass keeps the file valid
