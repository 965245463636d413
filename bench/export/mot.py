"""``vigil export DATASET --format mot``: MOTChallenge (MOT17) layout, one sequence per camera.

Layout (``SEQ`` = ``<scenario>-seed<seed>-<camera>``)::

    OUT/SEQ/img1/000001.jpg …      the camera's frames (hard links when possible)
    OUT/SEQ/gt/gt.txt              frame,id,x,y,w,h,consider,class,visibility
    OUT/SEQ/seqinfo.ini            [Sequence] name, imDir, frameRate, seqLength, imWidth,
                                   imHeight, imExt
    OUT/seqmaps/VIGIL-all.txt      TrackEval seqmap: "name" then one sequence per line
    OUT/export.json                what was written and from which dataset

``gt.txt`` rows are the box truth of :mod:`bench.export.boxes` (the scorer's objects):
frame 1-based (dataset frame + 1), box in px in the dataset's 0-based pixel
coordinates (as vigil's own ``tracks.txt``), ``visibility`` = visible fraction.

==========================================  ========  =====  ============================
object                                      consider  class  TrackEval MotChallenge2DBox
==========================================  ========  =====  ============================
person, visible fraction > 0.2              1         1      pedestrian: evaluated
person, visible fraction in (0, 0.2]        0         8      distractor: matched
                                                             hypotheses removed, no FN
luggage on the floor                        0         12     distractor class
                                                             (``reflection``): hypotheses
                                                             on a bag removed, no FN
cyclist (rider and bicycle, ``bicycle``)    0         2      distractor class
                                                             (``person_on_vehicle``)
trolley, pushchair                          0         8      distractor class
==========================================  ========  =====  ============================

Movers: MOT17 labels a cyclist "person on vehicle" (2), a distractor class of TrackEval's
MOT17 preprocessing; its "bicycle" (4) and "non_mot_vehicle" (6) classes are *not*
distractors there (TrackEval 1.3.0 ``MotChallenge2DBox``: distractors 2, 7, 8, 12; 6 only
for MOT20), so a tracker box on a class-4 or class-6 object would be a false positive
under TrackEval but not under ``vigil score``. Trolleys and pushchairs therefore take
the generic distractor 8; ``export.json`` lists every mover id with its class
(``movers``), so the class is not lost.

Why distractor and not ``consider 0`` for hardly visible people: TrackEval drops a
``consider 0`` pedestrian from the truth but keeps the hypotheses on it, which then
count as false positives; only a distractor class removes them — the same don't-care
rule ``vigil score`` applies. TrackEval rejects class numbers outside MOT17's 1–13, so
luggage takes distractor class 12; class-agnostic tracker files (vigil's own
``tracks.txt`` boxes bags too) are then neither rewarded nor penalised for bags in the
person (pedestrian) evaluation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from bench.export._common import FrameLinker, sequence_name
from bench.export.boxes import BoxTruth, box_truth
from bench.result_files import MOT_LUGGAGE_CLASS, MOT_PERSON_CLASS
from bench.truth import DEFAULT_MIN_VISIBLE
from contracts import paths, progress

__all__ = [
    "CLASS_DISTRACTOR",
    "CLASS_LUGGAGE",
    "CLASS_PEDESTRIAN",
    "SEQMAP",
    "export_mot",
    "gt_rows",
]

#: MOT17 classes of the gt.txt rows; a results file's class column is read with the same
#: numbers (:mod:`bench.result_files`)
CLASS_PEDESTRIAN = MOT_PERSON_CLASS
CLASS_DISTRACTOR = 8
CLASS_LUGGAGE = MOT_LUGGAGE_CLASS
#: MOT17 class of each mover class (module docstring: distractor classes of TrackEval)
CLASS_PERSON_ON_VEHICLE = 2
MOVER_MOT_CLASS = {
    "bicycle": CLASS_PERSON_ON_VEHICLE,
    "trolley": CLASS_DISTRACTOR,
    "pushchair": CLASS_DISTRACTOR,
}
#: seqmap path inside the export (TrackEval: BENCHMARK=VIGIL, SPLIT_TO_EVAL=all)
SEQMAP = "seqmaps/VIGIL-all.txt"


def gt_rows(truth: BoxTruth, boxes: str = "visible") -> np.ndarray:
    """(N, 9) float64 MOT17 gt rows (frame 1-based, id, x, y, w, h, consider, class,
    visibility) of ``truth``, sorted by (frame, id); ``boxes``: "visible" or "full"."""
    box = truth.visible if boxes == "visible" else truth.full
    person = truth.type == "person"
    cls = np.where(
        person, np.where(truth.ignore, CLASS_DISTRACTOR, CLASS_PEDESTRIAN), CLASS_LUGGAGE
    )
    for kind, number in MOVER_MOT_CLASS.items():
        cls = np.where(truth.type == kind, number, cls)
    consider = (cls == CLASS_PEDESTRIAN).astype(np.float64)
    return np.column_stack(
        [truth.frame + 1, truth.id, box, consider, cls, truth.visible_fraction]
    ).astype(np.float64)


def _format_gt(rows: np.ndarray) -> str:
    """gt.txt text: integers for frame, id, consider and class; boxes and visibility with
    9 significant digits (exact for the float32 / integer values they come from)."""
    lines = [
        f"{int(r[0])},{int(r[1])},{r[2]:.9g},{r[3]:.9g},{r[4]:.9g},{r[5]:.9g},"
        f"{int(r[6])},{int(r[7])},{r[8]:.9g}"
        for r in rows.tolist()
    ]
    return "\n".join(lines) + ("\n" if lines else "")


def seqinfo_ini(name: str, cam: dict[str, Any]) -> str:
    """``seqinfo.ini`` text of a camera sequence (frameRate in frames/s, sizes in px)."""
    fps = float(cam.get("fps", 25.0))
    rate = int(fps) if fps == int(fps) else fps
    return (
        "[Sequence]\n"
        f"name={name}\nimDir=img1\nframeRate={rate}\nseqLength={int(cam['frames'])}\n"
        f"imWidth={int(cam['width'])}\nimHeight={int(cam['height'])}\nimExt=.jpg\n"
    )


def _link_frames(dataset: Path, cam: dict[str, Any], dst: Path, linker: FrameLinker) -> None:
    """Frame ``k`` (``frames/%06d.jpg``, 0-based) becomes ``img1/%06d.jpg`` of ``k + 1``."""
    dst.mkdir(parents=True)
    n = int(cam["frames"])
    for k in progress.iterate(range(n), f"frames {cam['name']}", n, "frame"):
        linker.place(dataset / paths.frame(cam["name"], k), dst / paths.frame_name(k + 1))


def export_mot(
    dataset: Path,
    manifest: dict[str, Any],
    cameras: list[dict[str, Any]],
    tmp: Path,
    boxes: str = "visible",
    min_visible: float = DEFAULT_MIN_VISIBLE,
) -> dict[str, Any]:
    """Write the MOTChallenge export of ``cameras`` into ``tmp`` (the staging directory).

    Returns:
        The ``export.json`` body: per sequence its camera, frames and gt row counts per
        class; how frames were placed (hard links or copies).
    """
    linker = FrameLinker(dataset)
    seqs: dict[str, Any] = {}
    movers: dict[int, str] = {}
    for cam in cameras:
        truth = box_truth(dataset, cam["name"], min_visible)  # fails before any frame
        name = sequence_name(manifest, cam["name"])
        rows = gt_rows(truth, boxes)
        (tmp / name / "gt").mkdir(parents=True)
        (tmp / name / "gt" / "gt.txt").write_text(_format_gt(rows))
        (tmp / name / "seqinfo.ini").write_text(seqinfo_ini(name, cam))
        _link_frames(dataset, cam, tmp / name / "img1", linker)
        cls = rows[:, 7].astype(int) if len(rows) else np.zeros(0, int)
        mover = np.isin(truth.type, list(MOVER_MOT_CLASS))
        movers.update(
            {int(i): str(k) for i, k in zip(truth.id[mover], truth.type[mover], strict=True)}
        )
        seqs[name] = {
            "camera": cam["name"],
            "frames": int(cam["frames"]),
            "gt_rows": {
                "pedestrian (1)": int((cls == CLASS_PEDESTRIAN).sum()),
                "distractor person (8)": int(((cls == CLASS_DISTRACTOR) & ~mover).sum()),
                "luggage (12)": int((cls == CLASS_LUGGAGE).sum()),
            },
        }
        for kind, number in MOVER_MOT_CLASS.items():
            n = int((truth.type == kind).sum())
            if n:
                seqs[name]["gt_rows"][f"{kind} ({number})"] = n
    seqmap = tmp / SEQMAP
    seqmap.parent.mkdir(parents=True)
    seqmap.write_text("name\n" + "".join(f"{s}\n" for s in seqs))
    doc = {
        "sequences": seqs,
        "boxes": boxes,
        "min_visible_fraction": min_visible,
        "classes": {"pedestrian": CLASS_PEDESTRIAN, "distractor_person": CLASS_DISTRACTOR,
                    "luggage": CLASS_LUGGAGE},
        "seqmap": SEQMAP,
        "frames": linker.summary(),
    }  # fmt: skip
    if movers:
        doc["classes"].update({k: v for k, v in MOVER_MOT_CLASS.items()})
        doc["movers"] = {str(i): movers[i] for i in sorted(movers)}
    return doc
