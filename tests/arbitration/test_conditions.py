"""Conditions as data: construction, printing, equality, evaluation and errors."""

from __future__ import annotations

import doctest
from fractions import Fraction

import pytest
from hypothesis import given
from hypothesis import strategies as st

import arbitration.conditions
from arbitration import (
    FALSE,
    TRUE,
    ExpressionError,
    MissingVariableError,
    Situation,
    VariableTypeError,
    boolean,
    enum,
    integer,
    real,
)
from arbitration.conditions import compile_condition, evaluate_unchecked

V = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
D = real("parking.distance", unit="m", low=0.0)
N = integer("route.lane_changes_needed", low=0, high=5)
IMMINENT = boolean("collision.imminent")
AREA = enum("ego.area", ("urban", "highway", "parking"))


def test_doctests() -> None:
    assert doctest.testmod(arbitration.conditions).failed == 0


def test_str_reads_like_the_paper() -> None:
    assert str((V < 1.0) & (D < 30.0)) == "ego.velocity < 1.0 & parking.distance < 30.0"
    assert str(IMMINENT | (N > 0)) == "collision.imminent | route.lane_changes_needed > 0"
    assert str(~(V < 1.0)) == "~(ego.velocity < 1.0)"
    assert str(((V < 1.0) & IMMINENT) | AREA.eq("parking")) == (
        "(ego.velocity < 1.0 & collision.imminent) | ego.area == 'parking'"
    )
    assert (
        str(IMMINENT.implies(V <= 2 * D - 3))
        == "collision.imminent -> ego.velocity <= 2 * parking.distance - 3"
    )
    assert str(V - (D - 1.0) > 0) == "ego.velocity - (parking.distance - 1.0) > 0"


def test_repr_prints_the_constructor_call() -> None:
    assert repr(V) == "real('ego.velocity', unit='m/s', low=0.0, high=60.0)"
    assert repr(N) == "integer('route.lane_changes_needed', low=0, high=5)"
    assert repr(AREA) == "enum('ego.area', ('urban', 'highway', 'parking'))"


def test_structural_equality_and_hashing() -> None:
    first = (V < 1.0) & (D < 30.0)
    second = (real("ego.velocity", unit="m/s", low=0.0, high=60.0) < 1.0) & (D < 30.0)
    assert first == second
    assert hash(first) == hash(second)
    assert first != ((V < 1.0) & (D < 31.0))
    assert len({first, second}) == 1


def test_conjunctions_flatten() -> None:
    condition = (V < 1.0) & (D < 30.0) & IMMINENT
    assert len(condition.items) == 3  # type: ignore[attr-defined]


def test_evaluation() -> None:
    values = {"ego.velocity": 0.5, "parking.distance": 12.0, "collision.imminent": False, "ego.area": "urban"}
    assert ((V < 1.0) & (D < 30.0)).evaluate(values)
    assert not IMMINENT.evaluate(values)
    assert AREA.eq("urban").evaluate(values)
    assert AREA.ne("parking").evaluate(values)
    assert IMMINENT.implies(V > 100).evaluate(values)
    assert (V * 2 + D - 3 > 9.5).evaluate(values)
    assert TRUE.evaluate({}) and not FALSE.evaluate({})


def test_missing_variable_is_named() -> None:
    with pytest.raises(MissingVariableError, match=r"parking\.distance") as caught:
        (D < 30.0).evaluate({"ego.velocity": 1.0})
    assert caught.value.variable == "parking.distance"


@pytest.mark.parametrize(
    ("condition", "value"),
    [(V < 1.0, "fast"), (V < 1.0, True), (IMMINENT, 1.0), (N > 0, 1.5), (AREA.eq("urban"), "garage")],
)
def test_wrong_type_is_named(condition: arbitration.conditions.Condition, value: object) -> None:
    name = condition.variables()[0].name
    with pytest.raises(VariableTypeError, match=name):
        condition.evaluate({name: value})  # type: ignore[dict-item]


def test_bad_expressions_are_refused() -> None:
    with pytest.raises(ExpressionError):
        _ = V < "fast"
    with pytest.raises(ExpressionError):
        _ = AREA < 1
    with pytest.raises(ExpressionError):
        AREA.eq("garage")
    with pytest.raises(ExpressionError):
        _ = float("nan") > V
    with pytest.raises(ExpressionError, match="depends on the situation"):
        bool(V < 1.0)
    with pytest.raises(ExpressionError):
        real("x", low=2.0, high=1.0)
    with pytest.raises(ExpressionError):
        enum("e", ())


