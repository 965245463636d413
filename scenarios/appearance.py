"""People's appearance: clothing and skin colours, height and build, drawn from a seed.

Shared by the population generators (:mod:`scenarios.population`, which fix a generated
person's look in the spec) and the simulator (:mod:`sim.mannequin` builds the body from
it, :mod:`sim.simulate` draws the look of every declared actor). Colours are RGB 0–255,
height in metres, build a width scale (1 = average).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Appearance:
    """Clothing and skin colours (RGB 0–255), height (m) and build (width scale)."""

    shirt: tuple[int, int, int]
    trousers: tuple[int, int, int]
    skin: tuple[int, int, int]
    hair: tuple[int, int, int]
    height: float
    build: float

    def to_dict(self) -> dict[str, object]:
        return {
            "shirt": list(self.shirt),
            "trousers": list(self.trousers),
            "skin": list(self.skin),
            "hair": list(self.hair),
            "height": round(self.height, 4),
            "build": round(self.build, 4),
        }


_SHIRTS = [
    (30, 40, 90),
    (150, 30, 30),
    (40, 110, 60),
    (200, 190, 170),
    (60, 60, 60),
    (230, 230, 225),
    (120, 80, 140),
    (200, 140, 40),
    (40, 120, 160),
    (90, 60, 40),
]
_TROUSERS = [
    (35, 35, 45),
    (60, 70, 110),
    (110, 100, 80),
    (25, 25, 25),
    (80, 80, 85),
    (140, 120, 90),
]
_SKINS = [(236, 200, 170), (210, 165, 130), (170, 120, 85), (120, 80, 55), (245, 215, 190)]
_HAIRS = [(30, 25, 20), (80, 55, 30), (160, 130, 80), (120, 120, 120), (20, 20, 20)]


def random_appearance(
    rng: np.random.Generator,
    spec: object | None = None,
    height: float | None = None,
    build: float | None = None,
) -> Appearance:
    """Draw an appearance, keeping any colour fixed by ``spec`` (a spec ``Appearance``)."""

    def pick(options: list[tuple[int, int, int]], fixed: object) -> tuple[int, int, int]:
        base = options[int(rng.integers(len(options)))]
        jitter = rng.integers(-12, 13, 3)
        drawn = tuple(int(np.clip(c + j, 0, 255)) for c, j in zip(base, jitter, strict=True))
        return tuple(int(c) for c in fixed) if fixed is not None else drawn  # type: ignore[return-value]

    shirt = pick(_SHIRTS, getattr(spec, "shirt", None))
    trousers = pick(_TROUSERS, getattr(spec, "trousers", None))
    skin = pick(_SKINS, getattr(spec, "skin", None))
    hair = pick(_HAIRS, getattr(spec, "hair", None))
    h = float(np.clip(rng.normal(1.74, 0.08), 1.55, 1.95))
    b = float(np.clip(rng.normal(1.0, 0.08), 0.85, 1.2))
    return Appearance(
        shirt,
        trousers,
        skin,
        hair,
        height if height is not None else h,
        build if build is not None else b,
    )
