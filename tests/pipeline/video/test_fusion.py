"""Multi-view fusion of ground tracks: closed-form cases on straight-line tracks."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.events.tracks import GroundTracks
from pipeline.video.fusion import FusionConfig, fuse_ground_tracks


def tracks(*rows: tuple[int, str, int, int, tuple[float, float], tuple[float, float]]):
    """GroundTracks of straight walks: (id, kind, first frame, last frame, start, velocity
    per frame)."""
    cols: dict[str, list] = {k: [] for k in ("frame", "id", "kind", "x", "y")}
    for tid, kind, f0, f1, (x0, y0), (vx, vy) in rows:
        f = np.arange(f0, f1 + 1)
        cols["frame"].extend(f.tolist())
        cols["id"].extend([tid] * f.size)
        cols["kind"].extend([kind] * f.size)
        cols["x"].extend((x0 + vx * (f - f0)).tolist())
        cols["y"].extend((y0 + vy * (f - f0)).tolist())
    frame = np.asarray(cols["frame"], dtype=np.int64)
    return GroundTracks(frame, frame / 25.0, np.asarray(cols["id"]), np.asarray(cols["kind"]),
                        np.asarray(cols["x"], float), np.asarray(cols["y"], float))  # fmt: skip


def by_id(g: GroundTracks) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    return {
        int(i): (g.frame[g.id == i], np.stack([g.x[g.id == i], g.y[g.id == i]], 1))
        for i in np.unique(g.id)
    }


def test_single_camera_returns_its_tracks() -> None:
    ref = tracks((7, "human", 0, 49, (0, 0), (0.05, 0)), (9, "luggage", 20, 80, (1, 1), (0, 0)))
    out, rep = fuse_ground_tracks({"cam3": ref}, "cam3")
    got = by_id(out)
    assert len(got) == 2 and rep.groups == 2 and rep.multi_view == 0
    f, xy = got[1]  # the person starts first
    assert f.tolist() == list(range(50)) and np.allclose(xy[:, 0], 0.05 * f)
    assert set(out.kind[out.id == 2]) == {"luggage"}


def test_hidden_person_recovered_from_two_other_views() -> None:
    """The reference sees person A; cam1 and cam2 see A (0.3 m off) and B, whom the
    reference never sees: the fusion returns 2 persons, A on the reference's positions."""
    ref = tracks((1, "human", 0, 99, (0, 0), (0.02, 0)))
    c1 = tracks((5, "human", 0, 99, (0.3, 0), (0.02, 0)), (6, "human", 10, 99, (0, 3), (0, 0)))
    c2 = tracks((8, "human", 0, 99, (0, 0.3), (0.02, 0)), (4, "human", 0, 90, (0.2, 3), (0, 0)))
    out, rep = fuse_ground_tracks({"cam3": ref, "cam1": c1, "cam2": c2}, "cam3")
    got = by_id(out)
    assert len(got) == 2 and rep.unseen_by_reference == 1 and rep.multi_view == 2
    fa, xa = got[1]  # A first (frame 0); B from frame 0 too, tie broken by (camera, id)
    assert fa.tolist() == list(range(100)) and np.allclose(xa, np.stack([0.02 * fa, 0 * fa], 1))
    fb, xb = got[2]
    # B: cam2 alone on 0–9 (offset 0: no frame shared with the reference), then the mean
    assert fb.tolist() == list(range(100))
    assert np.allclose(xb[:10], [0.2, 3]) and np.allclose(xb[20], [0.1, 3])


def test_single_view_object_needs_min_views() -> None:
    ref = tracks((1, "human", 0, 49, (0, 0), (0, 0)))
    c1 = tracks((2, "human", 0, 49, (5, 5), (0, 0)))
    out, rep = fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3")
    assert np.unique(out.id).tolist() == [1] and rep.dropped_single_view == 1
    out1, _ = fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3", FusionConfig(min_views=1))
    assert np.unique(out1.id).size == 2


