"""The declared dependency floors cover every gymnasium and pettingzoo name the package uses.

pip may resolve any version at or above a floor (another package's pin can hold
it there: AgileRL pins pettingzoo < 1.27), so a floor below what an import needs
gives a package that cannot be imported. This test reads every import of the
package, looks each name up in ``AVAILABLE_SINCE`` (the oldest release known to
have it) and checks the floors in pyproject.toml against them. A new import
fails here until its name is added with the release that brought it.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "sos_soccer_env"

#: The oldest release known to provide each name (module path inside the package).
AVAILABLE_SINCE: dict[str, dict[str, tuple[int, ...]]] = {
    "gymnasium": {
        "Env": (0, 26),
        "Wrapper": (0, 26),
        "spaces": (0, 26),
        "error": (0, 26),
        "error.DependencyNotInstalled": (0, 26),
        "register": (0, 26),
        "registry": (0, 26),
        "vector": (0, 26),
        "vector.utils.batch_space": (0, 26),
        # The 1.x VectorEnv (autoreset declared in metadata) and its AutoresetMode enum.
        "vector.VectorEnv": (1, 0),
        "vector.AutoresetMode": (1, 1),
    },
    "pettingzoo": {
        "ParallelEnv": (1, 22),
        "utils": (1, 22),
        "utils.BaseWrapper": (1, 22),
        "utils.OrderEnforcingWrapper": (1, 22),
        "utils.parallel_to_aec": (1, 22),
        "utils.wrappers.BaseParallelWrapper": (1, 22),
        # The registry (pettingzoo.make / register) arrived in 1.27.
        "parallel_registry": (1, 27),
        "register": (1, 27),
        "make": (1, 27),
    },
}


def used_names() -> dict[str, set[str]]:
    """Every gymnasium/pettingzoo name the package imports or reads off the module."""
    used: dict[str, set[str]] = {name: set() for name in AVAILABLE_SINCE}
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text(), str(path))
        aliases: dict[str, tuple[str, str]] = {}  # local name -> (package, dotted path)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    top, _, rest = a.name.partition(".")
                    if top in used:
                        if rest:
                            used[top].add(rest)
                        aliases[a.asname or top] = (top, rest if a.asname else "")
            elif isinstance(node, ast.ImportFrom) and node.module:
                top, _, rest = node.module.partition(".")
                if top in used:
                    for a in node.names:
                        used[top].add(f"{rest}.{a.name}" if rest else a.name)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                if node.value.id in aliases:
                    top, base = aliases[node.value.id]
                    used[top].add(f"{base}.{node.attr}" if base else node.attr)
    return used


def declared_floors() -> dict[str, tuple[int, ...]]:
    text = (ROOT / "pyproject.toml").read_text()
    block = re.search(r"^dependencies = \[(.*?)^\]", text, re.S | re.M).group(1)
    floors = {}
    for name, version in re.findall(r'"([A-Za-z0-9_.-]+)>=([0-9.]+)', block):
        floors[name] = tuple(int(p) for p in version.split("."))
    return floors


def test_every_name_the_package_uses_is_known():
    for package, names in used_names().items():
        unknown = sorted(names - set(AVAILABLE_SINCE[package]))
        assert not unknown, (
            f"{package} names used without a known first release: {unknown}; "
            "add them to AVAILABLE_SINCE and check the floor in pyproject.toml"
        )


@pytest.mark.parametrize("package", sorted(AVAILABLE_SINCE))
def test_the_declared_floor_provides_every_name_used(package):
    floors = declared_floors()
    assert package in floors, f"{package} has no floor in pyproject.toml"
    needed = max(AVAILABLE_SINCE[package][n] for n in used_names()[package])
    assert floors[package] >= needed, (
        f"pyproject.toml declares {package}>={'.'.join(map(str, floors[package]))} but the "
        f"package uses names from {'.'.join(map(str, needed))}"
    )


def test_the_registry_and_autoreset_set_the_floors():
    # The two names of the issue that once broke a resolved install, pinned here.
    floors = declared_floors()
    assert floors["pettingzoo"] >= (1, 27) and floors["gymnasium"] >= (1, 1)
    assert "parallel_registry" in used_names()["pettingzoo"]
    assert "vector.AutoresetMode" in used_names()["gymnasium"]
