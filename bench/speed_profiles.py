"""Agreement of the ``fast`` render profile with the default one (issue 14).

``.venv/bin/python bench/speed_profiles.py [--scenes plain,varied,pets-s7@78] [--frames N]
[--step K] [--json FILE]`` renders the same simulated frames with both profiles
(:func:`sim.render_fast.make_renderer`) and compares, per object with at least 50 mask
pixels in the default frame:

* the instance-mask IoU (fast vs default pixels of the same id);
* the visible-box IoU of the box truth (:func:`sim.camera_job.box_truth`);

and, per frame, the mean absolute grey-level difference of the images. Scenes: ``plain``
and ``varied`` are the 160-passenger pets-busy crowd of :mod:`bench.speed_look` (about 28
people in view, from t = 0), ``NAME@S`` a registered scenario from S s; every ``step``-th
tick, ``frames`` of them, seed 0, cam3.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _scene(kind: str) -> tuple[Any, float]:
    if kind in ("plain", "varied"):
        from bench.speed_look import busy_spec

        return busy_spec(160, kind), 0.0
    from scenarios.registry import resolve

    name, _, start = kind.partition("@")
    return resolve(name)[0], float(start or 0.0)


def _box_iou(a: list[float], b: list[float]) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0])) * max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - ix
    return ix / union if union > 0 else 0.0


def agreement(kind: str, frames: int = 10, step: int = 5) -> dict[str, Any]:
    """Fast vs default on scene ``kind`` (module docstring): mask and visible-box IoU
    statistics over every compared object, and the image difference."""
    from contracts import schemas
    from sim.camera import PinholeCamera
    from sim.camera_job import box_truth
    from sim.render_fast import make_renderer
    from sim.simulate import Simulation

    spec, start = _scene(kind)
    sim = Simulation(spec, seed=0, duration=start + frames * step / spec.tick_hz + 1.0)
    cs = spec.sensors.cameras[0]
    cam = PinholeCamera.from_spec(cs)
    rs = {p: make_renderer(p, cam, sim, noise_sigma=cs.noise_sigma) for p in ("default", "fast")}
    k0 = round(start * spec.tick_hz)
    vis = ("vis_x0", "vis_y0", "vis_x1", "vis_y1")
    ious: list[float] = []
    box_ious: list[float] = []
    diffs: list[float] = []
    try:
        for s in sim.ticks():
            if s.tick >= k0 + frames * step:
                break
            if s.tick < k0 or (s.tick - k0) % step:
                continue
            out = {}
            for p, r in rs.items():
                fr = r.render(s, s.tick)
                rows: dict[str, list[Any]] = {k: [] for k in schemas.BOX_FIELDS}
                box_truth(cam, r, s, s.tick, fr.mask, rows)
                out[p] = (fr, rows)
            (fa, ra), (fb, rb) = out["default"], out["fast"]
            for i in set(ra["id"]) & set(rb["id"]):
                ma, mb = fa.mask == i, fb.mask == i
                if ma.sum() < 50:
                    continue
                ious.append(float((ma & mb).sum() / (ma | mb).sum()))
                ja, jb = ra["id"].index(i), rb["id"].index(i)
                box_ious.append(_box_iou([ra[k][ja] for k in vis], [rb[k][jb] for k in vis]))
            diffs.append(float(np.abs(fa.rgb.astype(int) - fb.rgb.astype(int)).mean()))
    finally:
        for r in reversed(list(rs.values())):
            r.close()
    iou, biou = np.asarray(ious), np.asarray(box_ious)
    return {
        "scene": kind,
        "frames": len(diffs),
        "objects_compared": len(iou),
        "mask_iou_mean": float(iou.mean()),
        "mask_iou_p05": float(np.percentile(iou, 5)),
        "mask_iou_min": float(iou.min()),
        "mask_iou_frac_ge_0.9": float((iou >= 0.9).mean()),
        "visible_box_iou_mean": float(biou.mean()),
        "visible_box_iou_min": float(biou.min()),
        "image_mean_abs_diff": float(np.mean(diffs)),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", default="plain,varied,pets-s7@78")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--step", type=int, default=5)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    res = [agreement(k, a.frames, a.step) for k in a.scenes.split(",")]
    text = json.dumps(res, indent=2)
    print(text)
    if a.json:
        a.json.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
