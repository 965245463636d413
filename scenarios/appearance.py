"""People's appearance: clothing and skin colours, height and build, drawn from a seed.

Two styles (the spec's ``appearance.style``): ``plain`` single-colour clothes (every
earlier session's look, kept byte for byte) and ``varied`` (:func:`vary`): clothing
patterns (stripes, checks, prints; drawn as textures by :mod:`sim.texture`), a continuous
range of skin tones, hair styles, body shapes (shoulder width, girth) and a bag of
the person's own (hand bag, shoulder bag or rucksack, part of the person's body and mask).

Shared by the population generators (:mod:`scenarios.population`, which fix a generated
person's look in the spec) and the simulator (:mod:`sim.mannequin` builds the body from
it, :mod:`sim.simulate` draws the look of every declared actor). Colours are RGB 0–255,
height in metres, build a width scale (1 = average).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

RGB = tuple[int, int, int]

#: clothing pattern kinds (see :class:`Pattern`)
PATTERNS = ("plain", "stripes", "vstripes", "checks", "print")
#: hair styles: ``short`` (a cap on the crown), ``long`` (down to the shoulders),
#: ``bald`` (no hair part: the cap takes the skin colour), ``bun`` (a knot at the back)
HAIR_STYLES = ("short", "long", "bald", "bun")
#: a person's own bag: drawn as a part of the body (no luggage object, the person's mask)
ACCESSORIES = ("handbag", "shoulder_bag", "rucksack")


@dataclass(frozen=True)
class Pattern:
    """A clothing pattern: ``kind`` in :data:`PATTERNS`, the ``second`` colour (RGB 0–255)
    of the stripes, checks or print dots, and the pattern's ``period_m`` (m, along the
    body axis for stripes and checks; the spacing of print dots)."""

    kind: str
    second: RGB
    period_m: float

    def to_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "second": list(self.second), "period_m": round(self.period_m, 4)}


@dataclass(frozen=True)
class Appearance:
    """Clothing and skin colours (RGB 0–255), height (m) and build (width scale).

    The remaining fields are the ``varied`` style's (their defaults are the plain
    mannequin): ``top``/``bottom`` clothing patterns (None = plain colour), ``hair_style``
    (:data:`HAIR_STYLES`), ``shoulders`` (width scale of the shoulders and torso),
    ``girth`` (depth scale of torso and pelvis), ``accessory`` (:data:`ACCESSORIES` or
    None) and its colour ``accessory_color``; ``varied`` marks the varied style.
    """

    shirt: RGB
    trousers: RGB
    skin: RGB
    hair: RGB
    height: float
    build: float
    top: Pattern | None = None
    bottom: Pattern | None = None
    hair_style: str = "short"
    shoulders: float = 1.0
    girth: float = 1.0
    accessory: str | None = None
    accessory_color: RGB = (40, 35, 30)
    varied: bool = False

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "shirt": list(self.shirt),
            "trousers": list(self.trousers),
            "skin": list(self.skin),
            "hair": list(self.hair),
            "height": round(self.height, 4),
            "build": round(self.build, 4),
        }
        if self.varied:  # the plain style's truth files stay as they were
            out.update(
                top=self.top.to_dict() if self.top else None,
                bottom=self.bottom.to_dict() if self.bottom else None,
                hair_style=self.hair_style,
                shoulders=round(self.shoulders, 4),
                girth=round(self.girth, 4),
                accessory=self.accessory,
                accessory_color=list(self.accessory_color) if self.accessory else None,
            )
        return out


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


#: skin tones spanning light to dark (RGB); ``vary`` draws between neighbours
_SKIN_RAMP = [
    (250, 224, 200),
    (238, 200, 168),
    (222, 176, 140),
    (196, 148, 108),
    (160, 112, 78),
    (122, 82, 56),
    (88, 58, 40),
    (62, 42, 30),
]
_HAIR_RAMP = [(15, 12, 10), (45, 30, 20), (90, 60, 35), (150, 110, 60), (205, 170, 110),
              (130, 125, 120), (200, 200, 195), (120, 40, 25)]  # fmt: skip
_SECONDS = [(240, 240, 235), (20, 20, 25), (190, 30, 35), (30, 60, 150), (230, 200, 60),
            (60, 140, 80), (250, 150, 160), (120, 120, 125)]  # fmt: skip
_BAGS = [(30, 28, 26), (90, 50, 30), (140, 30, 40), (40, 50, 90), (170, 140, 100),
         (200, 200, 195), (60, 90, 60)]  # fmt: skip


def _between(rng: np.random.Generator, ramp: list[RGB]) -> RGB:
    """A colour on the piecewise-linear ``ramp`` at a uniform position."""
    x = float(rng.uniform(0, len(ramp) - 1))
    i = min(int(x), len(ramp) - 2)
    f = x - i
    a, b = np.asarray(ramp[i], float), np.asarray(ramp[i + 1], float)
    return tuple(int(np.rint(c)) for c in (1 - f) * a + f * b)  # type: ignore[return-value]


def _pattern(
    rng: np.random.Generator, weights: list[float], base: RGB, tonal: bool = False
) -> Pattern | None:
    """A pattern drawn with ``weights`` over :data:`PATTERNS`; ``tonal`` (trousers) makes
    its second colour a darker or lighter shade of ``base`` rather than a contrast."""
    kind = PATTERNS[int(rng.choice(len(PATTERNS), p=np.asarray(weights) / sum(weights)))]
    second = _SECONDS[int(rng.integers(len(_SECONDS)))]
    if tonal:
        f = 0.65 if sum(base) > 240 else 1.6
        second = tuple(int(min(255, c * f + 8)) for c in base)  # type: ignore[assignment]
    elif np.abs(np.subtract(second, base)).sum() < 120:  # keep the pattern visible
        second = tuple(255 - c for c in base)  # type: ignore[assignment]
    period = float(rng.uniform(0.03, 0.12)) if kind != "checks" else float(rng.uniform(0.06, 0.2))
    return None if kind == "plain" else Pattern(kind, second, period)


def vary(
    a: Appearance, rng: np.random.Generator, accessories: float = 0.5, fixed: object = None
) -> Appearance:
    """The ``varied`` style of appearance ``a``: patterns, skin and hair from ramps (a
    colour fixed in the actor's spec, ``fixed``, is kept), hair style, body shape and an
    accessory with probability ``accessories``. ``rng`` is the person's own generator
    (seeded from the scenario seed and the person's id), so one person's look never
    depends on another's."""

    def keep(name: str, drawn: RGB) -> RGB:
        v = getattr(fixed, name, None)
        return tuple(int(c) for c in v) if v is not None else drawn  # type: ignore[return-value]

    skin = keep("skin", _between(rng, _SKIN_RAMP))
    hair = keep("hair", _between(rng, _HAIR_RAMP))
    top = _pattern(rng, [0.35, 0.25, 0.1, 0.15, 0.15], a.shirt)
    bottom = _pattern(rng, [0.8, 0.05, 0.05, 0.1, 0.0], a.trousers, tonal=True)
    style = HAIR_STYLES[int(rng.choice(4, p=[0.45, 0.3, 0.12, 0.13]))]
    acc = ACCESSORIES[int(rng.integers(len(ACCESSORIES)))] if rng.random() < accessories else None
    return replace(
        a,
        skin=skin,
        hair=skin if style == "bald" else hair,
        top=top,
        bottom=bottom,
        hair_style=style,
        shoulders=float(np.clip(rng.normal(1.0, 0.07), 0.85, 1.2)),
        girth=float(np.clip(rng.normal(1.0, 0.12), 0.8, 1.4)),
        accessory=acc,
        accessory_color=_BAGS[int(rng.integers(len(_BAGS)))],
        varied=True,
    )


def look_rng(seed: int, actor_id: int) -> np.random.Generator:
    """The generator of one person's varied look: from the scenario seed and the id only."""
    return np.random.default_rng([int(seed), int(actor_id), 0x100C])
