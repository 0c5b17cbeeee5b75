"""The thin command line: ``arbiter verify | simulate | fuzz | report | safety-case``.

`main` is the entry point (``python -m arbiter``); `resolve` turns a ``MODULE:ATTR`` reference into
the object it names; `ArbiterError` is the root of every error raised here, `UsageError` the one for
a bad command line.
"""

from arbiter.cli import main
from arbiter.errors import ArbiterError, UsageError
from arbiter.resolve import call_factory, resolve

__all__ = ["ArbiterError", "UsageError", "call_factory", "main", "resolve"]
