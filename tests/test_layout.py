"""The floors of docs/architecture.md: no import cycle, no import from a lower floor up
to a higher one, in the Python package and among the trainer crate's modules.

The package is read with ``ast`` (imports inside functions count too), so nothing is
imported and the binding is not needed; the trainer crate (``evolve/src``) is read as
text: every ``crate::`` path outside comments, string literals and ``#[cfg(test)]``
items. Each checker is also run on small made-up packages and crates, so a layout it
would let through is seen to fail.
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
    "console": 0,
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
            problems.append(f"{m} is on no floor: add its folder to FLOORS (docs/architecture.md)")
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


def test_the_folders_of_architecture_md_are_there():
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
    assert "pkg.helpers is on no floor: add its folder to FLOORS (docs/architecture.md)" in problems
    assert "bots.py:1: pkg.teams.bots imports pkg.spaces, which does not exist" in problems
    assert len(problems) == 2


@pytest.mark.parametrize("name", ["pkg.envs", "pkg.cli", "pkg"])
def test_floor_of_the_top_and_of_folders(name):
    assert floor_of(name, "pkg") == {"pkg.envs": 2, "pkg.cli": 4, "pkg": 4}[name]


# -- the trainer crate (evolve/src) ----------------------------------------------------

TRAINER_SRC = Path(__file__).resolve().parents[1] / "evolve" / "src"

#: The trainer's top-level modules by floor (docs/architecture.md): a module uses only
#: modules on its own floor or below, and no two modules use each other.
TRAINER_FLOORS = {
    "files": 0,
    "seeds": 0,
    "network": 1,
    "genome": 2,
    "ga": 3,
    "strategy": 3,
    "evaluate": 4,
    "ranking": 5,
    "opponents": 5,
    "benchmark": 5,
    "cost": 6,
    "train": 6,
    "study": 7,
    "cli": 8,
}


def rust_code(text: str) -> str:
    """The text with comments and the insides of string and char literals blanked
    (newlines kept), so a path named in a doc comment or a message is not a use."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    out.append("\n" if text[i] == "\n" else "")
                    i += 1
        elif (
            c == "r"
            and (text.startswith('r"', i) or text.startswith("r#", i))
            and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_"))
        ):
            hashes = len(text[i + 1 :]) - len(text[i + 1 :].lstrip("#"))
            if text[i + 1 + hashes : i + 2 + hashes] != '"':
                out.append(c)
                i += 1
                continue
            end = text.find('"' + "#" * hashes, i + 2 + hashes)
            end = n if end < 0 else end + 1 + hashes
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j + 1
        elif c == "'" and (
            text[i + 1 : i + 2] == "\\" or (i + 2 < n and text[i + 2] == "'")
        ):  # a char literal ('a', '\n', '\u{..}'); otherwise a lifetime
            j = text.find("'", i + 2)
            out.append("' '")
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def without_test_items(code: str) -> str:
    """The code less every item marked ``#[cfg(test)]`` (up to its ``;`` or its
    matching closing brace)."""
    while (start := code.find("#[cfg(test)]")) >= 0:
        i, depth = start + len("#[cfg(test)]"), 0
        while i < len(code):
            if code[i] == "{":
                depth += 1
            elif code[i] == "}":
                depth -= 1
                if depth == 0:
                    break
            elif code[i] == ";" and depth == 0:
                break
            i += 1
        code = code[:start] + "\n" * code.count("\n", start, i + 1) + code[i + 1 :]
    return code


def _top_names_of_group(code: str, open_brace: int) -> list[str]:
    """The first names in a ``{a::b, c, d::{e}}`` group that opens at ``open_brace``."""
    depth, names, item = 0, [], ""
    for ch in code[open_brace:]:
        if ch == "{":
            depth += 1
            if depth == 1:
                continue
        elif ch == "}":
            depth -= 1
            if depth == 0:
                names.append(item)
                break
        if depth == 1 and ch == ",":
            names.append(item)
            item = ""
        elif depth >= 1:
            item += ch
    return [n.strip().split("::")[0].strip() for n in names if n.strip()]


