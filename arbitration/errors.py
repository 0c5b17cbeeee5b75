"""Specific exceptions of the arbitration core, each naming the variable, node or option at fault."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from arbitration.trace import Trace

__all__ = [
    "ArbitrationError",
    "CycleError",
    "DuplicateNameError",
    "ExpressionError",
    "GraphError",
    "MissingVariableError",
    "PlacedTwiceError",
    "ReentrantTickError",
    "SituationError",
    "UndeclaredVariableError",
    "UndefinedStateError",
    "VariableTypeError",
]


class ArbitrationError(Exception):
    """Base of every error raised by the arbitration core."""


class SituationError(ArbitrationError):
    """A situation does not fit the variables a condition reads."""

    def __init__(self, variable: str, message: str) -> None:
        super().__init__(message)
        self.variable = variable


class MissingVariableError(SituationError, KeyError):
    """A condition reads a variable the situation does not hold."""

    def __init__(self, variable: str) -> None:
        super().__init__(variable, f"situation has no value for variable {variable!r}")

    def __str__(self) -> str:
        return str(self.args[0])


class VariableTypeError(SituationError, TypeError):
    """A situation holds a value of the wrong type for a declared variable."""


class ExpressionError(ArbitrationError, TypeError):
    """An expression was built from operands that do not fit (e.g. ``real < "text"``)."""


class GraphError(ArbitrationError):
    """The structure of an arbitration graph is invalid; the message names the node."""

    def __init__(self, node: str, message: str) -> None:
        super().__init__(message)
        self.node = node


class DuplicateNameError(GraphError):
    """Two options of one graph share a name, so traces and proofs would be ambiguous."""


class PlacedTwiceError(GraphError):
    """One option instance was added to the graph twice; its state would be shared."""


class CycleError(GraphError):
    """Adding an arbitrator below itself would make the graph infinite."""


class UndeclaredVariableError(GraphError):
    """A condition of a node reads a variable that the domain does not declare."""

    def __init__(self, node: str, variable: str) -> None:
        super().__init__(
            node, f"condition of {node!r} reads variable {variable!r}, which the domain does not declare"
        )
        self.variable = variable


class ReentrantTickError(ArbitrationError):
    """A graph was ticked or reset from inside its own tick (by a command, hook, verifier or estimator).

    Raised instead of letting the inner call corrupt the outer tick's state (or wait for it forever).
    """

    def __init__(self, root: str) -> None:
        super().__init__(
            f"{root!r} was ticked or reset from inside its own tick (by a command, hook, verifier or "
            "estimator); a graph runs one tick at a time"
        )
        self.root = root


class UndefinedStateError(ArbitrationError):
    """No option of the root yielded a command this tick: the undefined state the paper rules out.

    Carries the tick's trace, so the cause (which options were applicable, which failed and why) can be read.
    """

    def __init__(self, root: str, trace: Trace) -> None:
        super().__init__(f"undefined state: no option of {root!r} yielded a command\n{trace.text()}")
        self.root = root
        self.trace = trace
