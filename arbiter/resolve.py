"""``MODULE:ATTR`` arguments: the one resolver every sub-command uses.

``ATTR`` may be dotted (``graphs.urban``). Whatever goes wrong while importing the module (it does not
exist, it has a syntax error, importing it raises) or looking the attribute up becomes a `UsageError`
that names the option and the spec, so a bad argument always exits with code 2 and one line.
"""

from __future__ import annotations

import importlib
from typing import Any

from arbiter.errors import UsageError

__all__ = ["call_factory", "resolve"]


def resolve(spec: str, option: str = "--graph") -> Any:
    """The object ``spec`` (``module:attr``) names.

    Examples
    --------
    >>> resolve("math:pi")
    3.141592653589793
    >>> resolve("math")
    Traceback (most recent call last):
    ...
    arbiter.errors.UsageError: --graph needs MODULE:ATTR, got 'math'
    """
    module_name, colon, attribute = spec.partition(":")
    if not colon or not module_name or not attribute:
        raise UsageError(f"{option} needs MODULE:ATTR, got {spec!r}")
    try:
        module = importlib.import_module(module_name)
    except Exception as error:  # an import that fails in any way is a bad argument, not a crash
        reason = f"{type(error).__name__}: {error}"
        raise UsageError(f"{option} {spec!r}: cannot import {module_name!r} ({reason})") from None
    value: Any = module
    for part in attribute.split("."):
        try:
            value = getattr(value, part)
        except AttributeError:
            missing = f"module {module_name!r} has no attribute {attribute!r}"
            raise UsageError(f"{option} {spec!r}: {missing}") from None
    return value


def call_factory(value: Any, spec: str, option: str = "--graph") -> Any:
    """``value()`` for a zero-argument factory; any exception it raises becomes a `UsageError`."""
    try:
        return value()
    except Exception as error:
        raise UsageError(f"{option} {spec!r}: building it failed ({type(error).__name__}: {error})") from None
