"""How busy a PETS-like dataset is, from its truth: ``python -m bench.crowd_stats DATASET...``.

For each truth-only (or full) dataset directory, from ``truth/trajectories.parquet``,
``truth/events.json`` and ``spec.json``:

* ``people``: distinct persons in the sequence (``generated``: those not scripted in the
  spec, i.e. made by its ``population`` generators);
* ``in_view_max`` / ``in_view_mean``: persons whose ground point projects into the
  image of the camera (``--camera``, default ``cam3``), per frame;
* ``between``: persons who hide the bag from that camera on at least one frame while it
  lies on the floor (:func:`scenarios.concourse.hides`: the sight line from the camera
  centre to the bag's centre, 0.3 m up, passes through a 1.6-m, 0.25-m-radius person);
* ``within_3m``: persons other than the owner within 3 m of the bag while it lies on the
  floor; ``min_bag_m``: the closest a generated person comes to the bag then.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from contracts.camera import PinholeCamera
from contracts.event_rules import in_view
from scenarios.concourse import BAG_CENTRE_Z_M, hides
from scenarios.spec import spec_from_dict


def crowd_stats(dataset: Path, camera: str = "cam3") -> dict[str, float | int | None]:
    """The numbers of the module docstring for one dataset directory."""
    spec = spec_from_dict(json.loads((dataset / "spec.json").read_text()))
    scripted = {a.id for a in spec.actors}
    cams = {c.name: c for c in spec.sensors.cameras}
    cam = PinholeCamera.from_spec(cams[camera])
    df = pd.read_parquet(dataset / "truth" / "trajectories.parquet")
    people = df[df["type"] == "person"]
    ids = sorted(int(i) for i in people["id"].unique())
    gen_ids = [i for i in ids if i not in scripted]
    vis = in_view(cam, people[["x", "y"]].to_numpy())
    per_frame = pd.Series(vis).groupby(people["frame"].to_numpy()).sum()
    frames = np.arange(int(df["frame"].min()), int(df["frame"].max()) + 1)
    per_frame = per_frame.reindex(frames, fill_value=0)
    out: dict[str, float | int | None] = {
        "people": len(ids),
        "generated": len(gen_ids),
        "in_view_max": int(per_frame.max()),
        "in_view_mean": round(float(per_frame.mean()), 2),
        "between": None,
        "within_3m": None,
        "min_bag_m": None,
    }
    bags = df[(df["type"] == "luggage") & df["carried_by"].isna()]
    if bags.empty:
        return out
    bag_id = int(bags["id"].iloc[0])
    bag = bags[bags["id"] == bag_id].set_index("frame")[["x", "y"]]
    owner = df[df["id"] == bag_id]["owner"].dropna()
    owner_id = int(owner.iloc[0]) if len(owner) else None
    p = people[people["frame"].isin(bag.index)]
    bxy = bag.loc[p["frame"].to_numpy()].to_numpy()
    pxy = p[["x", "y"]].to_numpy()
    d = np.hypot(pxy[:, 0] - bxy[:, 0], pxy[:, 1] - bxy[:, 1])
    centre = np.asarray(cam.center, float)
    hid = np.zeros(len(p), bool)
    for xy in np.unique(bxy, axis=0):  # the bag rarely moves: one sight line per spot
        rows = (bxy == xy).all(axis=1)
        hid[rows] = hides(centre, (xy[0], xy[1], BAG_CENTRE_Z_M), pxy[rows])
    pid = p["id"].to_numpy()
    out["between"] = len(set(pid[hid].tolist()))
    out["within_3m"] = len(set(pid[(d <= 3.0) & (pid != owner_id)].tolist()))
    gen = np.isin(pid, gen_ids)
    out["min_bag_m"] = round(float(d[gen].min()), 3) if gen.any() else None
    out["between_generated"] = len(set(pid[hid & gen].tolist()))
    out["within_3m_generated"] = len(set(pid[(d <= 3.0) & gen].tolist()))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.crowd_stats", description=__doc__)
    ap.add_argument("datasets", nargs="+", type=Path)
    ap.add_argument("--camera", default="cam3")
    args = ap.parse_args(argv)
    for ds in args.datasets:
        print(ds, json.dumps(crowd_stats(ds, args.camera)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
