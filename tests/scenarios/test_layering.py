"""scenarios/ has no import cycle and imports nothing from sim/ (issue 12, "Layering").

Every import of every module is read from the source (function-local ones included, which
is where cycles used to hide), so the test needs no import machinery.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _imports(path: Path) -> set[str]:
    """Top-level package modules (``scenarios.x``, ``sim.y``, ...) imported anywhere in a file."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def _graph(package: str) -> dict[str, set[str]]:
    mods = {p.stem: p for p in (ROOT / package).glob("*.py") if p.stem != "__init__"}
    return {
        f"{package}.{m}": {i for i in _imports(p) if i.removeprefix(f"{package}.") in mods}
        for m, p in mods.items()
    }


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (a list of modules, first = last), or None."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return [*path[path.index(n) :], n]
            if n not in state and (found := visit(n)):
                return found
        path.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_cycle_finder_finds_a_cycle() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_scenarios_has_no_import_cycle() -> None:
    graph = _graph("scenarios")
    assert "scenarios.models" in graph and graph["scenarios.models"] == set()
    assert _cycle(graph) is None, " -> ".join(_cycle(graph) or [])


def test_scenarios_imports_nothing_from_sim() -> None:
    for p in sorted((ROOT / "scenarios").glob("*.py")):
        bad = sorted(i for i in _imports(p) if i == "sim" or i.startswith("sim."))
        assert not bad, f"{p.name} imports {bad}"


def test_spec_still_exports_the_models() -> None:
    import scenarios.models as models
    import scenarios.spec as spec

    public = {n for n in vars(models) if not n.startswith("_") and n[0].isupper()}
    public -= {"Annotated", "Any", "BaseModel", "ClassVar", "ConfigDict", "Field", "Literal"}
    public -= {"ValidationError", "VigilError"}
    assert public <= set(spec.__all__)
    assert all(getattr(spec, n) is getattr(models, n) for n in public)