def crate_uses(code: str, module_path: tuple[str, ...]) -> list[tuple[str, int]]:
    """(top-level module, line) for every path that reaches the crate's top level:
    ``crate::x``, ``crate::{x, y}``, and ``super::``s that climb to the crate root."""
    import re

    found = []
    for m in re.finditer(r"\b(crate|(?:super::)+)(::)?(\{|\w+)", code):
        head = m.group(1)
        if head == "crate":
            if not m.group(2):
                continue
        elif head.count("super::") != len(module_path):
            continue  # a super:: that stays inside a folder module
        line = code.count("\n", 0, m.start()) + 1
        if m.group(3) == "{":
            names = _top_names_of_group(code, m.start(3))
        else:
            names = [m.group(3)]
        found += [(name, line) for name in names if name not in ("self", "")]
    return found


def rust_module_graph(src: Path):
    """(modules, edges): the crate's top-level modules (files and folders of src/, less
    lib.rs and main.rs) and, for each, (used module, file:line) of every use of another."""
    modules = sorted(
        p.stem if p.is_file() else p.name
        for p in src.iterdir()
        if (p.suffix == ".rs" and p.stem not in ("lib", "main")) or (p / "mod.rs").is_file()
    )
    edges: dict[str, list[tuple[str, str]]] = {m: [] for m in modules}
    for path in sorted(src.rglob("*.rs")):
        rel = path.relative_to(src).with_suffix("").parts
        if rel[0] in ("lib", "main"):
            continue
        inner = rel[:-1] if rel[-1] == "mod" else rel
        code = without_test_items(rust_code(path.read_text()))
        for name, line in crate_uses(code, inner):
            if name in modules and name != rel[0]:
                edges[rel[0]].append((name, f"{path.relative_to(src)}:{line}"))
    return modules, edges


def rust_layout_problems(src: Path, floors: dict[str, int]) -> list[str]:
    modules, edges = rust_module_graph(src)
    problems = [
        f"{m} is on no floor: add it to TRAINER_FLOORS (docs/architecture.md)"
        for m in modules
        if m not in floors
    ]
    problems += [
        f"TRAINER_FLOORS names {m}, which is not a module" for m in floors if m not in modules
    ]
    for m, uses in sorted(edges.items()):
        for t, where in uses:
            if m in floors and t in floors and floors[t] > floors[m]:
                problems.append(
                    f"{where}: {m} (floor {floors[m]}) uses {t} (floor {floors[t]}): "
                    "a use from a lower floor up to a higher one"
                )
    graph = {m: [(t, 0) for t, _ in uses] for m, uses in edges.items()}
    problems += [f"module cycle: {' -> '.join(c)}" for c in cycles(graph)]
    return problems


def test_the_trainer_keeps_its_floors():
    assert TRAINER_SRC.is_dir()
    problems = rust_layout_problems(TRAINER_SRC, TRAINER_FLOORS)
    assert not problems, "\n".join(problems)


def test_the_simulator_crate_has_no_module_cycle():
    src = TRAINER_SRC.parents[1] / "rust" / "core" / "src"
    modules, edges = rust_module_graph(src)
    assert {"game", "snapshot", "state", "shaping"} <= set(modules)
    assert "state" in {t for t, _ in edges["snapshot"]}  # the graph is read at all
    graph = {m: [(t, 0) for t, _ in uses] for m, uses in edges.items()}
    found = cycles(graph)
    assert not found, "\n".join(f"module cycle: {' -> '.join(c)}" for c in found)


def folder_module_graph(folder: Path) -> dict[str, list[tuple[str, int]]]:
    """The uses between the files of one of the trainer's folder modules: ``super::x``
    from a file of the folder and ``crate::<folder>::x`` (outside tests and comments)."""
    import re

    modules = {p.stem for p in folder.glob("*.rs") if p.stem != "mod"}
    graph: dict[str, list[tuple[str, int]]] = {m: [] for m in modules}
    for m in sorted(modules):
        code = without_test_items(rust_code((folder / f"{m}.rs").read_text()))
        pattern = rf"\b(?:crate::{folder.name}::|(?<!super::)super::)(\{{|\w+)"
        for hit in re.finditer(pattern, code):
            names = (
                _top_names_of_group(code, hit.start(1)) if hit.group(1) == "{" else [hit.group(1)]
            )
            graph[m] += [(n, 0) for n in names if n in modules and n != m]
    return graph


