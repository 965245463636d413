"""Ground CSV: the trajectories' persons and free luggage, every tick, floats exact."""

from __future__ import annotations

import csv

import numpy as np
import pyarrow.parquet as pq
import pytest

from bench.export import export_dataset

pytestmark = pytest.mark.render


def test_ground_csv_matches_trajectories(tiny_clip, tmp_path):
    doc = export_dataset(tiny_clip, "ground", tmp_path / "g")
    with (tmp_path / "g" / "ground.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["t", "frame", "id", "class", "x", "y"]
    tr = pq.read_table(tiny_clip / "truth" / "trajectories.parquet").to_pandas()
    free = tr[(tr.type == "person") | tr.carried_by.isna()].sort_values(["t", "id"])
    assert len(rows) == len(free) == sum(doc["rows"].values())
    np.testing.assert_array_equal([float(r["t"]) for r in rows], free.t)  # exact, not close
    np.testing.assert_array_equal([float(r["x"]) for r in rows], free.x)
    np.testing.assert_array_equal([float(r["y"]) for r in rows], free.y)
    np.testing.assert_array_equal([int(r["frame"]) for r in rows], free.frame)
    np.testing.assert_array_equal([int(r["id"]) for r in rows], free.id)
    assert [r["class"] for r in rows] == free.type.tolist()
    # the suitcase is listed only once set down (carried, it has no track of its own)
    bag_t = [float(r["t"]) for r in rows if r["id"] == "101"]
    set_down = tr[(tr.id == 101) & tr.carried_by.isna()].t.min()
    assert bag_t and min(bag_t) == set_down > tr.t.min()
