"""The schema's lexical forms of numbers, and the bulk check that stands in for them."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.commonroad.lexical import (
    DECIMAL_CHARACTERS,
    INTEGER_CHARACTERS,
    is_decimal,
    is_integer,
    only_characters,
)


@pytest.mark.parametrize("text", ["0", "-1.5", "+.5", "1.", " 7 ", "\t3.25\n", "000.10"])
def test_decimals_in_the_schemas_form(text: str) -> None:
    assert is_decimal(text)


@pytest.mark.parametrize(
    "text",
    ["", ".", "+", "1e5", "1E5", "inf", "nan", "1_000", "\uff11", "\u00a01", "1 2", "0x10", "--1", "1.2.3"],
)
def test_texts_outside_the_decimal_form(text: str) -> None:
    assert not is_decimal(text)


@pytest.mark.parametrize(
    ("text", "valid"),
    [
        ("12", True),
        ("+7", True),
        (" -0 ", True),
        ("1.0", False),
        ("1_0", False),
        ("\uff17", False),
        ("", False),
    ],
)
def test_integers_in_the_schemas_form(text: str, valid: bool) -> None:
    assert is_integer(text) is valid


def _converts(convert: type, text: str) -> bool:
    try:
        convert(text)
    except ValueError:
        return False
    return True


@given(st.text(alphabet="0123456789.+-eE_ \t\n\r\u00a0\uff11xna", max_size=8))
def test_within_the_characters_conversion_accepts_exactly_the_lexical_form(text: str) -> None:
    """What the bulk readers rely on: after the character check, ``float`` and ``int`` refuse
    exactly the texts that are not in the schema's forms."""
    assert (only_characters([text], DECIMAL_CHARACTERS) and _converts(float, text)) == is_decimal(text)
    assert (only_characters([text], INTEGER_CHARACTERS) and _converts(int, text)) == is_integer(text)


def test_only_characters_looks_at_every_text() -> None:
    assert only_characters(["1", "2.5", "-3"], DECIMAL_CHARACTERS)
    assert not only_characters(["1", "2.5", "3e1"], DECIMAL_CHARACTERS)
    assert not only_characters(["1", "\u0661"], DECIMAL_CHARACTERS)  # an Arabic-Indic digit
    assert only_characters([], DECIMAL_CHARACTERS)
