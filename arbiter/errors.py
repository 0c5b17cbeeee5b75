"""The one error of the command line: an argument that names nothing usable (exit code 2)."""

from __future__ import annotations

__all__ = ["ArbiterError", "UsageError"]


class ArbiterError(Exception):
    """Root of the command line's exceptions."""


class UsageError(ArbiterError):
    """An option or argument that does not name an existing file, scenario, graph or value.

    The message names the option and lists what would have been accepted; sub-commands print it on
    one line and exit with code 2.
    """
