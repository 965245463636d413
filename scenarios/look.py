"""The ``look`` knob: the varied look of a scene at one strength, for suites and variants.

``apply_look(d, level)`` edits a spec mapping ``d`` (as :func:`scenarios.spec.spec_to_dict`
gives it) in place: ``level`` 0 leaves it alone (the plain look of earlier sessions);
``level`` > 0 turns on the varied appearance, the spec's ``pets`` scene dressing if it
has one (the concourse's glass, balustrade, signs, bins and ticket machines), exposure /
white-balance drift (± 8 % and ± 4 % per unit of level), camera jitter (1 px per unit)
and two sunlight patches on the floor (where the floor has room for them). Helper
``validity`` registers it as the ``look`` knob of :mod:`bench.variants` (range 0–3).
"""

from __future__ import annotations

from typing import Any

#: sunlight patches of the knob as fractions of the floor: (x0, y0, x1, y1) in [0, 1]
SUN_FRACTIONS = ((0.125, 0.425, 0.25, 0.5), (0.29, 0.79, 0.42, 0.85))


def apply_look(d: dict[str, Any], level: float, _rng: Any = None) -> None:
    """See the module docstring; ``_rng`` is unused (the knob draws nothing itself: each
    person's look and every drift are seeded from the scenario seed)."""
    if level <= 0:
        return
    d["appearance"] = {**d.get("appearance", {}), "style": "varied"}
    scene = dict(d.get("scene") or {})
    if "pets" in (scene.get("dressings") or {}):
        scene["dressing"] = "pets"
    scene["camera_jitter_px"] = round(1.0 * level, 4)
    d["scene"] = scene
    light = dict(d.get("lighting") or {})
    light["drift"] = {
        "exposure": min(0.5, 0.08 * level),
        "white_balance": min(0.3, 0.04 * level),
        "period_s": 40.0,
    }
    f = d["environment"]["floor"]
    w, h = f["x_max"] - f["x_min"], f["y_max"] - f["y_min"]
    light["sun_patches"] = [
        {
            "area": [
                f["x_min"] + a * w,
                f["y_min"] + b * h,
                f["x_min"] + c * w,
                f["y_min"] + e * h,
            ],
            "strength": min(1.5, 0.45 * level),
            "flicker": 0.6,
            "period_s": 25.0 + 6 * k,
        }
        for k, (a, b, c, e) in enumerate(SUN_FRACTIONS)
    ]
    d["lighting"] = light
