"""Boolean connectives straight through the Z3 C API, with constant folding, in one Z3 context.

The graph encoding builds tens of thousands of small connectives; the Python API's argument coercion
dominates the time to build them, so these take Z3 booleans only and skip it.

Every check builds its formulas in a Z3 context of its own (:func:`fresh`): Z3 never shrinks what a
context has accumulated, and a long process checking graph after graph in the one main context got
about a third slower per graph, however few expressions it kept alive. A :class:`Logic` carries the
context with its own ``true`` and ``false``, which the folding recognises by identity.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import z3

__all__ = [
    "Logic",
    "fresh",
]


#: The C API does not check contexts (a foreign expression is undefined behaviour there), so these do.
_MISMATCH = "context mismatch: an expression of another Z3 context"


def _array(items: list[Any]) -> Any:
    array = (z3.Ast * len(items))()
    for index, item in enumerate(items):
        array[index] = item.as_ast()
    return array


class Logic:
    """One Z3 context and the folded connectives over its booleans.

    Everything one check compiles shares one ``Logic``: its ``true`` and ``false`` are single objects, so
    folding is an identity test, and every Z3 constant, literal and solver of the check is made with
    ``ctx``.
    """

    __slots__ = ("ctx", "false", "true")

    def __init__(self, ctx: Any) -> None:
        self.ctx = ctx
        self.true: Any = z3.BoolVal(True, ctx)
        self.false: Any = z3.BoolVal(False, ctx)

    def _fold(self, items: Iterable[Any], absorbing: Any, identity: Any, make: Callable[..., Any]) -> Any:
        """``make`` (Z3's n-ary and/or) over ``items``: ``absorbing`` if one is, ``identity`` dropped."""
        ctx = self.ctx
        kept = []
        for item in items:
            if item is absorbing:
                return absorbing
            if item is not identity:
                if item.ctx is not ctx:
                    raise z3.Z3Exception(_MISMATCH)
                kept.append(item)
        if not kept:
            return identity
        if len(kept) == 1:
            return kept[0]
        return z3.BoolRef(make(ctx.ref(), len(kept), _array(kept)), ctx)

    def conj(self, items: Iterable[Any]) -> Any:
        """And of Z3 booleans (``true`` for none)."""
        return self._fold(items, self.false, self.true, z3.Z3_mk_and)

    def disj(self, items: Iterable[Any]) -> Any:
        """Or of Z3 booleans (``false`` for none)."""
        return self._fold(items, self.true, self.false, z3.Z3_mk_or)

    def neg(self, item: Any) -> Any:
        """Not of a Z3 boolean."""
        if item is self.true:
            return self.false
        if item is self.false:
            return self.true
        ctx = self.ctx
        if item.ctx is not ctx:
            raise z3.Z3Exception(_MISMATCH)
        return z3.BoolRef(z3.Z3_mk_not(ctx.ref(), item.as_ast()), ctx)


def fresh() -> Logic:
    """A new Z3 context for one check, so that nothing it builds outlives it or slows the next."""
    return Logic(z3.Context())
