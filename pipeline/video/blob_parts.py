"""The separate blobs inside a merged blob track, followed over time as piece tracks.

The blob tracker joins every blob that overlaps an object's predicted box into that
object as long as their union stays within its merge guard (paper §2.1, case 4). When a
carrier sets his bag down and stays near it — he sits down a step away, his upright
blob and the bag's now two blobs inside the box he had when walking in with it — the bag
never leaves his track: the track's box is the union of his pieces and the bag, static
and person-sized, so no static, bag-sized stretch is ever found (held-out pets-seated
seeds 6 and 8: the owner's track covers him and the bag for 2,400 frames).

:attr:`~pipeline.video.blob_tracker.BlobTracker.parts` records, in every merge update,
the boxes of the blobs the track joined. :func:`part_chains` links them frame to frame
(IoU with the chain's last box at least ``min_iou``, at most ``max_gap`` frames later,
greedily by IoU) into piece tracks, which the luggage classification tests like blob
tracks of their own: a static, bag-sized piece that no other piece stacks with into a
person (:mod:`pipeline.video.still_person`) is a bag. Boxes are (x, y, w, h) px.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from pipeline.video.boxes import Box, iou_matrix

__all__ = ["part_chains", "union_without"]


def part_chains(
    parts: Mapping[int, Sequence[Box]], min_iou: float, max_gap: int
) -> list[dict[int, Box]]:
    """Piece tracks {frame: box} of one blob track's merge parts ``parts`` {frame: boxes}.

    Frames in increasing order; each part continues the open chain (last frame at most
    ``max_gap`` frames before) whose last box it overlaps most, IoU ≥ ``min_iou``, each
    chain at most once per frame (pairs greedily by decreasing IoU, ties by chain then
    part order); a part that continues none starts a chain. Chains in order of their first
    frame (then of the part's position)."""
    chains: list[dict[int, Box]] = []
    last: list[int] = []
    for f in sorted(parts):
        boxes = [tuple(float(v) for v in b) for b in parts[f]]
        live = [k for k, g in enumerate(last) if f - g <= max_gap + 1]
        taken: set[int] = set()
        if live and boxes:
            iou = iou_matrix(boxes, [chains[k][last[k]] for k in live])
            pairs = np.argwhere(iou >= min_iou)
            order = sorted((-float(iou[i, j]), int(j), int(i)) for i, j in pairs)
            used: set[int] = set()
            for _, j, i in order:
                if i in taken or j in used:
                    continue
                k = live[j]
                chains[k][int(f)] = boxes[i]  # type: ignore[assignment]
                last[k] = int(f)
                taken.add(i)
                used.add(j)
        for i, b in enumerate(boxes):
            if i not in taken:
                chains.append({int(f): b})  # type: ignore[dict-item]
                last.append(int(f))
    return chains


def union_without(boxes: Sequence[Box], drop: Box) -> Box | None:
    """The bounding box of ``boxes`` without the one equal to ``drop`` (the first such),
    or None when nothing is left."""
    rest = list(boxes)
    for k, b in enumerate(rest):
        if np.allclose(b, drop):
            del rest[k]
            break
    if not rest:
        return None
    a = np.asarray(rest, dtype=float)
    x0, y0 = a[:, 0].min(), a[:, 1].min()
    x1, y1 = (a[:, 0] + a[:, 2]).max(), (a[:, 1] + a[:, 3]).max()
    return (float(x0), float(y0), float(x1 - x0), float(y1 - y0))
