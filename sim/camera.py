"""The calibrated pinhole camera model, re-exported for the simulator.

The model is a contract shared by the simulator (rendering, box truth), the scenario
checks (does a camera see the floor?) and the pipelines (calibration files), so it
lives in :mod:`contracts.camera`; see that module for the conventions.
"""

from contracts.camera import PinholeCamera, look_at_rotation

__all__ = ["PinholeCamera", "look_at_rotation"]
