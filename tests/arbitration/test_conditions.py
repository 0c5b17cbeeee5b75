"""Conditions as data: construction, printing, equality, evaluation and errors."""

from __future__ import annotations

import doctest
import math
from fractions import Fraction

import pytest
from hypothesis import assume, given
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
from arbitration.conditions import (
    Arithmetic,
    Comparison,
    Value,
    compile_condition,
    evaluate_term,
    evaluate_unchecked,
)
from tests.arbitration.comparisons import OPS, compare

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
    assert repr(boolean("b", description="why")) == "boolean('b', description='why')"
    assert repr(V < 1.0) == "(real('ego.velocity', unit='m/s', low=0.0, high=60.0) < 1.0)"


def _pasted(node: object) -> object:
    return eval(repr(node), vars(arbitration))


@pytest.mark.parametrize(
    "condition",
    [
        (V < 1.0) & (D < 30.0),
        IMMINENT | (N > 0),
        ~(V < 1.0),
        IMMINENT.implies(V <= 2 * D - 3),
        V - (D - 1.0) > 0,
        (V - D) - 1.0 > 0,
        AREA.eq("parking") | AREA.ne("urban"),
        arbitration.conditions.Constant(1.0) < V,
        arbitration.conditions.Constant(2) * 3 > V,
        -V >= -1.5,
        TRUE & FALSE,
        real("x", description="a 'quoted' \"name\"") > 0.1,
        (V * -1.0 < -0.0) & (D + 1e-300 > 5e-324),
    ],
)
def test_repr_pastes_back_as_an_equal_condition(condition: arbitration.conditions.Condition) -> None:
    assert _pasted(condition) == condition
    assert _pasted(condition.variables()[0] if condition.variables() else TRUE) is not None


@given(st.deferred(lambda: conditions()))
def test_repr_of_random_conditions_pastes_back(condition: arbitration.conditions.Condition) -> None:
    assert _pasted(condition) == condition
    assert repr(_pasted(condition)) == repr(condition)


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
    values: dict[str, Value] = {
        "ego.velocity": 0.5,
        "parking.distance": 12.0,
        "collision.imminent": False,
        "ego.area": "urban",
    }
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


def test_evaluation_is_exact_on_the_doubles() -> None:
    x, y = real("x"), real("y")
    condition = x + y >= 0.30000000000000004
    values = {"x": 0.1, "y": 0.2}
    # Doubles round 0.1 + 0.2 up to 0.30000000000000004; the exact sum of the two doubles is less.
    assert not condition.evaluate(values)
    assert condition.evaluate(values, exact=False)
    assert (Fraction(0.1) + Fraction(0.2) >= Fraction(0.30000000000000004)) is False
    third = float(Fraction(1, 3))
    assert (x <= third).evaluate({"x": third})
    assert not (x < third).evaluate({"x": third})


def test_float_literals_mean_the_double_not_the_decimal() -> None:
    x = real("x")
    # 3 * x == 0.3 with x the double 0.1: exact 3 * 0.1000000000000000055... is not the double 0.3.
    assert not (x * 3).eq(0.3).evaluate({"x": 0.1})
    assert (x * 3).ne(0.3).evaluate({"x": 0.1})
    assert (x * 3 > 0.3).evaluate({"x": 0.1})
    assert (x * 8).eq(1).evaluate({"x": 0.125})


def test_reproducer_one_atoms_are_complementary_on_the_reported_doubles() -> None:
    gap, v = real("lead.distance"), real("ego.velocity")
    values = {"lead.distance": 256.6973747998765, "ego.velocity": 50.665311091502886}
    cruise, brake = gap >= 0.1 * v * v, gap < v * v * 0.1
    # In doubles both are false (0.1 * v * v and v * v * 0.1 round differently); exactly, one holds.
    assert not cruise.evaluate(values, exact=False) and not brake.evaluate(values, exact=False)
    assert cruise.evaluate(values) != brake.evaluate(values)


def test_nan_and_infinity_are_read_in_ieee_doubles() -> None:
    x, y = real("x"), real("y")
    nan, inf = float("nan"), float("inf")
    for condition in (V < 1.0, V >= 1.0, ~(V < 1.0), V * 2 < 1.0, (V * 2).ne(1.0)):
        values = {"ego.velocity": nan}
        assert condition.evaluate(values) == condition.evaluate(values, exact=False)
        assert compile_condition(condition)(values) == evaluate_unchecked(condition, values)
    assert not (x - y < 0).evaluate({"x": inf, "y": inf})
    assert (x * 2 > 1e308).evaluate({"x": inf, "y": 0.0})
    assert not (x * y > 0).evaluate({"x": inf, "y": 0.0})  # inf * 0 is NaN


