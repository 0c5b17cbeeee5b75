"""``MODULE:ATTR`` arguments: the one resolver every sub-command uses.

``ATTR`` may be dotted (``graphs.urban``). Whatever goes wrong while importing the module (it does not
exist, it has a syntax error, importing it raises), looking the attribute up or calling a factory
becomes a `UsageError` that names the option and the spec, so a bad argument always exits with code 2
and one line (``arbiter verify``, ``simulate``, ``fuzz``, ``replay`` and ``safety-case`` alike).
"""

from __future__ import annotations

import importlib
import inspect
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
    where = f"{option} {spec!r}"
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise UsageError(f"{where}: cannot import {module_name!r} ({_described(error)})") from None
    except SyntaxError as error:
        place = f"{error.filename}, line {error.lineno}: {error.msg}"
        raise UsageError(f"{where}: module {module_name!r} has a syntax error: {place}") from None
    except Exception as error:  # the module's own code raised while importing: a bad argument, not a crash
        raise UsageError(f"{where}: importing {module_name!r} raised {_described(error)}") from None
    value: Any = module
    for part in attribute.split("."):
        try:
            value = getattr(value, part)
        except AttributeError:
            raise UsageError(f"{where}: module {module_name!r} has no attribute {attribute!r}") from None
    return value


def call_factory(value: Any, spec: str, option: str = "--graph") -> Any:
    """``value()`` for a zero-argument factory; one that needs arguments, or any exception it
    raises, becomes a `UsageError`."""
    where = f"{option} {spec!r}"
    try:
        signature: inspect.Signature | None = inspect.signature(value)
    except (TypeError, ValueError):  # a builtin without a signature: just call it
        signature = None
    if signature is not None:
        try:
            signature.bind()
        except TypeError as error:
            raise UsageError(f"{where}: a factory must take no arguments ({error})") from None
    try:
        return value()
    except Exception as error:
        raise UsageError(f"{where}: building it raised {_described(error)}") from None


def _described(error: BaseException) -> str:
    text = str(error).strip()
    return f"{type(error).__name__}: {text}" if text else type(error).__name__
