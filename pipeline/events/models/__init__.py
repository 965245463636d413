"""Event-model files shipped with vigil (YAML, see :mod:`pipeline.events.model_file`)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["MODEL_DIR", "model_path"]

#: directory holding the shipped ``*.yaml`` event models
MODEL_DIR = Path(__file__).resolve().parent


def model_path(name: str) -> Path:
    """Path of the shipped model ``name`` (file stem, e.g. ``"zone"``).

    Raises FileNotFoundError if there is no such model.
    """
    path = MODEL_DIR / f"{name}.yaml"
    if not path.is_file():
        available = sorted(p.stem for p in MODEL_DIR.glob("*.yaml"))
        raise FileNotFoundError(f"no shipped event model {name!r}; available: {available}")
    return path
