"""The tick's situation: an immutable mapping of variable name to value, computed once per tick.

The tick's type check is the boundary where values enter the runtime: numpy scalars (booleans of
numpy 1 and 2, integers, floats of any width) of the variables the graph reads become Python bool, int
and float there, converted exactly, so conditions read the exact numbers the Z3 model reasons about
(:meth:`Situation.plain` converts every value at once).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from arbitration.conditions import Value, plain_values

__all__ = [
    "Situation",
]


class Situation(Mapping[str, Value]):
    """Immutable mapping of situation-variable names to values.

    Conditions are evaluated on it at run time, and a verification counterexample is one.

    Examples
    --------
    >>> s = Situation({"ego.velocity": 3.0, "collision.imminent": False})
    >>> s["ego.velocity"]
    3.0
    >>> s.replace({"ego.velocity": 0.0})["ego.velocity"]
    0.0
    >>> import numpy as np
    >>> type(Situation.plain({"collision.imminent": np.float64(1.0) > 0.5})["collision.imminent"])
    <class 'bool'>
    """

    __slots__ = ("_checked", "_values")

    def __init__(self, values: Mapping[str, object] | None = None) -> None:
        self._values: dict[str, Value] = dict(values) if values is not None else {}  # type: ignore[arg-type]
        self._checked: object = None

    def __getitem__(self, name: str) -> Value:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __contains__(self, name: object) -> bool:
        return name in self._values

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Situation):
            return self._values == other._values
        if isinstance(other, Mapping):
            return self._values == dict(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash(frozenset(self._values.items()))

    def __repr__(self) -> str:
        return f"Situation({self._values!r})"

    @classmethod
    def plain(cls, values: Mapping[str, object]) -> Situation:
        """A situation with every numpy scalar of ``values`` converted to the Python value it equals."""
        return cls(plain_values(values))

    def replace(self, values: Mapping[str, Value]) -> Situation:
        """A new situation with ``values`` overriding this one's."""
        merged = dict(self._values)
        merged.update(values)
        return Situation(merged)

    def to_dict(self) -> dict[str, Value]:
        """A plain, JSON-serialisable copy."""
        return dict(self._values)
