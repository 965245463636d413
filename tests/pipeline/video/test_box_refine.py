"""Snapping detector boxes to the silhouette's vertical extent."""

from __future__ import annotations

import numpy as np

from pipeline.video.box_refine import RefineConfig, refine_to_foreground


def _person_mask(top: int, bottom: int, x0: int = 40, x1: int = 60) -> np.ndarray:
    fg = np.zeros((200, 120), np.uint8)
    fg[top : bottom + 1, x0:x1] = 255
    return fg


def test_box_snaps_to_the_silhouette_top_and_bottom() -> None:
    fg = _person_mask(50, 149)  # a 100 px silhouette, rows 50..149
    fg[100:102] = 0  # a 2-row belt that does not differ from the background
    box = (35.0, 62.0, 30.0, 80.0)  # detector box 12 px low at the top, 8 px short below
    assert refine_to_foreground(box, fg, RefineConfig()) == (35.0, 50.0, 30.0, 100.0)


def test_box_is_kept_when_the_silhouette_is_merged_or_absent() -> None:
    box = (35.0, 62.0, 30.0, 80.0)
    tall = _person_mask(20, 185)  # person + bag below: 166 px > 1.35 × 80
    assert refine_to_foreground(box, tall, RefineConfig()) == box
    empty = np.zeros((200, 120), np.uint8)
    assert refine_to_foreground(box, empty, RefineConfig()) == box
    gap = _person_mask(50, 149)
    gap[95:108] = 0  # centre row (102) is background
    assert refine_to_foreground(box, gap, RefineConfig()) == box
    assert refine_to_foreground(box, _person_mask(50, 149), RefineConfig(enabled=False)) == box


def test_sparse_rows_outside_the_band_do_not_extend_the_box() -> None:
    fg = _person_mask(50, 149)
    fg[150:170, 0:20] = 255  # another object beside, outside the central band
    fg[150:170, 49:50] = 255  # a 1-column sliver in the band: 1/15 < min_row_fill
    box = (35.0, 55.0, 30.0, 90.0)
    assert refine_to_foreground(box, fg, RefineConfig()) == (35.0, 50.0, 30.0, 100.0)
