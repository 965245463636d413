"""bench.prediction: pairs of several runs pooled, bootstrapped over pairs."""

import pytest

from bench.prediction import pool_prediction


def entry(run: str, counts: list[list[list[int]]]) -> dict:
    return {"run": run, "history_lengths": [7, 8], "pairs": [{"counts": c} for c in counts]}


def test_pairs_of_runs_are_pooled():
    a = entry("a", [[[1, 0, 1, 2], [1, 0, 0, 2]], [[0, 1, 1, 1], [0, 1, 1, 0]]])
    b = entry("b", [[[2, 0, 0, 3], [0, 0, 2, 3]]])
    doc = pool_prediction([a, b])
    assert doc["n_runs"] == 2 and doc["n_pairs"] == 3
    h7, h8 = doc["by_history"]
    assert (h7["tp"], h7["fp"], h7["fn"]) == (3, 1, 2)
    assert h7["recall"] == pytest.approx(0.6) and h7["precision"] == pytest.approx(0.75)
    assert h8["history_length"] == 8 and h8["recall"] == pytest.approx(0.25)
    lo, hi = h7["recall_ci"]
    assert 0.0 <= lo <= h7["recall"] <= hi <= 1.0
    with pytest.raises(SystemExit, match="history lengths"):
        pool_prediction([a, {**b, "history_lengths": [7]}])
