"""The package's floors (docs/architecture.md): no import cycle, no import from a lower
floor up to a higher one. Reads every module with ``ast`` (imports inside functions
count too), so nothing is imported and the binding is not needed.

The checker is tested on small made-up packages first, so a layout it would let
through is seen to fail.
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

import pytest

PACKAGE = "sos_soccer_env"
PACKAGE_DIR = Path(__file__).resolve().parents[1] / PACKAGE

#: A module may import only from its own floor or below. The key is the first part of
#: the module's name inside the package ("" is the package's own __init__).
FLOORS = {
    "_core": 0,
    "teams": 1,
    "envs": 2,
    "media": 3,
    "rl": 3,
    "study": 3,
    "cluster": 4,
    "cli": 4,
    "__main__": 4,
    "": 4,
}

#: Modules with no Python source: the binding (a compiled extension).
EXTENSIONS = (f"{PACKAGE}._core",)


def module_names(package_dir: Path, package: str) -> dict[str, Path]:
    """Every module of the package by dotted name (a folder's __init__ is the folder)."""
    names = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = path.relative_to(package_dir).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names[".".join((package, *parts))] = path
    return names


def imports_of(path: Path, name: str, known: set[str], package: str) -> list[tuple[str, int]]:
    """(imported module, line) for every import of the package in one file."""
    is_package = path.name == "__init__.py"
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                # Relative: "." is this module's package (the module itself for an __init__).
                here = name.split(".") if is_package else name.split(".")[:-1]
                here = here[: len(here) - node.level + 1]
                base = ".".join(here + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            # "from pkg import mod" imports the module pkg.mod; "from pkg import name" pkg.
            targets = [
                f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base
                for alias in node.names
            ]
        else:
            continue
        found += [(t, node.lineno) for t in targets if t == package or t.startswith(package + ".")]
    return found


def floor_of(module: str, package: str) -> int | None:
    inner = module[len(package) + 1 :] if module != package else ""
    return FLOORS.get(inner.split(".")[0])


def import_graph(package_dir: Path, package: str = PACKAGE):
    """(modules, edges): edges[a] = [(b, line), ...] for every import of b in a."""
    modules = module_names(package_dir, package)
    known = set(modules) | {e.replace(PACKAGE, package, 1) for e in EXTENSIONS}
    edges = {m: imports_of(p, m, known, package) for m, p in modules.items()}
    return modules, known, edges


def layout_problems(package_dir: Path, package: str = PACKAGE) -> list[str]:
    """Every module off the floors, unknown import, upward import and import cycle."""
    modules, known, edges = import_graph(package_dir, package)
    problems = []
    for m in sorted(known):
        if floor_of(m, package) is None:
            problems.append(f"{m} is on no floor: add its folder to FLOORS (layout.md)")
    for m, targets in sorted(edges.items()):
        here = floor_of(m, package)
        for t, line in targets:
            if t not in known:
                problems.append(f"{modules[m].name}:{line}: {m} imports {t}, which does not exist")
                continue
            there = floor_of(t, package)
            if here is not None and there is not None and there > here:
                problems.append(
                    f"{m} (floor {here}) imports {t} (floor {there}) at line {line}: "
                    "an import from a lower floor up to a higher one"
                )
    problems += [f"import cycle: {' -> '.join(c)}" for c in cycles(edges)]
    return problems


def cycles(edges: dict[str, list[tuple[str, int]]]) -> list[list[str]]:
    """One cycle per strongly connected component with more than one module, or a module
    that imports itself (Tarjan's algorithm, iterative order of discovery)."""
    graph = {m: sorted({t for t, _ in ts if t in edges}) for m, ts in edges.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph[v]:
                found.append(_a_cycle_through(sorted(component)[0], set(component), graph))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _a_cycle_through(start: str, component: set[str], graph) -> list[str]:
    """A path start -> ... -> start inside one strongly connected component (breadth first)."""
    parent: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in graph[v]:
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(parent[path[-1]])
                    return [start, *reversed(path[:-1]), start] if v != start else [start, start]
                if w in component and w not in parent:
                    parent[w] = v
                    nxt.append(w)
        frontier = nxt
    return [start]


# -- the package itself --------------------------------------------------------------


def test_the_package_keeps_its_floors():
    assert PACKAGE_DIR.is_dir()
    problems = layout_problems(PACKAGE_DIR)
    assert not problems, "\n".join(problems)


def test_the_folders_of_layout_md_are_there():
    modules, _, edges = import_graph(PACKAGE_DIR)
    for folder in ("teams", "envs", "media", "rl", "study", "cluster"):
        assert f"{PACKAGE}.{folder}" in modules, f"{folder}/__init__.py is missing"
    # The graph is read at all: the top package imports the envs and the teams.
    top = {t for t, _ in edges[PACKAGE]}
    assert {f"{PACKAGE}.envs.parallel", f"{PACKAGE}.teams.bots"} <= top


# -- the checker, on made-up packages ------------------------------------------------


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "pkg"
    for rel, text in {"__init__.py": "", **files}.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return root


def test_checker_finds_an_upward_import_even_inside_a_function(tmp_path):
    root = _package(
        tmp_path,
        {
            "teams/__init__.py": "",
            "teams/bots.py": "def f():\n    from pkg.envs import spaces\n",
            "envs/__init__.py": "",
            "envs/spaces.py": "from pkg import _core\n",
        },
    )
    problems = layout_problems(root, "pkg")
    assert problems == [
        "pkg.teams.bots (floor 1) imports pkg.envs.spaces (floor 2) at line 2: "
        "an import from a lower floor up to a higher one"
    ]


def test_checker_counts_the_top_package_as_the_top_floor(tmp_path):
    root = _package(
        tmp_path,
        {"teams/__init__.py": "", "teams/bots.py": "import pkg\nfrom pkg import make_bot\n"},
    )
    problems = layout_problems(root, "pkg")
    assert len(problems) == 2 and all("imports pkg (floor 4)" in p for p in problems)


def test_checker_finds_a_cycle_on_one_floor_and_relative_imports(tmp_path):
    root = _package(
        tmp_path,
        {
            "media/__init__.py": "",
            "media/replay.py": "from . import video\n",
            "media/video.py": "def g():\n    from pkg.media.plots import h\n",
            "media/plots.py": "from .replay import x\n",
        },
    )
    assert layout_problems(root, "pkg") == [
        "import cycle: pkg.media.plots -> pkg.media.replay -> pkg.media.video -> pkg.media.plots"
    ]


def test_checker_finds_unknown_modules_and_modules_off_the_floors(tmp_path):
    root = _package(
        tmp_path,
        {"helpers.py": "", "teams/__init__.py": "", "teams/bots.py": "from pkg.spaces import x\n"},
    )
    problems = layout_problems(root, "pkg")
    assert "pkg.helpers is on no floor: add its folder to FLOORS (layout.md)" in problems
    assert "bots.py:1: pkg.teams.bots imports pkg.spaces, which does not exist" in problems
    assert len(problems) == 2


@pytest.mark.parametrize("name", ["pkg.envs", "pkg.cli", "pkg"])
def test_floor_of_the_top_and_of_folders(name):
    assert floor_of(name, "pkg") == {"pkg.envs": 2, "pkg.cli": 4, "pkg": 4}[name]
