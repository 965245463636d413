"""Procedural clothing textures and texture coordinates for the varied look.

Each person of the ``varied`` style gets one texture atlas: :data:`N_BANDS` bands stacked
vertically, one per material (top, bottom, skin, hair, shoes, accessory), each
``BAND_V`` rows × ``BAND_U`` columns. A band row is a length along the part's own axis
(``BAND_LEN_M`` metres over the band), a column a length around it: the band's width is
one turn of a part of circumference ``WRAP_M`` m, and a part of circumference ``c`` wraps
the band ``max(1, round(c / WRAP_M))`` times, so a pattern's period in metres is about
the same on a torso and an arm and the seam is invisible (patterns are periodic over the
band's width).

Texture coordinates (:func:`part_uv`) are cylindrical about the part's z axis: ``u`` the
angle (× the wrap count, in band widths; the sampler repeats), ``v`` the height along the
axis. Triangles that straddle the seam get duplicated vertices with ``u`` + wraps.

Everything is drawn from the person's own generator (:func:`scenarios.appearance.look_rng`),
never from global state. Images: (rows, cols, 3) uint8 RGB, row 0 at ``v = 0``.
"""

from __future__ import annotations

import math

import numpy as np

from scenarios.appearance import Appearance, Pattern

#: bands of the atlas, in order
BANDS = ("top", "bottom", "skin", "hair", "shoes", "accessory")
N_BANDS = len(BANDS)
BAND_V = 128  # rows per band
BAND_U = 64  # columns
BAND_LEN_M = 0.8  # metres along a part's axis over one band
WRAP_M = 0.25  # metres around a part over one band width
#: the band of each body part
PART_BAND = {
    "pelvis": "bottom",
    "torso": "top",
    "neck": "skin",
    "head": "skin",
    "hair": "hair",
    "thigh_l": "bottom",
    "thigh_r": "bottom",
    "shin_l": "bottom",
    "shin_r": "bottom",
    "foot_l": "shoes",
    "foot_r": "shoes",
    "upper_arm_l": "top",
    "upper_arm_r": "top",
    "forearm_l": "skin",
    "forearm_r": "skin",
}


def band_of(part_name: str) -> int:
    """Index in :data:`BANDS` of a part (an accessory's name is not a body part)."""
    return BANDS.index(PART_BAND.get(part_name, "accessory"))


def _grid() -> tuple[np.ndarray, np.ndarray]:
    """Metric coordinates of a band's texel centres: ``(v_m, u_m)`` each (BAND_V, BAND_U)."""
    v = (np.arange(BAND_V) + 0.5) * BAND_LEN_M / BAND_V
    u = (np.arange(BAND_U) + 0.5) * WRAP_M / BAND_U
    return np.meshgrid(v, u, indexing="ij")


def _wrap_period(p: float) -> float:
    """The period nearest ``p`` (m) that divides the band width :data:`WRAP_M`."""
    return WRAP_M / max(1, round(WRAP_M / p))


def pattern_band(base: tuple[int, int, int], pat: Pattern | None, rng: np.random.Generator):
    """One clothing band (BAND_V, BAND_U, 3) uint8: ``base`` colour with pattern ``pat``
    (None = plain), plus a faint fabric grain (± 4 %)."""
    vm, um = _grid()
    second = np.zeros(vm.shape, bool)
    if pat is not None:
        p = pat.period_m
        if pat.kind == "stripes":
            second = (vm / p) % 1.0 < 0.5
        elif pat.kind == "vstripes":
            second = (um / _wrap_period(p)) % 1.0 < 0.5
        elif pat.kind == "checks":  # an even number of squares around: no seam
            pu = _wrap_period(2 * p) / 2
            second = (np.floor(vm / p) + np.floor(um / pu)) % 2 == 1
        elif pat.kind == "print":
            pu = _wrap_period(p)
            nv, nu = math.ceil(BAND_LEN_M / p), round(WRAP_M / pu)
            cv = (np.arange(nv)[:, None] + 0.5 + rng.uniform(-0.3, 0.3, (nv, nu))) * p
            cu = (np.arange(nu)[None, :] + 0.5 + rng.uniform(-0.3, 0.3, (nv, nu))) * pu
            r = 0.22 * min(p, pu)
            for a, b in zip(cv.ravel(), cu.ravel(), strict=True):
                du = np.abs(um - b)
                du = np.minimum(du, WRAP_M - du)  # periodic around the part
                second |= (vm - a) ** 2 + du**2 < r * r
    img = np.where(second[:, :, None], np.asarray(pat.second if pat else base), np.asarray(base))
    grain = 1.0 + rng.uniform(-0.04, 0.04, vm.shape)
    return np.clip(img * grain[:, :, None], 0, 255).astype(np.uint8)


def atlas(a: Appearance, rng: np.random.Generator) -> np.ndarray:
    """The person's texture atlas (N_BANDS × BAND_V, BAND_U, 3) uint8 (see the module)."""
    bands = [
        pattern_band(a.shirt, a.top, rng),
        pattern_band(a.trousers, a.bottom, rng),
        pattern_band(a.skin, None, rng),
        _hair_band(a.hair, rng),
        pattern_band((30, 28, 26), None, rng),
        pattern_band(a.accessory_color, None, rng),
    ]
    return np.concatenate(bands, axis=0)


def _hair_band(color: tuple[int, int, int], rng: np.random.Generator) -> np.ndarray:
    """Hair: strands along the axis (per-column brightness ± 15 %) with fine grain."""
    strands = rng.uniform(0.85, 1.15, (1, BAND_U))
    grain = rng.uniform(0.95, 1.05, (BAND_V, BAND_U))
    img = np.asarray(color, float)[None, None, :] * (strands * grain)[:, :, None]
    return np.clip(img, 0, 255).astype(np.uint8)


def part_uv(
    vertices: np.ndarray, faces: np.ndarray, band: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cylindrical texture coordinates of a part mesh in its own frame.

    Args:
        vertices: (V, 3) part-frame vertices, m; faces: (F, 3) vertex indices.
        band: the atlas band (:data:`BANDS` index).

    Returns:
        ``(index, uv, faces)``: the source vertex of every output vertex (V', ) (V' ≥ V:
        seam vertices are duplicated), their texture coordinates (V', 2) float32 and the
        re-indexed faces (F, 3).
    """
    x, y, z = vertices[:, 0], vertices[:, 1], vertices[:, 2]
    r = np.hypot(x, y)
    circumference = 2 * math.pi * float(r.max()) if len(r) else 0.0
    wraps = max(1, round(circumference / WRAP_M))
    u = (np.arctan2(y, x) / (2 * math.pi)) % 1.0 * wraps
    vm = np.clip(z - z.min(), 0.0, BAND_LEN_M)
    margin = 1.0 / BAND_V
    v = (band + margin + (vm / BAND_LEN_M) * (1 - 2 * margin)) / N_BANDS
    index = list(range(len(vertices)))
    uu = list(u)
    faces = np.array(faces, copy=True)
    dup: dict[int, int] = {}
    for f in np.nonzero(np.ptp(u[faces], axis=1) > wraps / 2)[0]:
        for k in range(3):
            i = int(faces[f, k])
            if u[i] < wraps / 2:
                if i not in dup:
                    dup[i] = len(index)
                    index.append(i)
                    uu.append(u[i] + wraps)
                faces[f, k] = dup[i]
    idx = np.asarray(index)
    uv = np.stack([np.asarray(uu), v[idx]], axis=1).astype(np.float32)
    return idx, uv, faces
