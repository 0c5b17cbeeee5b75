"""Every module's ``__all__`` names exactly what it defines, every package face exactly what it re-exports.

In the manner of Hypothesis's test of its strategies' ``__all__``: the list is compared with the
module's own source, so a new public function that is not exported (or an export of a name that is
not defined there) fails here. Each package's exceptions derive from the package's root error.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
from pathlib import Path
from types import ModuleType
from typing import TypeVar

import pytest

from arbiter.errors import ArbiterError
from arbitration.errors import ArbitrationError
from behaviors.errors import BehaviorError
from property_tests.errors import PropertyTestError
from reports.errors import ReportError
from scenario_library.errors import ScenarioLibraryError
from simulation.errors import SimulationError
from tests.test_layers import PACKAGES
from verification.errors import VerificationError

ROOT_ERRORS: dict[str, type[Exception]] = {
    "arbitration": ArbitrationError,
    "scenario_library": ScenarioLibraryError,
    "simulation": SimulationError,
    "behaviors": BehaviorError,
    "verification": VerificationError,
    "property_tests": PropertyTestError,
    "reports": ReportError,
    "arbiter": ArbiterError,
}

ARRAY_ALIASES = frozenset({"FloatArray", "IntArray", "BoolArray"})
"""numpy array shorthands several modules define for their own annotations: not exported by them."""


def _module_names() -> list[str]:
    names = []
    for package in PACKAGES:
        names.append(package)
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, prefix=f"{package}."):
            if not info.name.endswith(".__main__"):  # importing it runs the command line
                names.append(info.name)
    return sorted(names)


MODULES = _module_names()
PUBLIC_MODULES = [
    name
    for name in MODULES
    if not any(part.startswith("_") for part in name.split("."))
    and not hasattr(importlib.import_module(name), "__path__")
]
PACKAGE_FACES = [name for name in MODULES if hasattr(importlib.import_module(name), "__path__")]


def _tree(module: ModuleType) -> ast.Module:
    return ast.parse(Path(inspect.getfile(module)).read_text(encoding="utf-8"))


def _bound(body: list[ast.stmt]) -> list[str]:
    """Names a module body binds by definition or assignment (also inside ``if``/``try`` blocks)."""
    names: list[str] = []
    for node in body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.append(node.name)
        elif isinstance(node, ast.Assign):
            names.extend(n.id for target in node.targets for n in ast.walk(target) if isinstance(n, ast.Name))
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.append(node.target.id)
        elif isinstance(node, ast.If):
            names.extend(_bound(node.body) + _bound(node.orelse))
        elif isinstance(node, ast.Try):
            names.extend(_bound(node.body) + _bound(node.orelse) + _bound(node.finalbody))
            for handler in node.handlers:
                names.extend(_bound(handler.body))
    return names


def _declared_all(module: ModuleType) -> list[str]:
    declared = getattr(module, "__all__", None)
    assert declared is not None, f"{module.__name__} has no __all__"
    assert isinstance(declared, list), f"{module.__name__}.__all__ is not a list"
    assert len(declared) == len(set(declared)), f"{module.__name__}.__all__ names something twice"
    return declared


def public_definitions(module: ModuleType) -> set[str]:
    """The public objects the module defines itself: not imported, not TypeVars, not array aliases."""
    return {
        name
        for name in _bound(_tree(module).body)
        if not name.startswith("_")
        and name not in ARRAY_ALIASES
        and not isinstance(getattr(module, name, None), TypeVar)
    }


def reexports(package: ModuleType) -> set[str]:
    """The public names a package face binds: imported from the project, or defined in the face."""
    tree = _tree(package)
    names = set(_bound(tree.body))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in PACKAGES:
            names.update(alias.asname or alias.name for alias in node.names)
    return {name for name in names if not name.startswith("_")}


@pytest.mark.parametrize("name", PUBLIC_MODULES)
def test_module_all_names_exactly_its_public_definitions(name: str) -> None:
    module = importlib.import_module(name)
    declared = _declared_all(module)
    assert set(declared) == public_definitions(module), name
    for exported in declared:
        assert hasattr(module, exported), f"{name}.__all__ names {exported!r}, which is not there"


@pytest.mark.parametrize("name", PACKAGE_FACES)
def test_package_face_exports_exactly_its_reexports(name: str) -> None:
    package = importlib.import_module(name)
    declared = _declared_all(package) if reexports(package) else getattr(package, "__all__", [])
    assert set(declared) == reexports(package), name
    for exported in declared:
        value = getattr(package, exported)
        assert not inspect.ismodule(value), f"{name}.__all__ exports the module {exported!r}"


@pytest.mark.parametrize("name", sorted(ROOT_ERRORS))
def test_each_package_face_exports_its_root_error(name: str) -> None:
    package = importlib.import_module(name)
    root = ROOT_ERRORS[name]
    assert root.__name__ in package.__all__
    assert getattr(package, root.__name__) is root


def _public_exceptions() -> list[tuple[str, type[BaseException]]]:
    found = []
    for name in MODULES:
        module = importlib.import_module(name)
        for attribute, value in vars(module).items():
            if (
                inspect.isclass(value)
                and issubclass(value, BaseException)
                and value.__module__ == name
                and not attribute.startswith("_")
            ):
                found.append((name, value))
    return found


PUBLIC_EXCEPTIONS = _public_exceptions()


@pytest.mark.parametrize(
    ("module", "error"), PUBLIC_EXCEPTIONS, ids=[e.__qualname__ for _, e in PUBLIC_EXCEPTIONS]
)
def test_every_exception_derives_from_its_package_root(module: str, error: type[BaseException]) -> None:
    root = ROOT_ERRORS[module.split(".")[0]]
    assert issubclass(error, root), f"{module}.{error.__qualname__} does not derive from {root.__name__}"


def test_the_scan_finds_what_a_module_defines_and_nothing_it_imports(tmp_path: Path) -> None:
    """The rule the module test applies: definitions count; imports, TypeVars and private names do not."""
    source = tmp_path / "sample.py"
    source.write_text(
        "from os import path\n"
        "from typing import TypeVar\n"
        "T = TypeVar('T')\n"
        "LIMIT = 3\n"
        "_hidden = 4\n"
        "def visible() -> None: ...\n"
        "class Thing: ...\n"
        "if LIMIT:\n"
        "    late = 5\n",
        encoding="utf-8",
    )
    sample = ModuleType("sample")
    sample.__file__ = str(source)
    exec(compile(source.read_text(encoding="utf-8"), str(source), "exec"), sample.__dict__)
    assert public_definitions(sample) == {"LIMIT", "visible", "Thing", "late"}


def test_the_exception_scan_sees_the_runtime_errors() -> None:
    found = {error.__qualname__ for _, error in PUBLIC_EXCEPTIONS}
    assert {"ReplayError", "CorridorError", "PlanningError", "UndefinedStateError", "UsageError"} <= found