def test_overflow_of_finite_inputs_is_decided_exactly() -> None:
    x = real("x")
    big = 1.5e308
    # In doubles x * 2 overflows to inf and x * 2 - x is inf; exactly it is x.
    assert (x * 2 - x).eq(big).evaluate({"x": big})
    assert not (x * 2 - x).eq(big).evaluate({"x": big}, exact=False)
    assert (x * x > 1e308).evaluate({"x": big})


def test_integers_beyond_two_to_the_53_are_exact() -> None:
    k = integer("k")
    x = real("x")
    assert (k + 1 > 2**60).evaluate({"k": 2**60})
    assert not (k * 1.0 > 2**60).evaluate({"k": 2**60})
    assert (x + 1).eq(2**60 + 1).evaluate({"x": float(2**60)})
    assert (x + 0).ne(2**60 + 1).evaluate({"x": float(2**60)})
    assert (k * 0.5 > 10**400).evaluate({"k": 10**401})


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


wide = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(min_value=-1e-300, max_value=1e-300),
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 1.7976931348623157e308, 0.1, 0.2, 0.3, 1 / 3]),
    st.floats(),
)
# Products and sums whose double evaluation cancels or rounds twice.
ROUNDING = [
    (X + Y) - X,
    X * Y + Y,
    X * X - Y * Y,
    (X + Y) * (X - Y) - X * X,
    0.1 * X * X,
    X * 0.1 * Y - Y * X * 0.1,
    X + Y + 0.1,
]


@given(
    st.one_of(terms(), st.sampled_from(ROUNDING)),
    st.fixed_dictionaries({"x": wide, "y": wide, "b": st.booleans(), "k": st.integers(-3, 3)}),
    st.integers(-3, 3),
    st.sampled_from(OPS),
    st.booleans(),
)
def test_fast_path_agrees_with_the_exact_reference_at_the_boundary(
    term: object, values: dict[str, object], steps: int, op: str, at_exact: bool
) -> None:
    """The float filter next to the boundary: the constant is the term's value rounded once (or as the
    doubles compute it) and its nextafter neighbours, where a double evaluation is wrong most often."""
    if not isinstance(term, Arithmetic):
        term = term * 1.0  # type: ignore[operator]
    assert isinstance(term, Arithmetic)
    rounded = evaluate_term(term, values, exact=False)  # type: ignore[arg-type]
    if at_exact:
        exact = evaluate_term(term, values)  # type: ignore[arg-type]
        if isinstance(exact, Fraction) and abs(exact) < Fraction(1.7976931348623157e308):
            rounded = float(exact)
    assert isinstance(rounded, float)
    if not math.isfinite(rounded):
        rounded = 1.0
    for _ in range(abs(steps)):
        rounded = math.nextafter(rounded, math.inf if steps > 0 else -math.inf)
    assume(math.isfinite(rounded))
    condition = compare(term, op, rounded)
    assert compile_condition(condition)(values) == evaluate_unchecked(condition, values)  # type: ignore[arg-type]
    assert condition.evaluate(values) == evaluate_unchecked(condition, values)  # type: ignore[arg-type]


def test_far_from_the_boundary_the_filter_decides_alone(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[object] = []
    reference = arbitration.conditions.exact_comparison

    def counted(node: Comparison, values: object) -> bool:
        calls.append(node)
        return reference(node, values)  # type: ignore[arg-type]

    monkeypatch.setattr(arbitration.conditions, "exact_comparison", counted)
    condition = X * Y + 0.1 * X >= 2.5
    fast = compile_condition(condition)
    assert fast({"x": 3.0, "y": 1.0}) and not fast({"x": 1.0, "y": 1.0})
    assert calls == []
    exact_sum = real("p") + real("q") >= 0.30000000000000004
    # Doubles round 1e16 + 1 to 1e16 and say 0 > 0.5; exactly the difference is 1.
    assert compile_condition((X + Y) - X > 0.5)({"x": 1e16, "y": 1.0})
    assert not compile_condition(exact_sum)({"p": 0.1, "q": 0.2})
    assert calls[-1] == exact_sum


def test_atoms_of_one_shape_share_their_code_and_keep_their_constants() -> None:
    x, y = real("x"), real("y")
    arbitration.conditions._atom_code.cache_clear()
    near, far = compile_condition(x + y * 2.0 < -3.0), compile_condition(x + y * 2.0 < -5.0)
    assert arbitration.conditions._atom_code.cache_info().hits >= 1
    between = {"x": -4.0, "y": 0.0}
    assert near(between) and not far(between)
    assert near(between) == evaluate_unchecked(x + y * 2.0 < -3.0, between)
