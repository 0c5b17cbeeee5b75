"""Whole-graph checks and queries used by verification, export and reports."""

from __future__ import annotations

from arbitration.arbitrator import Arbitrator, check_declared, iter_options
from arbitration.behavior import Behavior
from arbitration.domain import Domain
from arbitration.errors import GraphError
from arbitration.option import Option

__all__ = [
    "find",
    "leaves",
    "path_to",
    "validate",
]


def validate(root: Arbitrator, domain: Domain | None = None) -> None:
    """Check a built graph: a root without parent, no empty arbitrator, every variable declared.

    Duplicate names, instances placed twice and cycles are already refused by ``add``. Raises a
    :class:`GraphError` (or :class:`UndeclaredVariableError`) naming the node.
    """
    if root.parent is not None:
        raise GraphError(root.name, f"{root.name!r} is placed in {root.parent.name!r}, not a root")
    for option in iter_options(root):
        if isinstance(option, Arbitrator) and not option.options:
            raise GraphError(option.name, f"arbitrator {option.name!r} has no options")
    if domain is not None:
        check_declared(root, domain)


def leaves(root: Option) -> tuple[Behavior, ...]:
    """The behavior blocks of the graph, in depth-first placement order."""
    return tuple(option for option in iter_options(root) if isinstance(option, Behavior))


def find(root: Option, name: str) -> Option:
    """The option called ``name`` in the graph of ``root``."""
    for option in iter_options(root):
        if option.name == name:
            return option
    raise KeyError(f"no option named {name!r} in the graph of {root.name!r}")


def path_to(option: Option) -> tuple[str, ...]:
    """Names from the root down to ``option``."""
    names: list[str] = []
    node: Option | None = option
    while node is not None:
        names.append(node.name)
        node = node.parent
    return tuple(reversed(names))
