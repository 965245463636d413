"""Bayesian event recognition (left-luggage paper §3) and the PETS 2006 left-luggage models.

Modules:

* :mod:`~pipeline.events.distributions` — conditional distributions P(E | H)
  {Histogram, Threshold, Uniform, Gaussian, Rayleigh, Maxwell} (+ Constant).
* :mod:`~pipeline.events.bayes` — Eq. 2–4, vectorised over time.
* :mod:`~pipeline.events.model_file` — YAML event-model files, validation, ML fitting.
* :mod:`~pipeline.events.zones` — the paper's zone example (shipped ``models/zone.yaml``).
* :mod:`~pipeline.events.tracks`, :mod:`~pipeline.events.features` — ground-plane
  tracks, median smoothing, speed / direction / distance features.
* :mod:`contracts.pets_rules` — the exact PETS rule set (the truth definition, shared
  with the truth writer).
* :mod:`~pipeline.events.left_luggage` — drop-off and abandon models.
* :mod:`~pipeline.events.event_types`, :mod:`~pipeline.events.scene` — the scene event
  types (loitering, theft, bag swap, meeting, group split) as data files
  (``models/<type>.yaml``) and the one engine that evaluates them; rules in
  :mod:`contracts.event_rules`.
* :mod:`~pipeline.events.scoring` — matching predicted events to the truth.
"""

from pipeline.events.left_luggage import LeftLuggageConfig, LeftLuggageResult, detect_left_luggage
from pipeline.events.model_file import EventModel, EventModelError, fit_model, load_event_model
from pipeline.events.scoring import score_left_luggage
from pipeline.events.tracks import GroundTracks

__all__ = [
    "EventModel",
    "EventModelError",
    "GroundTracks",
    "LeftLuggageConfig",
    "LeftLuggageResult",
    "detect_left_luggage",
    "fit_model",
    "load_event_model",
    "score_left_luggage",
]
