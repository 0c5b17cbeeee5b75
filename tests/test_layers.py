"""The dependency direction of DESIGN section 1, checked on every module's imports (an ``ast`` walk).

``arbiter -> reports -> (verification, property_tests) -> (behaviors, simulation) -> (arbitration,
scenario_library)``; ``behaviors`` and ``simulation`` never import each other; ``arbitration`` and
``scenario_library`` import nothing of the project; ``verification`` imports only ``arbitration``;
``arbitration`` imports no Z3; nothing imports ``arbiter``. Function-local imports count as well:
a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = (
    "arbitration",
    "scenario_library",
    "simulation",
    "behaviors",
    "verification",
    "property_tests",
    "reports",
    "arbiter",
)

ALLOWED: dict[str, frozenset[str]] = {
    "arbitration": frozenset(),
    "scenario_library": frozenset(),
    "simulation": frozenset({"arbitration", "scenario_library"}),
    "behaviors": frozenset({"arbitration", "scenario_library"}),
    "verification": frozenset({"arbitration"}),
    "property_tests": frozenset(
        {"arbitration", "scenario_library", "simulation", "behaviors", "verification"}
    ),
    "reports": frozenset(
        {"arbitration", "scenario_library", "simulation", "behaviors", "verification", "property_tests"}
    ),
    "arbiter": frozenset(PACKAGES) - {"arbiter"},
}
"""For each package, the project packages it may import (besides itself)."""

FORBIDDEN_THIRD_PARTY: dict[str, frozenset[str]] = {"arbitration": frozenset({"z3"})}
TEST_ONLY = frozenset({"commonroad", "commonroad_crime", "arbitration_graphs", "highway_env", "gymnasium"})
"""Test-only oracles: no runtime package may import them."""


def imports_of(path: Path, root: Path = REPO) -> Iterator[tuple[str, int]]:
    """Top-level names of every module ``path`` imports, with the line, resolving relative imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = path.relative_to(root).parent.parts
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                yield (base[0] if base else (node.module or "").split(".")[0]), node.lineno
            elif node.module:
                yield node.module.split(".")[0], node.lineno


def violations(root: Path = REPO) -> list[str]:
    """Every import against the rule, as ``file:line: a imports b``."""
    found = []
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            for name, line in imports_of(path, root):
                where = f"{path.relative_to(root)}:{line}"
                if name in PACKAGES and name != package and name not in ALLOWED[package]:
                    found.append(f"{where}: {package} imports {name}")
                if name in FORBIDDEN_THIRD_PARTY.get(package, frozenset()) or name in TEST_ONLY:
                    found.append(f"{where}: {package} imports {name}")
    return found


def package_edges(root: Path = REPO) -> dict[str, set[str]]:
    """Which project package imports which (self-imports left out)."""
    edges: dict[str, set[str]] = {package: set() for package in PACKAGES}
    for package in PACKAGES:
        for path in (root / package).rglob("*.py"):
            edges[package] |= {n for n, _ in imports_of(path, root) if n in PACKAGES and n != package}
    return edges


def test_every_import_follows_the_dependency_direction() -> None:
    assert violations() == []


def test_the_packages_form_no_cycle() -> None:
    edges = package_edges()
    visiting: list[str] = []
    done: set[str] = set()

    def visit(node: str) -> None:
        if node in done:
            return
        assert node not in visiting, f"package cycle: {' -> '.join([*visiting, node])}"
        visiting.append(node)
        for successor in sorted(edges[node]):
            visit(successor)
        visiting.pop()
        done.add(node)

    for package in PACKAGES:
        visit(package)


def test_the_allowed_edges_themselves_are_acyclic() -> None:
    for package, allowed in ALLOWED.items():
        for other in allowed:
            assert package not in ALLOWED[other], f"{package} and {other} may import each other"


@pytest.mark.parametrize(
    ("package", "source", "expected"),
    [
        ("simulation", "from behaviors import graphs\n", "simulation imports behaviors"),
        ("behaviors", "import simulation.closed_loop\n", "behaviors imports simulation"),
        ("scenario_library", "from arbitration import Behavior\n", "scenario_library imports arbitration"),
        ("verification", "def f():\n    from scenario_library import world\n", "verification imports"),
        ("arbitration", "import z3\n", "arbitration imports z3"),
        ("behaviors", "from arbiter import cli\n", "behaviors imports arbiter"),
        ("simulation", "from commonroad.common import file_reader\n", "imports commonroad"),
        ("behaviors.planning", "from ...simulation import simulator\n", "behaviors imports simulation"),
    ],
)
def test_an_edge_against_the_rule_is_found(tmp_path: Path, package: str, source: str, expected: str) -> None:
    """The check is not vacuous: a copy of the tree with one bad import added fails it."""
    for name in PACKAGES:
        (tmp_path / name).mkdir()
        (tmp_path / name / "__init__.py").write_text("")
    folder = tmp_path.joinpath(*package.split("."))
    folder.mkdir(exist_ok=True)
    (folder / "bad.py").write_text(source)
    found = violations(tmp_path)
    assert any(expected in v for v in found), found