def test_no_two_modules_of_a_trainer_folder_use_each_other():
    # Issue 38: ranking/method and ranking/swiss used each other (Pairing one way,
    # the points the other); the shared types now live in ranking/pairing.
    folders = [p.parent for p in TRAINER_SRC.glob("*/mod.rs")]
    assert {"ranking", "strategy", "train"} <= {f.name for f in folders}
    ranking = folder_module_graph(TRAINER_SRC / "ranking")
    assert ("method", 0) in ranking["swiss"]  # the graph is read at all
    for folder in folders:
        found = cycles(folder_module_graph(folder))
        assert not found, "\n".join(
            f"module cycle in {folder.name}/: {' -> '.join(c)}" for c in found
        )


def test_the_trainer_graph_is_read_at_all():
    _, edges = rust_module_graph(TRAINER_SRC)
    uses = {m: {t for t, _ in ts} for m, ts in edges.items()}
    # By hand from the files: the loop ranks and breeds, the CLI prints the cost.
    assert {"ranking", "ga", "evaluate", "opponents"} <= uses["train"]
    assert {"cost", "train", "study"} <= uses["cli"]
    assert uses["files"] == set() and uses["seeds"] == set()


# -- the Rust checker, on made-up crates ---------------------------------------------


def _crate(tmp_path: Path, files: dict[str, str]) -> Path:
    src = tmp_path / "src"
    for rel, text in {"lib.rs": "pub mod a;\npub mod b;\n", **files}.items():
        path = src / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return src


def test_rust_checker_finds_an_upward_use_in_a_function_body_and_in_a_group(tmp_path):
    src = _crate(
        tmp_path,
        {
            "a.rs": "fn f() -> u32 {\n    crate::b::x()\n}\n",
            "c/mod.rs": "mod inner;\n",
            "c/inner.rs": "use crate::{a::f, b};\n",
            "b.rs": "pub fn x() -> u32 { 1 }\n",
        },
    )
    problems = rust_layout_problems(src, {"a": 0, "b": 1, "c": 0})
    assert problems == [
        "a.rs:2: a (floor 0) uses b (floor 1): a use from a lower floor up to a higher one",
        "c/inner.rs:1: c (floor 0) uses b (floor 1): a use from a lower floor up to a higher one",
    ]


def test_rust_checker_finds_a_cycle_through_super_but_not_in_comments_strings_or_tests(
    tmp_path,
):
    src = _crate(
        tmp_path,
        {
            "a/mod.rs": "pub mod deep;\n",
            "a/deep.rs": "pub use super::super::b::Thing;\n",
            "b.rs": (
                "/// See [`crate::a`] and crate::a::deep.\n"
                "pub struct Thing;\n"
                'const WHY: &str = "crate::a::deep is not used";\n'
                "fn life<'x>(s: &'x str) -> char { let _ = s; 'c' }\n"
                "#[cfg(test)]\nmod tests {\n    use crate::a::deep;\n    fn g() { {} }\n}\n"
            ),
        },
    )
    assert rust_layout_problems(src, {"a": 1, "b": 1}) == []
    (src / "b.rs").write_text((src / "b.rs").read_text() + "fn h() { let _ = crate::a::X; }\n")
    assert rust_layout_problems(src, {"a": 1, "b": 1}) == ["module cycle: a -> b -> a"]


def test_rust_checker_names_modules_off_the_floors(tmp_path):
    src = _crate(tmp_path, {"a.rs": "", "b.rs": "", "extra.rs": ""})
    assert rust_layout_problems(src, {"a": 0, "b": 0, "gone": 1}) == [
        "extra is on no floor: add it to TRAINER_FLOORS (docs/architecture.md)",
        "TRAINER_FLOORS names gone, which is not a module",
    ]
