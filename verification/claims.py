"""Atoms about the selection for user claims: ``selected(name)``, ``applicable(name)``, ``active(name)``.

They are boolean variables of the claim (so ``&``, ``|``, ``~``, ``.implies`` and ``str()`` work as for
any condition) that the verifier reads from the graph's selection instead of from the situation.

Examples
--------
>>> from arbitration import boolean
>>> claim = boolean("collision.imminent").implies(selected("EmergencyStop") | selected("EvadeObject"))
>>> str(claim)
'collision.imminent -> selected(EmergencyStop) | selected(EvadeObject)'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, TypeAlias

from arbitration.conditions import BooleanVariable, Condition, variables_of

__all__ = [
    "Aspect",
    "SelectionAtom",
    "active",
    "applicable",
    "selected",
    "selection_atoms",
]

Aspect: TypeAlias = Literal["selected", "applicable", "active"]


@dataclass(frozen=True, slots=True)
class SelectionAtom(BooleanVariable):
    """A fact about ``option`` this tick: on the chosen path, applicable in its parent, or active before."""

    option: str = ""
    aspect: Aspect = "selected"


def _atom(aspect: Aspect, option: str) -> SelectionAtom:
    if not isinstance(option, str) or not option:
        raise ValueError(f"{aspect}() needs an option name, got {option!r}")
    return SelectionAtom(f"{aspect}({option})", option=option, aspect=aspect)


def selected(option: str) -> SelectionAtom:
    """True when ``option`` is on the path the root chooses this tick (false in an undefined state)."""
    return _atom("selected", option)


def applicable(option: str) -> SelectionAtom:
    """True when ``option`` is applicable in its arbitrator: invocable, or active and committed."""
    return _atom("applicable", option)


def active(option: str) -> SelectionAtom:
    """True when ``option`` was in control before this tick (part of the active state)."""
    return _atom("active", option)


def selection_atoms(claim: Condition) -> tuple[SelectionAtom, ...]:
    """The selection atoms a claim reads, once each."""
    return tuple(v for v in variables_of(claim) if isinstance(v, SelectionAtom))
