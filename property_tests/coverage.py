"""Coverage measured on the conditions as data: leaves, switches, atoms, MC/DC pairs, ODD cells.

A run's coverage records, per tick, which leaf behavior was selected, which switch between leaves
happened, and for every invocation and commitment condition of every behavior the vector of its
atoms' truth values with the condition's outcome. From the vectors seen over a campaign come:
each atom seen true and seen false, and MC/DC independence pairs (unique cause: two vectors that
differ in exactly one atom and give different outcomes show that atom's effect). coverage.py cannot
measure this: the conditions are data, so the harness measures it itself. Everything is plain sets
of strings and tuples, merged with `Coverage.merge` and saved as JSON.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from arbitration import Condition, Option
from arbitration.conditions import CompiledCheck, CompiledScan, compile_check, compile_scan, plain_values
from arbitration.graph import leaves

__all__ = [
    "Coverage",
    "Vector",
    "condition_table",
    "coverage_of_run",
]

Vector = tuple[bool, ...]


def condition_table(root: Option) -> dict[str, Condition]:
    """Every behavior's invocation and commitment, keyed ``Behavior.invocation`` / ``.commitment``."""
    table: dict[str, Condition] = {}
    for behavior in leaves(root):
        table[f"{behavior.name}.invocation"] = behavior.invocation
        table[f"{behavior.name}.commitment"] = behavior.commitment
    return table


