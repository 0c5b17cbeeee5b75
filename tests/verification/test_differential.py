"""The verifier against the runtime: a proof is never contradicted by a sampled tick, every
counterexample is reproduced, and Z3 and the runtime give every atom and every hysteresis test the same
truth on doubles, above all on doubles next to the boundary (nextafter neighbours, products and sums
that round, huge and tiny magnitudes, -0.0), where an evaluation in rounded doubles goes wrong."""

from __future__ import annotations

import math
import random
from collections.abc import Iterator, Mapping
from fractions import Fraction
from typing import Any

import z3
from hypothesis import assume, given
from hypothesis import strategies as st

from arbitration import (
    TRUE,
    Arbitrator,
    Behavior,
    CostArbitrator,
    Domain,
    PriorityArbitrator,
    Situation,
    UndefinedStateError,
    iter_options,
    real,
)
from arbitration.conditions import Comparison, Condition, EnumVariable, Term, evaluate_term, variables_of
from arbitration.graph import leaves
from tests.arbitration.comparisons import OPS, compare
from tests.verification.graphs import XS, atoms, domain, graphs, random_situation, random_state
from verification import active, bounded, invariant, no_dead_behavior, no_undefined_state, selected
from verification.compile import Compiler, rational
from verification.invariants import claim_holds
from verification.replay import runtime_values, set_active
from verification.session import Budget, open_session

SAMPLES = 40


# --------------------------------------------------------------------------------------------------
# Doubles next to a boundary


def _double(rng: random.Random, low: float = -4.0, high: float = 4.0) -> float:
    """A double of [low, high]: uniform, a dyadic grid point, a tiny magnitude, a signed zero or a bound."""
    pick = rng.random()
    if pick < 0.5:
        return rng.uniform(low, high)
    if pick < 0.65:
        return rng.choice([-0.0, 0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-300, -1e-300])
    if pick < 0.8:
        return rng.choice([low, high, 0.1, 0.2, 0.3, 1 / 3, -0.7, 2.5])
    return math.ldexp(rng.random(), rng.randint(-60, 2)) * rng.choice([1, -1])


def _nudged(value: float, rng: random.Random) -> float:
    for _ in range(rng.randint(0, 3)):
        value = math.nextafter(value, rng.choice([math.inf, -math.inf]))
    return value


def _terms_of(root: Arbitrator) -> list[Term]:
    """Every ``left - right`` of a graph's atoms, and every cost difference a cost arbitrator tests."""
    found: list[Term] = []
    for option in iter_options(root):
        if isinstance(option, Behavior):
            for condition in (option.invocation, option.commitment):
                found += [
                    a.left - a.right
                    for a in condition.atoms()
                    if isinstance(a, Comparison) and not isinstance(a.left, EnumVariable)
                ]
        if isinstance(option, CostArbitrator):
            costs = [p.cost for p in option.options if p.cost is not None]
            found += [a - (b - option.hysteresis) for a in costs for b in costs if a is not b]
            found += [a - b for a in costs for b in costs if a is not b]
    return found


def _onto_boundary(term: Term, values: dict[str, Any], rng: random.Random) -> None:
    """Move one real variable of ``term`` so that ``term`` is (about) zero, then a few ulps off."""
    names = [v.name for v in variables_of(term) if v.kind == "real"]
    if not names:
        return
    name = rng.choice(names)
    base = evaluate_term(term, values)
    values[name] = values[name] + 1
    slope = evaluate_term(term, values) - base  # type: ignore[operator]
    values[name] = values[name] - 1
    if not slope:
        return
    target = float(Fraction(values[name]) - Fraction(base) / Fraction(slope))
    values[name] = min(4.0, max(-4.0, _nudged(target, rng)))


def boundary_situation(root: Arbitrator, rng: random.Random) -> dict[str, Any]:
    """A situation of the domain whose doubles lie next to the boundary of one atom or cost test."""
    values = random_situation(rng)
    for x in XS:
        values[x.name] = _double(rng)
    terms = _terms_of(root)
    if terms:
        _onto_boundary(rng.choice(terms), values, rng)
    return values


