"""Models of a run directory's files: ``run.json``, ``events.json`` (the event layer's
report, or an external result's), ``timing.json`` and ``scores.json``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from contracts.models.base import Count, Finite, Name, Open, Sha256
from contracts.models.events import EventRecord, EventType

XY = Annotated[list[Finite], Field(min_length=2, max_length=2)]


class FrameGapEntry(Open):
    """A frame the video pipeline could not use."""

    frame: Count = Field(description="0-based frame")
    problem: str = Field(description="missing, corrupt, wrong size …")


class CameraReport(Open):
    """``run.json`` → ``cameras[i]``: what the video pipeline did with one camera."""

    name: Name = Field(description="camera name, as in the manifest")
    frames: Count = Field(description="frames the manifest lists")
    processed: Count = Field(description="frames decoded and tracked")
    gaps: list[FrameGapEntry] = Field(description="unusable frames")
    n_gaps: Count = Field(description="len(gaps)")


class ScanGapEntry(Open):
    """A run of scans the laser pipeline lost."""

    file: str | None = Field(description="chunk file; None when no chunk was readable")
    scans: Annotated[list[int], Field(min_length=2, max_length=2)] | None = Field(
        description="[first, last] scan index (None: no scan)"
    )
    n_scans: Count = Field(description="scans lost")
    t: Annotated[list[Finite], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[t0, t1] s of the lost scans, when known"
    )
    problem: str = Field(description="missing, truncated, corrupt …")


class LaserReport(Open):
    """``run.json`` → ``lasers[i]``: what the laser pipeline did with one laser."""

    name: Name = Field(description="laser name, as in the manifest")
    beams: Count | None = Field(None, description="beams per scan")
    scans: Count | None = Field(None, description="scans the laser's meta.json lists")
    rate_hz: Finite | None = Field(None, description="scans per second")
    used: bool = Field(description="the laser was read and used for tracking")
    gaps: list[ScanGapEntry] | None = Field(description="None: no readable scan at all")


class RunDoc(Open):
    """``run.json``: what ran on what. ``cameras`` for video/oracle runs, ``lasers`` for
    laser runs; ``n_gaps`` counts unusable frames (video) or lost scans (laser)."""

    pipeline: Literal["video", "laser", "oracle"] | str = Field(
        description="video, laser or oracle (truth fed to the event layer)"
    )
    dataset: str = Field(description="absolute path of the dataset the run read")
    scenario: str | None = Field(None, description="from the manifest")
    seed: Count | None = Field(None, description="from the manifest")
    config: dict[str, object] | None = Field(None, description="pipeline parameters used")
    cameras: list[CameraReport] | None = Field(None, description="per camera (video, oracle)")
    ground_camera: Name | None = Field(None, description="camera whose tracks are on the floor")
    tracked_cameras: list[Name] | None = Field(
        None, description="cameras the video pipeline tracked (dataset order)"
    )
    fusion: dict[str, object] | None = Field(
        None,
        description="multi-view fusion of the tracked cameras' ground tracks (null: off): "
        "tracks_in per camera, groups, multi_view, unseen_by_reference, dropped_single_view",
    )
    lasers: list[LaserReport] | None = Field(None, description="per laser (laser)")
    n_gaps: Count = Field(0, description="frames or scans skipped")
    events: dict[str, object] | None = Field(None, description="{n, persons_involved}")
    created: str | None = Field(None, description="local time, %Y-%m-%dT%H:%M:%S%z")
    dataset_manifest_sha256: Sha256 | None = Field(
        None, description="sha256 of the dataset's manifest.json when the run read it"
    )
    dataset_changed_during_run: bool | None = Field(
        None, description="true when the manifest changed while the run read the dataset"
    )


class ReportEvent(EventRecord):
    """An event the event layer reports (ids are pipeline track ids; fields by type as in
    :class:`contracts.models.events.EventRecord`)."""


class ReportLuggage(Open):
    """A bag the event layer found."""

    id: int
    xy: XY | None = Field(None, description="world m")


class EventsReport(Open):
    """``events.json`` / ``events_no_context.json`` of a vigil run, in the shape of
    ``truth/events.json``."""

    events: list[ReportEvent]
    luggage: list[ReportLuggage] = Field(default_factory=list)
    persons_involved: Count = 0


class ExternalEvent(Open):
    """An event of an external result (ids optional; scene event types are matched by
    ``frame`` and ``xy``)."""

    type: EventType = Field(description="event type (as in truth/events.json)")
    frame: Count = Field(description="0-based frame")
    luggage_id: int | None = Field(None, description="the method's id of the bag")
    xy: XY | None = Field(None, description="where it happened, world m (scene event types)")


class ExternalEvents(Open):
    """``OUT/events.json`` of an external result (``vigil score DATASET --events``)."""

    events: list[ExternalEvent]
    luggage: list[ReportLuggage] = Field(default_factory=list)
    persons_involved: Count | None = None


class Timing(Open):
    """``timing.json``: wall time of the run."""

    total_s: Finite = Field(description="s")
    frames: Count | None = Field(None, description="frames (video) or steps (laser) processed")
    frames_per_s: Finite | None = None
    stages_s: dict[str, object] | None = Field(None, description="stage → s")
    stages_ms_per_frame: dict[str, object] | None = Field(None, description="stage → ms/frame")


class TrackingBlock(Open):
    """``scores.json`` → ``tracking``: MOTA, MOTP, IDF1 of the headline view plus
    ``ground``/``image``/``cameras`` blocks (their content belongs to the scorer)."""

    MOTA: float | None = None
    MOTP: float | None = None
    IDF1: float | None = None
    ground: dict[str, object] | None = None
    image: dict[str, object] | None = None
    cameras: dict[str, object] | None = None


class Scores(Open):
    """``scores.json``. Each block is present only when its input was scored.

    Tracking metrics live under ``tracking`` (camera and laser runs alike). Top-level
    ``MOTA`` and ``IDF1`` are kept as copies of ``tracking.MOTA``/``tracking.IDF1`` so
    that older readers keep working; read them with :func:`headline`. Metrics may be
    NaN (JSON ``NaN``) when undefined; blocks other than the ones named are the
    scorer's and are not checked here."""

    scenario: str | None = None
    seed: Count | None = None
    source: str | None = Field(None, description="pipeline that made the run")
    events: dict[str, object] | None = Field(None, description="left-luggage event scores")
    tracking: TrackingBlock | None = None
    MOTA: float | None = Field(None, description="copy of tracking.MOTA (older layout)")
    IDF1: float | None = Field(None, description="copy of tracking.IDF1 (older layout)")
    laser: dict[str, object] | None = Field(None, description="laser scores")
    timing: dict[str, object] | None = None


def headline(scores: dict[str, object], metric: str = "MOTA") -> float | None:
    """``metric`` (MOTA, MOTP, IDF1) of a scores.json document, whichever layout it
    uses: ``tracking.<metric>`` first, then the top-level key."""
    tr = scores.get("tracking")
    if isinstance(tr, dict) and tr.get(metric) is not None:
        return tr[metric]  # type: ignore[no-any-return]
    v = scores.get(metric)
    return v if isinstance(v, int | float) else None
