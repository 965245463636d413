"""bench.fusion_eval's walker coverage: closed-form cases on in-memory truth and tracks."""

from __future__ import annotations

import numpy as np

from bench.fusion_eval import coverage
from bench.truth import TruthObjects


def _truth(rows: list[tuple[int, int, float, float, bool]]) -> TruthObjects:
    """rows (frame, id, x, y, ignore) of persons."""
    a = np.array([r[:2] for r in rows], dtype=np.int64)
    return TruthObjects(frame=a[:, 0], id=a[:, 1], type=np.full(len(rows), "person"),
                        box=np.zeros((len(rows), 4)), x=np.array([r[2] for r in rows]),
                        y=np.array([r[3] for r in rows]),
                        ignore=np.array([r[4] for r in rows]))  # fmt: skip


def _tracks(rows: list[tuple[int, int, float, float]]):
    a = np.array(rows, dtype=float).reshape(-1, 4)
    return a[:, 0].astype(np.int64), a[:, 1].astype(np.int64), a[:, 2:4]


# three abreast 0.75 m apart (ids 4, 3, 5) on frames 0-3; on frame 3 id 3 is don't-care
ABREAST = ((4, 0.0), (3, 0.75), (5, 1.5))
TRUTH = _truth([(f, i, 0.0, y, f == 3 and i == 3) for f in range(4) for i, y in ABREAST])


def test_the_middle_walker_is_found_only_by_its_own_track() -> None:
    # frames 0-1: a track on each walker (id 9 on the middle one); frame 2: only the two
    # outer tracks, each within 0.75 m of the middle walker but matched to its own
    rows = [(f, 7, 0.0, 0.1) for f in range(4)] + [(f, 8, 0.0, 1.4) for f in range(4)]
    rows += [(0, 9, 0.0, 0.8), (1, 9, 0.0, 0.7)]
    got = coverage(TRUTH, _tracks(rows), 3)
    assert got == {"frames": 3, "matched": 2, "share": 2 / 3, "track_ids": [9],
                   "first_frame": 0, "last_frame": 2}  # fmt: skip
    assert coverage(TRUTH, _tracks(rows), 4)["matched"] == 4


def test_a_track_beyond_the_gate_finds_nobody() -> None:
    got = coverage(TRUTH, _tracks([(0, 1, 5.0, 5.0)]), 3)
    assert (got["matched"], got["track_ids"], got["share"]) == (0, [], 0.0)
    assert coverage(TRUTH, _tracks([]), 6)["share"] is None