def test_atoms_and_explanation() -> None:
    condition = ((V < 1.0) & (D < 30.0)) | IMMINENT
    assert [str(atom) for atom in condition.atoms()] == [
        "ego.velocity < 1.0",
        "parking.distance < 30.0",
        "collision.imminent",
    ]
    explanation = condition.explain(
        {"ego.velocity": 0.5, "parking.distance": 40.0, "collision.imminent": False}
    )
    assert explanation.value is False
    assert [str(atom) for atom in explanation.held()] == ["ego.velocity < 1.0"]
    assert [str(atom) for atom in explanation.failed()] == ["parking.distance < 30.0", "collision.imminent"]
    assert "parking.distance < 30.0 [failed]" in str(explanation)


def test_exact_evaluation_follows_rational_arithmetic() -> None:
    x, y = real("x"), real("y")
    condition = x + y >= 0.30000000000000004
    values = {"x": 0.1, "y": 0.2}
    # Floating point rounds 0.1 + 0.2 up to 0.30000000000000004; the exact sum of the two doubles is less.
    assert condition.evaluate(values)
    assert not condition.evaluate(values, exact=True)
    assert (Fraction(0.1) + Fraction(0.2) >= Fraction(0.30000000000000004)) is False
    third = float(Fraction(1, 3))
    assert (x <= third).evaluate({"x": third}, exact=True)
    assert not (x < third).evaluate({"x": third}, exact=True)


def test_nan_makes_comparisons_false_in_both_paths() -> None:
    values = {"ego.velocity": float("nan")}
    for condition in (V < 1.0, V >= 1.0, ~(V < 1.0)):
        assert condition.evaluate(values) == evaluate_unchecked(condition, values)
        assert condition.evaluate(values, exact=True) == condition.evaluate(values)


def test_situation_is_an_immutable_mapping() -> None:
    situation = Situation({"ego.velocity": 3.0})
    assert situation["ego.velocity"] == 3.0
    assert dict(situation) == {"ego.velocity": 3.0}
    with pytest.raises(TypeError):
        situation["ego.velocity"] = 1.0  # type: ignore[index]
    assert situation.replace({"ego.velocity": 0.0})["ego.velocity"] == 0.0
    assert situation["ego.velocity"] == 3.0
    assert repr(situation) == "Situation({'ego.velocity': 3.0})"


# --- compiled and interpreted evaluation agree ---------------------------------------------------

X, Y = real("x", low=-10.0, high=10.0), real("y", low=-10.0, high=10.0)
B = boolean("b")
K = integer("k", low=-3, high=3)

numbers_ = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, width=32)


def terms() -> st.SearchStrategy[object]:
    base = st.one_of(st.just(X), st.just(Y), st.just(K), numbers_.map(lambda value: X * 0 + value))
    return st.recursive(
        base,
        lambda inner: st.one_of(
            st.tuples(inner, inner).map(lambda pair: pair[0] + pair[1]),
            st.tuples(inner, inner).map(lambda pair: pair[0] - pair[1]),
            st.tuples(inner, numbers_).map(lambda pair: pair[0] * pair[1]),
        ),
        max_leaves=4,
    )


def conditions() -> st.SearchStrategy[arbitration.conditions.Condition]:
    comparison = st.tuples(terms(), st.sampled_from(["<", "<=", ">", ">="]), numbers_).map(
        lambda item: {
            "<": lambda a, b: a < b,
            "<=": lambda a, b: a <= b,
            ">": lambda a, b: a > b,
            ">=": lambda a, b: a >= b,
        }[item[1]](item[0], item[2])
    )
    atom = st.one_of(comparison, st.just(B))
    return st.recursive(
        atom,
        lambda inner: st.one_of(
            st.tuples(inner, inner).map(lambda pair: pair[0] & pair[1]),
            st.tuples(inner, inner).map(lambda pair: pair[0] | pair[1]),
            inner.map(lambda item: ~item),
            st.tuples(inner, inner).map(lambda pair: pair[0].implies(pair[1])),
        ),
        max_leaves=6,
    )


@given(
    conditions(),
    st.fixed_dictionaries({"x": numbers_, "y": numbers_, "b": st.booleans(), "k": st.integers(-3, 3)}),
)
def test_compiled_evaluation_agrees_with_the_reference(condition: object, values: dict[str, object]) -> None:
    assert isinstance(condition, arbitration.conditions.Condition)
    assert compile_condition(condition)(values) == evaluate_unchecked(condition, values)  # type: ignore[arg-type]