def test_offset_correction_where_reference_loses_the_person() -> None:
    """The reference sees frames 0–49, cam1 (biased +0.4 m in x) sees 0–99: on 50–99 the
    fused track is cam1's minus its median bias, so it continues without a jump."""
    ref = tracks((1, "human", 0, 49, (0, 0), (0.02, 0)))
    c1 = tracks((3, "human", 0, 99, (0.4, 0), (0.02, 0)))
    out, _ = fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3")
    f, xy = by_id(out)[1]
    assert f.tolist() == list(range(100))
    assert np.allclose(xy[:, 0], 0.02 * f) and np.allclose(xy[:, 1], 0)


def test_two_tracks_of_one_camera_never_merge_while_both_live() -> None:
    """Two reference persons 0.5 m apart, one cam1 track between them: the cam1 track
    joins the nearer one; the two reference tracks stay two persons."""
    ref = tracks((1, "human", 0, 49, (0, 0), (0, 0)), (2, "human", 0, 49, (0.5, 0), (0, 0)))
    c1 = tracks((3, "human", 0, 49, (0.1, 0), (0, 0)))
    out, rep = fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3")
    assert np.unique(out.id).size == 2 and rep.multi_view == 1


def test_reference_fragments_joined_through_another_view() -> None:
    """The reference loses the person on frames 40–59 (two fragments); cam1 follows them
    all along: one fused person."""
    ref = tracks((1, "human", 0, 39, (0, 0), (0.02, 0)), (2, "human", 60, 99, (1.2, 0), (0.02, 0)))
    c1 = tracks((3, "human", 0, 99, (0, 0), (0.02, 0)))
    out, _ = fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3")
    assert np.unique(out.id).tolist() == [1]


def test_far_tracks_are_not_associated() -> None:
    ref = tracks((1, "human", 0, 49, (0, 0), (0, 0)))
    c1 = tracks((2, "human", 0, 49, (1.5, 0), (0, 0)))
    c2 = tracks((3, "human", 0, 49, (1.5, 0.1), (0, 0)))
    out, rep = fuse_ground_tracks({"cam3": ref, "cam1": c1, "cam2": c2}, "cam3")
    assert np.unique(out.id).size == 2 and rep.unseen_by_reference == 1


def test_other_views_luggage_ignored_by_default() -> None:
    ref = tracks((1, "luggage", 0, 49, (0, 0), (0, 0)))
    c1 = tracks((2, "luggage", 0, 49, (3, 0), (0, 0)))
    c2 = tracks((3, "luggage", 0, 49, (3, 0.1), (0, 0)))
    out, _ = fuse_ground_tracks({"cam3": ref, "cam1": c1, "cam2": c2}, "cam3")
    assert np.unique(out.id).size == 1
    cfg = FusionConfig(luggage="fused")
    out2, _ = fuse_ground_tracks({"cam3": ref, "cam1": c1, "cam2": c2}, "cam3", cfg)
    assert np.unique(out2.id).size == 2


def test_bad_reference_raises() -> None:
    with pytest.raises(ValueError, match="reference camera"):
        fuse_ground_tracks({"cam1": tracks()}, "cam3")


def test_another_views_jump_after_the_reference_lost_the_person_is_dropped() -> None:
    """The reference sees A on frames 0-49; cam1 follows A on 0-79 and then, on frames
    100-104, has the person 10 m back (its track slid onto someone else): faster than
    ``max_speed_mps``, so those frames are left out; frames 50-79 are kept."""
    ref = tracks((1, "human", 0, 49, (0, 0), (0.04, 0)))
    c1 = tracks((5, "human", 0, 79, (0.2, 0), (0.04, 0)))
    jump = tracks((5, "human", 100, 104, (-7.0, 0), (0, 0)))
    c1 = GroundTracks(*(np.concatenate([getattr(c1, k), getattr(jump, k)])
                        for k in ("frame", "t", "id", "kind", "x", "y")))  # fmt: skip
    out, _ = fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3")
    ((f, xy),) = by_id(out).values()
    assert f.tolist() == list(range(80))
    assert np.allclose(xy[50:, 0], 0.04 * np.arange(50, 80))  # cam1 corrected by its offset
    slow = FusionConfig(enabled=True, max_speed_mps=100.0)
    ((f, _),) = by_id(fuse_ground_tracks({"cam3": ref, "cam1": c1}, "cam3", slow)[0]).values()
    assert f.tolist() == [*range(80), *range(100, 105)]
