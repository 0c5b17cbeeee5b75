"""Specific exceptions of the verifier, each naming the option, variable or expression at fault."""

from __future__ import annotations

__all__ = [
    "BadPropertyError",
    "DomainMismatchError",
    "ModelBuildTimeout",
    "UndeclaredGraphVariableError",
    "UnknownOptionError",
    "UnsupportedExpressionError",
    "VerificationError",
]


class VerificationError(Exception):
    """Base of every error raised by :mod:`verification` for bad input."""


class UnknownOptionError(VerificationError, KeyError):
    """A claim or a property names an option the graph does not have."""

    def __init__(self, option: str, root: str) -> None:
        super().__init__(f"no option named {option!r} in the graph of {root!r}")
        self.option = option
        self.root = root

    def __str__(self) -> str:
        return str(self.args[0])


class UnsupportedExpressionError(VerificationError, TypeError):
    """An expression node the Z3 compiler does not know (e.g. a user-defined Condition subclass)."""


class UndeclaredGraphVariableError(VerificationError):
    """The graph reads a variable the domain does not declare, so no proof can be stated over it."""

    def __init__(self, node: str, variable: str) -> None:
        super().__init__(
            f"condition of {node!r} reads variable {variable!r}, which the domain does not declare"
        )
        self.node = node
        self.variable = variable


class BadPropertyError(VerificationError, ValueError):
    """A property was asked with arguments that cannot be checked (e.g. ``k < 1``)."""


class DomainMismatchError(VerificationError):
    """A proof was asked under a domain other than the root's own, which is the one the runtime monitors."""

    def __init__(self, root: str, given: str, own: str) -> None:
        super().__init__(
            f"root {root!r} monitors its own domain {own}; a proof under another domain ({given}) would "
            "not be true of the running graph: pass no domain, or build the root with that domain"
        )
        self.root = root


class ModelBuildTimeout(VerificationError):
    """The budget ran out while the graph's formulas were being built (before any solver question)."""
