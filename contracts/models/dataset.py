"""Models of a dataset's own files: ``manifest.json``, ``<cam>/calibration.json``,
``<laser>/meta.json``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from contracts.models.base import Count, Finite, Name, Open, Positive, RelPath

Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Mat3 = Annotated[list[Vec3], Field(min_length=3, max_length=3)]


class CameraSensor(Open):
    """A camera entry of ``manifest.json`` → ``sensors``."""

    name: Name = Field(description="camera name; its files are under `<name>/`")
    type: Literal["camera"]
    width: Annotated[int, Field(gt=0)] = Field(description="image width, px")
    height: Annotated[int, Field(gt=0)] = Field(description="image height, px")
    fps: Positive = Field(description="frames per second")
    frames: Count = Field(description="frames written (0 with --no-render)")
    calibration: RelPath = Field(description="path of its calibration.json")
    streamed: bool = Field(False, description="frames went to a consumer, not into the dataset")
    box_truth: Literal["mask", "projected"] | None = Field(
        None, description="streamed runs: box truth from the instance mask or projected"
    )


class LaserSensor(Open):
    """A laser entry of ``manifest.json`` → ``sensors``."""

    name: Name = Field(description="laser name; its files are under `<name>/`")
    type: Literal["laser"]
    beams: Annotated[int, Field(gt=0)] = Field(description="beams per scan")
    rate_hz: Positive = Field(description="scans per second")
    scans: Count = Field(description="scans written")
    meta: RelPath = Field(description="path of its meta.json")


Sensor = Annotated[CameraSensor | LaserSensor, Field(discriminator="type")]


class Manifest(Open):
    """``manifest.json``: written last; what the dataset is and the sha256 of every file."""

    format_version: Literal["vigil-dataset/1"] = Field(description="format of the directory")
    scenario: str = Field(description="scenario name")
    description: str = Field("", description="scenario description")
    seed: Count = Field(description="seed (0 = the canonical script)")
    jittered: bool = Field(description="the seed jittered the script")
    duration_s: Positive = Field(description="simulated duration, s (a clip's length)")
    clip_start_s: Annotated[Finite, Field(ge=0)] = Field(
        0.0,
        description="a clip: where its frame 0 lies in the scenario, s (absent: 0); every "
        "time and frame of the dataset counts from there (`sim/clip.py`)",
    )
    tick_hz: Positive = Field(description="simulation ticks per second")
    ticks: Count = Field(description="ticks simulated")
    rendered: bool = Field(description="cameras were rendered")
    sensors: list[Sensor] = Field(description="cameras and lasers, in spec order")
    spec_source: str = Field("", description="where the spec was read from")
    software: dict[str, str] = Field(description="package → version that shaped the bytes")
    files: dict[str, str] = Field(
        description="relative path → sha256 (hex) of every file; `vigil verify` checks them"
    )


class Calibration(Open):
    """``<cam>/calibration.json``: pinhole camera with OpenCV distortion.

    ``X_cam = R @ X_world + t`` (metres); camera x right, y down, z forward; world z up,
    ground z = 0; the centre of pixel (row i, col j) is (j + 0.5, i + 0.5)."""

    name: Name = Field(description="camera name")
    model: Literal["pinhole-opencv"] = Field(description="camera model")
    width: Annotated[int, Field(gt=0)] = Field(description="px")
    height: Annotated[int, Field(gt=0)] = Field(description="px")
    fps: Positive = Field(description="frames per second")
    K: Mat3 = Field(description="3×3 intrinsics, px")
    dist: Annotated[list[Finite], Field(min_length=5, max_length=5)] = Field(
        description="k1 k2 p1 p2 k3 (OpenCV)"
    )
    R: Mat3 = Field(description="3×3 rotation world → camera")
    t: Vec3 = Field(description="translation world → camera, m")
    center_world: Vec3 = Field(description="camera centre, world m")
    conventions: str = Field("", description="the conventions above, in words")


class LaserChunk(Open):
    """One chunk of ``<laser>/meta.json`` → ``chunks``."""

    file: Annotated[str, Field(pattern=r"^scans-[0-9]{4,}\.npz$")] = Field(
        description="chunk file inside the laser's directory"
    )
    first_scan: Count = Field(description="index of its first scan")
    n_scans: Count = Field(description="scans in the chunk")
    t_first: Finite = Field(description="time of its first scan, s")
    t_last: Finite = Field(description="time of its last scan, s")


class LaserPose(Open):
    """Laser pose in the world frame."""

    x: Finite = Field(description="m")
    y: Finite = Field(description="m")
    z: Finite = Field(description="height, m")
    yaw: Finite = Field(description="rad")


class LaserMeta(Open):
    """``<laser>/meta.json``: ROS LaserScan-shaped metadata and the chunk list.

    Each ``scans-NNNN.npz`` chunk holds ``t`` (S,) float64 s, ``ranges`` (S, B) float32 m
    (``+inf`` no return, ``-inf`` closer than range_min, NaN dropout), ``true_range``
    (S, B) float32 m and ``hit_id`` (S, B) int32 (0 background, object id, −1 none)."""

    name: Name = Field(description="laser name")
    type: Literal["laser_scan_2d"] = Field(description="kind of sensor")
    n_beams: Annotated[int, Field(gt=0)] = Field(description="beams per scan")
    angle_min: Finite = Field(description="bearing of beam 0, rad")
    angle_max: Finite = Field(description="bearing of the last beam, rad")
    angle_increment: Positive = Field(description="rad between beams")
    range_min: Finite = Field(description="m")
    range_max: Positive = Field(description="m")
    rate_hz: Positive = Field(description="scans per second")
    pose: LaserPose = Field(description="world pose")
    scans: Count = Field(description="scans written")
    chunks: list[LaserChunk] = Field(description="chunks in time order")

    @model_validator(mode="after")
    def _ranges(self) -> LaserMeta:
        if self.range_max <= self.range_min:
            raise ValueError("range_max must exceed range_min")
        return self


class SpecFloor(Open):
    """``spec.json`` → ``environment.floor``: the walkable rectangle, world m."""

    x_min: Finite
    x_max: Finite
    y_min: Finite
    y_max: Finite


class SpecProp(Open):
    """``spec.json`` → ``environment.props[i]`` (fields the viewers read)."""

    kind: str = Field(description="bench, pillar, kiosk, …")
    center: Annotated[list[Finite], Field(min_length=2, max_length=2)] = Field(
        description="x, y world m"
    )
    size: Vec3 = Field(description="extent x, y, z, m")
    elevation: Finite = Field(0.0, description="m above the floor")
    yaw_deg: Finite = Field(0.0, description="degrees")


class SpecEnvironment(Open):
    """``spec.json`` → ``environment``."""

    name: str = ""
    floor: SpecFloor
    props: list[SpecProp] = Field(default_factory=list)


class SpecFile(Open):
    """``spec.json``: the fully resolved scenario spec, in the form of the YAML specs
    (``scenarios/specs/``, README "Scenario specs"). Only the fields that readers of a
    dataset use are checked here; the whole spec is validated by ``scenarios.spec``."""

    name: str = Field(description="scenario name")
    environment: SpecEnvironment
