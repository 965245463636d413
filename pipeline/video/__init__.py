"""Video detection and tracking (left-luggage paper, §2 and the ground-plane mapping of §3.2).

Per-frame flow (frames are (H, W, 3) uint8 BGR, boxes (x, y, w, h) in px)::

    fg     = background.update(frame)                  # ForegroundMask
    blobs  = extractor(fg.mask, frame)                 # list[Blob]
    btrk   = blob_tracker.update(blobs)                # list[BlobTrack]
    dets   = region_detector(frame, [b.box for b in blobs])   # list[Detection]
    htrk   = human_tracker.update(dets, frame, fg_mask=fg.mask)  # list[HumanTrack]

then, over the whole sequence::

    combined = combine_trajectories(human_tracker.history, blob_tracker.history)
    xy = GroundPlaneMapper(calibration).boxes_to_ground(boxes)   # (N, 2) metres
"""

from pipeline.video.background import (
    BackgroundConfig,
    BackgroundModel,
    ForegroundMask,
    MedianBackground,
    Mog2Background,
)
from pipeline.video.blob_tracker import BlobTrack, BlobTracker, BlobTrackerConfig
from pipeline.video.blobs import Blob, BlobExtractor, HistogramSpec
from pipeline.video.combine import (
    CombineConfig,
    CombinedObject,
    CombinedTracks,
    combine_trajectories,
)
from pipeline.video.detector import (
    Detection,
    HogPeopleDetector,
    MultiViewDetector,
    RegionDetector,
)
from pipeline.video.ground_plane import GroundPlaneMapper, box_bottom_centres, smooth_track
from pipeline.video.human_tracker import HumanTrack, HumanTracker, HumanTrackerConfig
from pipeline.video.mot_io import MotRow, read_mot, rows_from_frames, write_mot
from pipeline.video.trajectory import Trajectory

__all__ = [
    "BackgroundConfig",
    "BackgroundModel",
    "Blob",
    "BlobExtractor",
    "BlobTrack",
    "BlobTracker",
    "BlobTrackerConfig",
    "CombineConfig",
    "CombinedObject",
    "CombinedTracks",
    "Detection",
    "ForegroundMask",
    "GroundPlaneMapper",
    "HistogramSpec",
    "HogPeopleDetector",
    "HumanTrack",
    "HumanTracker",
    "HumanTrackerConfig",
    "MedianBackground",
    "Mog2Background",
    "MotRow",
    "MultiViewDetector",
    "RegionDetector",
    "Trajectory",
    "box_bottom_centres",
    "combine_trajectories",
    "read_mot",
    "rows_from_frames",
    "smooth_track",
    "write_mot",
]
