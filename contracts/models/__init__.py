"""Pydantic models of every JSON file of a dataset and a run directory.

Blocks are open (unknown fields kept, not checked) unless said otherwise, so that a
newer writer's additions do not break an older reader; known fields are typed and
ranged (NaN and ±inf rejected). Readers: :mod:`contracts.io`.
"""

from contracts.models.bench import BenchResults, GenerationRecord
from contracts.models.dataset import (
    Calibration,
    CameraSensor,
    LaserChunk,
    LaserMeta,
    LaserSensor,
    Manifest,
    SpecFile,
)
from contracts.models.run import (
    CameraReport,
    EventsReport,
    ExternalEvents,
    LaserReport,
    RunDoc,
    Scores,
    Timing,
    headline,
)
from contracts.models.truth import Activities, Anomalies, Interactions, Objects, TruthEvents

__all__ = [
    "Activities",
    "Anomalies",
    "BenchResults",
    "Calibration",
    "CameraReport",
    "CameraSensor",
    "EventsReport",
    "ExternalEvents",
    "GenerationRecord",
    "Interactions",
    "LaserChunk",
    "LaserMeta",
    "LaserReport",
    "LaserSensor",
    "Manifest",
    "Objects",
    "RunDoc",
    "Scores",
    "SpecFile",
    "Timing",
    "TruthEvents",
    "headline",
]
