"""The layering of vigil's packages, read from the source with ``ast``.

Every ``import``/``from … import`` of every module is an edge, including the ones
inside functions (those hid the cycles). Rules:

* ``pipeline`` and ``scenarios`` import nothing from ``sim``;
* ``contracts`` imports nothing of ours but ``contracts``;
* module-level cycles: none, except the known ones listed in :data:`KNOWN_CYCLES`, each
  an ``xfail(strict=True)`` naming the cycle, so the test flips to a failure (XPASS)
  the moment the cycle is gone and the entry must be removed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("bench", "contracts", "pipeline", "scenarios", "sim")


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def imports_of(path: Path, known: set[str]) -> set[str]:
    """Our modules imported by ``path`` (anywhere in it), as dotted module names."""
    module = module_name(path)
    is_pkg = path.name == "__init__.py"
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, is_pkg, node)
            names = [f"{target}.{a.name}" for a in node.names] + [target]
        for name in names:
            # the longest prefix that is one of our modules
            parts = name.split(".")
            for k in range(len(parts), 0, -1):
                cand = ".".join(parts[:k])
                if cand in known:
                    if cand != module:
                        out.add(cand)
                    break
    return out


def graph() -> dict[str, set[str]]:
    files = [p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))]
    known = {module_name(p) for p in files}
    return {module_name(p): imports_of(p, known) for p in files}


def top(module: str) -> str:
    return module.split(".")[0]


def edges_between(g: dict[str, set[str]], src: str, dst: str) -> list[str]:
    return sorted(
        f"{a} -> {b}" for a, bs in g.items() for b in bs if top(a) == src and top(b) == dst
    )


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), sorted.

    A package's ``__init__`` re-exporting its submodules is not counted as part of a
    cycle (importing ``pkg.mod`` runs ``pkg/__init__`` first, not the other way round).
    """
    g = {a: {b for b in bs if not a.startswith(b + ".")} for a, bs in g.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return sorted(out)


def test_the_walker_sees_function_local_and_relative_imports(tmp_path, monkeypatch):
    pkg = tmp_path / "pipeline"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from sim.dataset import x\n    from .b import y\n")
    monkeypatch.setattr(f"{__name__}.ROOT", tmp_path)
    known = {"pipeline", "pipeline.a", "pipeline.b", "sim", "sim.dataset"}
    assert imports_of(pkg / "a.py", known) == {"sim.dataset", "pipeline.b"}
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"p": {"p.m"}, "p.m": {"p"}}) == []  # package re-export


def test_pipeline_imports_nothing_from_sim():
    assert edges_between(graph(), "pipeline", "sim") == []


def test_scenarios_import_nothing_from_sim():
    assert edges_between(graph(), "scenarios", "sim") == []


def test_contracts_import_nothing_of_ours():
    g = graph()
    bad = [e for pkg in PACKAGES if pkg != "contracts" for e in edges_between(g, "contracts", pkg)]
    assert bad == []


#: cycles on the day this test was written; each helper removing one deletes its entry
KNOWN_CYCLES: dict[str, list[str]] = {
}


def test_no_other_cycles():
    known = [sorted(c) for c in KNOWN_CYCLES.values()]
    others = [c for c in cycles(graph()) if c not in known]
    assert others == [], others


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=f"known cycle: {n}"))
        for n in KNOWN_CYCLES
    ],
)
def test_known_cycle_is_gone(name):
    assert KNOWN_CYCLES[name] not in cycles(graph()), f"cycle still there: {name}"