@dataclass(slots=True)
class Coverage:
    """What one run or a whole campaign exercised (see the module docstring)."""

    leaves: set[str] = field(default_factory=set)
    switches: set[tuple[str, str]] = field(default_factory=set)
    vectors: dict[str, set[tuple[Vector, bool]]] = field(default_factory=dict)
    atoms: dict[str, tuple[str, ...]] = field(default_factory=dict)
    cells: set[tuple[int, ...]] = field(default_factory=set)

    def merge(self, other: Coverage) -> Coverage:
        """This coverage and ``other`` together (a new object)."""
        merged = Coverage(atoms=dict(self.atoms))
        merged.absorb(self)
        merged.absorb(other)
        return merged

    def absorb(self, other: Coverage) -> None:
        """Add ``other``'s coverage to this one (a campaign folds its runs in without copying)."""
        self.leaves |= other.leaves
        self.switches |= other.switches
        for key, seen in other.vectors.items():
            self.vectors.setdefault(key, set()).update(seen)
        self.atoms.update(other.atoms)
        self.cells |= other.cells

    def atom_outcomes(self) -> dict[str, tuple[bool, bool]]:
        """Per ``condition[atom]``: whether it was seen true and whether it was seen false."""
        result: dict[str, tuple[bool, bool]] = {}
        for key, names in self.atoms.items():
            seen = self.vectors.get(key, set())
            for index, name in enumerate(names):
                values = {vector[index] for vector, _ in seen}
                result[f"{key}[{name}]"] = (True in values, False in values)
        return result

    def mcdc_pairs(self) -> dict[str, dict[str, tuple[Vector, Vector] | None]]:
        """Per condition and atom, one unique-cause independence pair, or ``None`` if none was seen."""
        result: dict[str, dict[str, tuple[Vector, Vector] | None]] = {}
        for key, names in self.atoms.items():
            seen = sorted(self.vectors.get(key, set()))
            pairs: dict[str, tuple[Vector, Vector] | None] = {}
            for index, name in enumerate(names):
                pairs[name] = next(
                    (
                        (a, b)
                        for a, out_a in seen
                        for b, out_b in seen
                        if out_a != out_b and a[index] != b[index] and _differ_only_at(a, b, index)
                    ),
                    None,
                )
            result[key] = pairs
        return result

    def summary(self, root: Option, cells: int | None = None) -> dict[str, Any]:
        """Counts for reports: leaves, atoms seen both ways, MC/DC pairs shown, ODD cells reached."""
        names = [b.name for b in leaves(root)]
        outcomes = self.atom_outcomes()
        pairs = [pair for per in self.mcdc_pairs().values() for pair in per.values()]
        return {
            "leaves": {
                "covered": sorted(self.leaves & set(names)),
                "missing": sorted(set(names) - self.leaves),
            },
            "switches": len(self.switches),
            "atoms": {"total": len(outcomes), "both_ways": sum(t and f for t, f in outcomes.values())},
            "mcdc": {"total": len(pairs), "shown": sum(p is not None for p in pairs)},
            "odd_cells": {"reached": len(self.cells), "total": cells},
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (sets as sorted lists)."""
        return {
            "leaves": sorted(self.leaves),
            "switches": sorted(list(s) for s in self.switches),
            "vectors": {
                key: sorted([[int(v) for v in vector], int(outcome)] for vector, outcome in seen)
                for key, seen in sorted(self.vectors.items())
            },
            "atoms": {key: list(names) for key, names in sorted(self.atoms.items())},
            "cells": sorted(list(c) for c in self.cells),
        }

    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> Coverage:
        """The inverse of `to_dict`."""
        return Coverage(
            set(data["leaves"]),
            {(a, b) for a, b in data["switches"]},
            {
                key: {(tuple(bool(v) for v in vector), bool(outcome)) for vector, outcome in seen}
                for key, seen in data["vectors"].items()
            },
            {key: tuple(names) for key, names in data["atoms"].items()},
            {tuple(c) for c in data["cells"]},
        )


def _differ_only_at(a: Vector, b: Vector, index: int) -> bool:
    return all(x == y for k, (x, y) in enumerate(zip(a, b, strict=True)) if k != index)


def coverage_of_run(
    root: Option,
    paths: Iterable[tuple[str, ...]],
    situations: Iterable[Mapping[str, Any] | None],
    cell: tuple[int, ...] | None = None,
) -> Coverage:
    """The coverage of one run from its decision paths and the situations the graph saw.

    Each situation is read by one generated check and one generated scan of every distinct atom and
    condition (`_Scanner`); a situation either of them refuses goes through the plain per-condition
    evaluation (`_reference_vectors`), which skips exactly the conditions that cannot be evaluated.
    """
    table = condition_table(root)
    scanner = _scanner(tuple(table.items()))
    atoms = scanner.atoms
    coverage = Coverage(atoms=dict(scanner.atom_names))
    # The vectors follow from which atoms and conditions hold; a run repeats few of those sets, and
    # one already recorded adds nothing new.
    recorded: set[tuple[int, ...]] = set()
    previous = ""
    for path, situation in zip(paths, situations, strict=True):
        leaf = path[-1] if path else ""
        if leaf:
            coverage.leaves.add(leaf)
            if previous and previous != leaf:
                coverage.switches.add((previous, leaf))
            previous = leaf
        if situation is None:
            continue
        held = scanner.held(situation)
        if held is None:
            seen = _reference_vectors(table, atoms, situation)
        elif held in recorded:
            continue
        else:
            recorded.add(held)
            seen = scanner.expand(held)
        for key, vector, outcome in seen:
            coverage.vectors.setdefault(key, set()).add((vector, outcome))
    if cell is not None:
        coverage.cells.add(cell)
    return coverage


_Seen = list[tuple[str, Vector, bool]]
"""Per condition evaluated on one situation: its key, its atoms' truth values and its outcome."""


def _reference_vectors(
    table: Mapping[str, Condition], atoms: Mapping[str, tuple[Condition, ...]], situation: Mapping[str, Any]
) -> _Seen:
    """Every condition's vector and outcome, one evaluation at a time: the plain reference."""
    seen: _Seen = []
    for key, condition in table.items():
        try:
            vector = tuple(atom.evaluate(situation) for atom in atoms[key])
            outcome = condition.evaluate(situation)
        except Exception:  # an out-of-domain value the monitor reports; coverage skips the tick
            continue
        seen.append((key, vector, outcome))
    return seen


@functools.lru_cache(maxsize=16)
def _scanner(table: tuple[tuple[str, Condition], ...]) -> _Scanner:
    """The scanner of a condition table, generated once per distinct table: a campaign builds a fresh
    graph per run, with the same conditions."""
    return _Scanner(dict(table), {key: condition.atoms() for key, condition in table})


class _Scanner:
    """All conditions of a table on one situation at once: the fast path of `_reference_vectors`.

    The values are converted once, every variable any atom or condition reads is checked by one
    generated function (`compile_check`, the semantics of ``check_values``) and every distinct atom
    and condition evaluated by one generated scan (`compile_scan`, the code ``evaluate`` runs). When
    the check or the scan raises, ``vectors`` returns ``None`` and the caller takes the reference,
    which finds out condition by condition which ones to skip. Agreement test:
    ``tests/property_tests/test_coverage.py``.
    """

    def __init__(self, table: Mapping[str, Condition], atoms: Mapping[str, tuple[Condition, ...]]) -> None:
        self.atoms = dict(atoms)
        #: Per condition, its atoms as text (what `Coverage.atoms` holds).
        self.atom_names = {key: tuple(str(a) for a in found) for key, found in atoms.items()}
        distinct: dict[Condition, int] = {}
        variables: dict[str, Any] = {}
        self._layout: list[tuple[str, tuple[int, ...], int]] = []
        for key, condition in table.items():
            for node in (*atoms[key], condition):
                distinct.setdefault(node, len(distinct))
                for variable in node.variables():
                    variables.setdefault(variable.name, variable)
            indices = tuple(distinct[atom] for atom in atoms[key])
            self._layout.append((key, indices, distinct[condition]))
        self._size = len(distinct)
        self._check: CompiledCheck = compile_check(variables.values())
        self._scan: CompiledScan = compile_scan(tuple(distinct))

    def vectors(self, situation: Mapping[str, Any]) -> _Seen | None:
        """Every condition's vector and outcome on ``situation``, or ``None`` if one cannot be read."""
        held = self.held(situation)
        return None if held is None else self.expand(held)

    def held(self, situation: Mapping[str, Any]) -> tuple[int, ...] | None:
        """The indices of the distinct atoms and conditions that hold on ``situation`` (in order), or
        ``None`` if one cannot be read."""
        raw = getattr(situation, "_values", None)
        values = plain_values(raw if isinstance(raw, dict) else situation)
        try:
            self._check(values)
            return tuple(self._scan(values))
        except Exception:
            return None

    def expand(self, held: tuple[int, ...]) -> _Seen:
        """Every condition's vector and outcome when exactly the ``held`` indices hold."""
        truth = [False] * self._size
        for index in held:
            truth[index] = True
        layout = self._layout
        return [(key, tuple([truth[i] for i in atoms]), truth[outcome]) for key, atoms, outcome in layout]
