"""Boolean connectives straight through the Z3 C API, with constant folding.

The graph encoding builds tens of thousands of small connectives; the Python API's argument coercion
dominates the time to build them, so these take Z3 booleans only and skip it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import z3

__all__ = [
    "FALSE",
    "TRUE",
    "conj",
    "disj",
    "neg",
]

TRUE: Any = z3.BoolVal(True)
FALSE: Any = z3.BoolVal(False)


def _array(items: list[Any]) -> Any:
    array = (z3.Ast * len(items))()
    for index, item in enumerate(items):
        array[index] = item.as_ast()
    return array


def _fold(items: Iterable[Any], absorbing: Any, identity: Any, make: Callable[..., Any]) -> Any:
    """``make`` (Z3's n-ary and/or) over ``items``: ``absorbing`` if one is, ``identity`` dropped."""
    kept = []
    for item in items:
        if item is absorbing:
            return absorbing
        if item is not identity:
            kept.append(item)
    if not kept:
        return identity
    if len(kept) == 1:
        return kept[0]
    ctx = kept[0].ctx
    return z3.BoolRef(make(ctx.ref(), len(kept), _array(kept)), ctx)


def conj(items: Iterable[Any]) -> Any:
    """And of Z3 booleans (TRUE for none)."""
    return _fold(items, FALSE, TRUE, z3.Z3_mk_and)


def disj(items: Iterable[Any]) -> Any:
    """Or of Z3 booleans (FALSE for none)."""
    return _fold(items, TRUE, FALSE, z3.Z3_mk_or)


def neg(item: Any) -> Any:
    """Not of a Z3 boolean."""
    if item is TRUE:
        return FALSE
    if item is FALSE:
        return TRUE
    ctx = item.ctx
    return z3.BoolRef(z3.Z3_mk_not(ctx.ref(), item.as_ast()), ctx)