def _situations(root: Arbitrator, rng: random.Random) -> Iterator[dict[str, Any]]:
    for number in range(SAMPLES):
        yield random_situation(rng) if number % 2 else boundary_situation(root, rng)


def _runtime_path(
    root: Arbitrator, situation: Mapping[str, object], state: dict[str, str]
) -> tuple[str, ...] | None:
    root.reset()
    set_active(root, state)
    try:
        return root.tick(Situation(runtime_values(situation))).path
    except UndefinedStateError:
        return None


@given(graphs(), st.integers(0, 2**32 - 1))
def test_no_undefined_state_agrees_with_runtime(root: Arbitrator, seed: int) -> None:
    result = no_undefined_state(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample")
    if result.status == "proved":
        rng = random.Random(seed)
        for situation in _situations(root, rng):
            state = random_state(root, rng)
            assert _runtime_path(root, situation, state) is not None, (situation, state)
    else:
        witness = result.counterexample
        assert witness is not None and witness.reproduced, witness.text() if witness else result
        assert _runtime_path(root, witness.situation, witness.active) is None


@given(graphs(), atoms(), st.data(), st.integers(0, 2**32 - 1))
def test_selection_invariant_agrees_with_runtime(
    root: Arbitrator, atom: object, data: st.DataObject, seed: int
) -> None:
    names = [leaf.name for leaf in leaves(root)]
    target = data.draw(st.sampled_from(names))
    claim = atom.implies(selected(target))  # type: ignore[attr-defined]
    result = invariant("random", claim).check(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample")
    if result.status == "proved":
        rng = random.Random(seed)
        for situation in _situations(root, rng):
            state = random_state(root, rng)
            path = _runtime_path(root, situation, state)
            assert claim_holds(root, claim, situation, state, path), (situation, state, path)
    else:
        witness = result.counterexample
        assert witness is not None and witness.reproduced, witness.text() if witness else result


@given(graphs(), st.integers(0, 2**32 - 1))
def test_dead_behaviors_are_exactly_those_the_model_cannot_select(root: Arbitrator, seed: int) -> None:
    """Liveness is asked from the initial state: a leaf no single tick can select is dead, and so is one
    that only a state no run reaches could select (the option after a dead one in a sequence); the
    runtime, ticked from the initial state, never selects a leaf reported dead."""
    result = no_dead_behavior(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample", "bounded")
    session = open_session(root, domain(), Budget(30))
    tick = session.tick
    never = {
        leaf.name
        for leaf in leaves(root)
        if session.ask(z3.And(tick.selected[leaf.name], z3.Not(tick.active[leaf.name]))) == "unsat"
    }
    dead = set(result.details.get("dead", []))
    assert never <= dead
    for witness in result.counterexamples:
        assert witness.reproduced, witness.text()
    rng = random.Random(seed)
    for situation in _situations(root, rng):
        try:
            path = root.tick(situation).path
        except UndefinedStateError:  # graphs without a total fallback have undefined states
            continue
        assert not path or path[-1] not in dead, (situation, path)


@given(graphs(max_depth=2))
def test_robust_counterexamples_are_reproduced(root: Arbitrator) -> None:
    result = no_undefined_state(root, domain(), robust=True, timeout_s=30)
    assert result.status in ("proved", "counterexample")
    if result.status == "counterexample":
        witness = result.counterexample
        assert witness is not None
        assert witness.reproduced, witness.text()


@given(graphs(max_depth=2))
def test_bounded_counterexamples_are_replayed_tick_by_tick(root: Arbitrator) -> None:
    steps = {"x0": 0.5, "x1": 1.0}
    for result in bounded(root, domain(), 3, steps=steps, timeout_s=30):
        assert result.status in ("proved", "counterexample", "bounded", "vacuous")
        for witness in result.counterexamples:
            assert witness.reproduced, witness.text()
            assert witness.active == {}


# --------------------------------------------------------------------------------------------------
# Atoms: Z3's truth against the runtime's, on doubles at the boundary

P, Q, R = real("p"), real("q"), real("r")

# Terms whose double evaluation rounds (sums, products, cancellation); each pair is equal over the reals.
EQUAL_FORMS: list[tuple[Term, Term]] = [
    (0.1 * P * P, P * P * 0.1),
    ((P + Q) + R, P + (Q + R)),
    (P * (Q + R), P * Q + P * R),
    ((P + Q) * (P - Q), P * P - Q * Q),
    (P * Q * R, R * (Q * P)),
    ((P - Q) + Q, P + 0),
    (P * 3 - Q * 0.3, 3 * P - 0.3 * Q),
]
FORMS = [form for pair in EQUAL_FORMS for form in pair]


def _wide(rng: random.Random) -> float:
    """A double of any magnitude: uniform, huge, tiny, subnormal, signed zero, or a decimal literal."""
    pick = rng.random()
    if pick < 0.3:
        return rng.uniform(-100.0, 100.0)
    if pick < 0.5:
        return math.ldexp(rng.random(), rng.randint(-1074, 1023)) * rng.choice([1, -1])
    if pick < 0.7:
        return rng.choice([0.0, -0.0, 5e-324, 1e-300, 1e154, 1e300, 0.1, 0.2, 0.3, 1 / 3, 50.665311091502886])
    return rng.uniform(-1.0, 1.0) * 10.0 ** rng.randint(-20, 20)


def _z3_truth(condition: Condition, values: dict[str, Any]) -> bool:
    """The truth Z3 gives ``condition`` with every variable fixed to the exact value of its double."""
    compiler = Compiler()
    expression = compiler.condition(condition)
    pins = [(compiler.constants[name], rational(values[name], compiler.ctx)) for name in compiler.constants]
    answer = z3.simplify(z3.substitute(expression, *pins))
    assert z3.is_true(answer) or z3.is_false(answer), answer
    return bool(z3.is_true(answer))


@given(
    st.sampled_from(FORMS),
    st.sampled_from(OPS),
    st.booleans(),
    st.integers(0, 2**32 - 1),
)
def test_atoms_agree_with_z3_next_to_their_boundary(term: Term, op: str, at_exact: bool, seed: int) -> None:
    rng = random.Random(seed)
    values = {name: _wide(rng) for name in ("p", "q", "r")}
    bound = evaluate_term(term, values, exact=False)
    exact = evaluate_term(term, values)
    if at_exact and isinstance(exact, Fraction) and abs(exact) < Fraction(1.7976931348623157e308):
        bound = float(exact)
    assume(isinstance(bound, float) and math.isfinite(bound))
    assert isinstance(bound, float)
    condition = compare(term, op, _nudged(bound, rng))
    assert condition.evaluate(values) == _z3_truth(condition, values), (condition, values)


@given(st.sampled_from(EQUAL_FORMS), st.integers(0, 2**32 - 1))
def test_complementary_arithmetic_never_leaves_an_undefined_state(pair: tuple[Term, Term], seed: int) -> None:
    """Reproducer 1 generalised: ``f >= c`` and ``g < c`` with f = g over the reals cover every double."""
    first, second = pair
    rng = random.Random(seed)
    values = {name: _wide(rng) for name in ("p", "q", "r")}
    rounded = evaluate_term(first, values, exact=False)
    assume(isinstance(rounded, float) and math.isfinite(rounded))
    assert isinstance(rounded, float)
    bound = _nudged(rounded, rng)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Cruise", invocation=first >= bound, command=lambda c: "cruise"))
    root.add(Behavior("Brake", invocation=second < bound, command=lambda c: "brake"))
    assert no_undefined_state(root, Domain([P, Q, R]), timeout_s=30).status == "proved"
    root.tick(values)  # must not raise UndefinedStateError


GAP = real("lead.distance", low=0.0, high=1000.0)
SPEED = real("ego.velocity", low=0.0, high=60.0)


def _reproducer_one() -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT", domain=Domain([GAP, SPEED]))
    root.add(Behavior("Cruise", invocation=GAP >= 0.1 * SPEED * SPEED, command=lambda c: "cruise"))
    root.add(Behavior("Brake", invocation=GAP < SPEED * SPEED * 0.1, command=lambda c: "brake"))
    return root


def test_reproducer_one_is_proved_and_the_tick_never_raises() -> None:
    root = _reproducer_one()
    assert no_undefined_state(root, root.domain).status == "proved"
    assert root.tick({"lead.distance": 256.6973747998765, "ego.velocity": 50.665311091502886}).path == (
        "ROOT",
        "Brake",
    )
    rng = random.Random(1)
    for _ in range(2000):
        speed = rng.uniform(0.0, 60.0)
        gap = _nudged(rng.choice([0.1 * speed * speed, speed * speed * 0.1]), rng)
        if 0.0 <= gap <= 1000.0:
            root.tick({"lead.distance": gap, "ego.velocity": speed})


# --------------------------------------------------------------------------------------------------
# The hysteresis test: Z3's choice against the runtime's, at the boundary

CA, CB = real("cost.a", low=-1e6, high=1e6), real("cost.b", low=-1e6, high=1e6)


def _hysteresis_graph(hysteresis: float, cost_a: Term) -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT", domain=Domain([CA, CB]))
    arbitrator = CostArbitrator("ARB", hysteresis=hysteresis)
    arbitrator.add(Behavior("A", TRUE, command=lambda c: "a"), cost=cost_a, interruptable=True)
    arbitrator.add(Behavior("B", TRUE, command=lambda c: "b"), cost=CB, interruptable=True)
    root.add(arbitrator)
    return root


def _z3_takes_over(root: PriorityArbitrator, values: dict[str, float]) -> bool:
    session = open_session(root, root.domain, Budget(30))
    tick = session.tick
    pins = z3.And(
        [session.compiler.constants[n] == rational(v, session.compiler.ctx) for n, v in values.items()]
    )
    goal = z3.And(pins, tick.active["ARB"], tick.active["A"])
    can_b = session.ask(z3.And(goal, tick.selected["B"]))
    can_a = session.ask(z3.And(goal, tick.selected["A"]))
    assert {can_a, can_b} == {"sat", "unsat"}, (can_a, can_b)
    return can_b == "sat"


@given(
    st.sampled_from([0.3, 0.1, 1.0, 0.7, 1e-9, 5e-324, 0.0, 123.456]),
    st.sampled_from(["plain", "sum"]),
    st.integers(0, 2**32 - 1),
)
def test_hysteresis_agrees_with_z3_next_to_its_boundary(hysteresis: float, shape: str, seed: int) -> None:
    rng = random.Random(seed)
    cost_a: Term = CA if shape == "plain" else CA + 0.1
    active = rng.choice(
        [1.0, 0.7, 0.3, rng.uniform(-1e3, 1e3), math.ldexp(rng.random(), rng.randint(-40, 10))]
    )
    rounded = evaluate_term(cost_a, {"cost.a": active}, exact=False)
    assert isinstance(rounded, float)
    rival = _nudged(rounded - hysteresis, rng)
    values = {"cost.a": active, "cost.b": rival}
    root = _hysteresis_graph(hysteresis, cost_a)
    set_active(root, {"ROOT": "ARB", "ARB": "A"})
    runtime = root.tick(values).path == ("ROOT", "ARB", "B")
    assert runtime == _z3_takes_over(root, values), values


def test_reproducer_two_the_hysteresis_claim_holds_at_run_time() -> None:
    root = _hysteresis_graph(0.3, CA)
    claim = (CA.eq(1.0) & CB.eq(0.7) & active("A")).implies(selected("B"))
    assert invariant("hysteresis", claim).check(root).status == "proved"
    state = {"ROOT": "ARB", "ARB": "A"}
    path = _runtime_path(root, {"cost.a": 1.0, "cost.b": 0.7}, state)
    assert path == ("ROOT", "ARB", "B")
    assert claim_holds(root, claim, {"cost.a": 1.0, "cost.b": 0.7}, state, path)
