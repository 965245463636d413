"""Procedural clothing textures: closed-form periods, seams, determinism."""

from __future__ import annotations

import numpy as np

from scenarios.appearance import Appearance, Pattern
from sim import texture as tx

BASE, SECOND = (200, 40, 40), (20, 20, 200)


def _is_second(band: np.ndarray) -> np.ndarray:
    """(rows, cols) bool: the texel is nearer the second colour than the base one."""
    d2 = np.abs(band.astype(int) - SECOND).sum(2)
    d1 = np.abs(band.astype(int) - BASE).sum(2)
    return d2 < d1


def test_stripes_have_the_expected_period():
    period = 0.1  # m: 16 rows of 0.8 m / 128
    band = tx.pattern_band(BASE, Pattern("stripes", SECOND, period), np.random.default_rng(0))
    rows = _is_second(band)[:, 0]
    per_row = tx.BAND_LEN_M / tx.BAND_V
    expected = ((np.arange(tx.BAND_V) + 0.5) * per_row / period) % 1.0 < 0.5
    assert (rows == expected).all()
    assert rows[:8].all() and not rows[8:16].any()
    assert (_is_second(band) == rows[:, None]).all()  # horizontal: constant along a row


def test_vertical_stripes_and_checks_are_seamless_around_the_part():
    """Periodic over the band's width (a whole number of periods): the seam is invisible."""
    per_col = tx.WRAP_M / tx.BAND_U
    for kind, full in (("vstripes", tx._wrap_period(0.07)), ("checks", tx._wrap_period(0.14))):
        band = tx.pattern_band(BASE, Pattern(kind, SECOND, 0.07), np.random.default_rng(1))
        s = _is_second(band)
        cols = round(full / per_col)
        assert abs(tx.WRAP_M / full - round(tx.WRAP_M / full)) < 1e-12
        assert (np.roll(s, cols, axis=1) == s).all()
        assert (np.roll(s, cols // 2, axis=1) != s).any()  # and not trivially constant
        # seamless: the first column continues the last one's period
        assert (s[:, 0] == s[:, cols]).all()
    checks = _is_second(band)
    rows = round(0.07 / (tx.BAND_LEN_M / tx.BAND_V) * 1e6) / 1e6
    assert rows > 1 and (checks[0] != checks[int(np.ceil(rows))]).all()


def test_plain_band_is_the_base_colour_within_the_grain():
    band = tx.pattern_band(BASE, None, np.random.default_rng(3)).astype(int)
    assert (np.abs(band - BASE) <= np.ceil(0.04 * np.asarray(BASE)) + 1).all()


def test_atlas_is_seeded():
    a = Appearance((30, 40, 90), (35, 35, 45), (200, 160, 120), (30, 25, 20), 1.7, 1.0,
                   top=Pattern("print", (240, 240, 235), 0.06), varied=True)  # fmt: skip
    one = tx.atlas(a, np.random.default_rng([5, 1]))
    assert one.shape == (tx.N_BANDS * tx.BAND_V, tx.BAND_U, 3) and one.dtype == np.uint8
    assert one.tobytes() == tx.atlas(a, np.random.default_rng([5, 1])).tobytes()
    assert one.tobytes() != tx.atlas(a, np.random.default_rng([6, 1])).tobytes()


def test_seam_faces_never_span_half_a_wrap():
    import trimesh

    m = trimesh.creation.capsule(height=0.4, radius=0.06, count=[10, 10])
    idx, uv, faces = tx.part_uv(np.asarray(m.vertices), np.asarray(m.faces), tx.band_of("torso"))
    assert len(idx) > len(m.vertices)  # the seam was split
    wraps = max(1, round(2 * np.pi * 0.06 / tx.WRAP_M))
    assert (np.ptp(uv[faces, 0], axis=1) <= wraps / 2).all()
    # every output vertex is a copy of its source: same position
    assert np.allclose(np.asarray(m.vertices)[idx][faces], np.asarray(m.vertices)[idx[faces]])
    band = tx.band_of("torso")
    assert ((uv[:, 1] >= band / tx.N_BANDS) & (uv[:, 1] <= (band + 1) / tx.N_BANDS)).all()
