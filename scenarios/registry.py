"""Registered scenarios: every ``scenarios/specs/*.yaml`` not starting with ``_``."""

from __future__ import annotations

from pathlib import Path

from contracts.errors import VigilError
from contracts.safe_yaml import read_yaml_file
from scenarios.spec import ScenarioSpec, load_spec

SPEC_DIR = Path(__file__).resolve().parent / "specs"


def registered() -> dict[str, Path]:
    """Scenario name → spec file."""
    return {p.stem: p for p in sorted(SPEC_DIR.glob("*.yaml")) if not p.name.startswith("_")}


def describe(path: Path) -> str:
    """The one-line description of a registered spec (without full validation)."""
    try:
        data = read_yaml_file(path, what="spec file")
    except VigilError:
        return "(invalid YAML)"
    return str(data.get("description", "")).strip() if isinstance(data, dict) else ""


def portable_source(source: str) -> str:
    """``source`` as the manifest records it: a registered spec as its path inside the
    repository (``scenarios/specs/<name>.yaml``), so that the same scenario and seed give
    the same bytes in every checkout; any other spec file as given."""
    if not source:
        return source
    try:
        p = Path(source).resolve()
        rel = p.relative_to(SPEC_DIR)
    except (OSError, ValueError):
        return source
    return f"scenarios/specs/{rel.as_posix()}"


def resolve(name_or_path: str) -> tuple[ScenarioSpec, Path]:
    """Load a scenario by registered name or by spec file path."""
    reg = registered()
    if name_or_path in reg:
        return load_spec(reg[name_or_path]), reg[name_or_path]
    p = Path(name_or_path)
    if p.suffix.lower() in (".yaml", ".yml") or p.exists():
        return load_spec(p), p.resolve()
    known = ", ".join(reg)
    raise VigilError(
        f"unknown scenario {name_or_path!r}; registered: {known}; or give a spec file path"
    )
