"""The lexical forms the CommonRoad schemas give numbers: ``xs:decimal`` and ``xs:integer``.

Python's ``float`` and ``int`` accept much more (``1_000``, full-width digits, ``1e5``, ``inf``,
non-breaking spaces); a text outside these forms is a breach of the format even when it converts.
Leading and trailing XML whitespace is allowed (the schema types collapse it).
"""

from __future__ import annotations

import re

__all__ = ["DECIMAL_CHARACTERS", "INTEGER_CHARACTERS", "is_decimal", "is_integer", "only_characters"]

_WHITESPACE = "[ \t\n\r]*"
_DECIMAL = re.compile(f"{_WHITESPACE}[+-]?(?:[0-9]+(?:\\.[0-9]*)?|\\.[0-9]+){_WHITESPACE}")
_INTEGER = re.compile(f"{_WHITESPACE}[+-]?[0-9]+{_WHITESPACE}")

DECIMAL_CHARACTERS = b"0123456789.+- \t\n\r"
"""Every character an ``xs:decimal`` text may hold."""
INTEGER_CHARACTERS = b"0123456789+- \t\n\r"
"""Every character an ``xs:integer`` text may hold."""


def is_decimal(text: str) -> bool:
    """Whether ``text`` is an ``xs:decimal`` (no exponent, no ``inf``/``nan``, ASCII digits only).

    Examples
    --------
    >>> is_decimal(" -1.5 "), is_decimal(".5"), is_decimal("1e5"), is_decimal("1_000")
    (True, True, False, False)
    """
    return _DECIMAL.fullmatch(text) is not None


def is_integer(text: str) -> bool:
    """Whether ``text`` is an ``xs:integer``.

    Examples
    --------
    >>> is_integer("+7"), is_integer("1.0"), is_integer("\\uff17")
    (True, False, False)
    """
    return (text.isascii() and text.isdigit()) or _INTEGER.fullmatch(text) is not None


def only_characters(texts: list[str], allowed: bytes) -> bool:
    """Whether all ``texts`` together hold no character outside ``allowed`` (ASCII).

    Within these characters Python's ``float`` accepts exactly the ``xs:decimal`` texts, and
    ``int`` exactly the ``xs:integer`` ones: a bulk reader checks the characters of many texts at
    once and leaves the structure (``1.2.3``, ``--1``) to the conversion, which refuses it.

    Examples
    --------
    >>> only_characters(["1.5", "-2"], DECIMAL_CHARACTERS), only_characters(["1_0"], DECIMAL_CHARACTERS)
    (True, False)
    """
    joined = "".join(texts)
    return joined.isascii() and not joined.encode("ascii").translate(None, allowed)
