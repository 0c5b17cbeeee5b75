"""Cost arbitration with hysteresis (paper III-D), including the paper's point E."""

from __future__ import annotations

import doctest
import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import pytest

import arbitration.cost
from arbitration import Candidate, CostArbitrator, GraphError, PriorityArbitrator, integer, real
from arbitration.behavior import Behavior
from arbitration.conditions import Term
from arbitration.cost import beats
from tests.arbitration.dummies import Dummy, situation


def estimator_from(costs: dict[str, float]) -> Any:
    def estimate(candidates: Sequence[Candidate], context: Any) -> list[float]:
        return [costs[candidate.option.name] for candidate in candidates]

    return estimate


def test_doctests() -> None:
    assert doctest.testmod(arbitration.cost).failed == 0


def test_lowest_cost_wins() -> None:
    a, b = Dummy("A"), Dummy("B")
    arbitrator = CostArbitrator("URBAN_DRIVING", estimator_from({"A": 2.0, "B": 1.0}))
    arbitrator.add(a).add(b)
    decision = arbitrator.tick(situation(a, b, invocable=("A", "B")))
    assert decision.path == ("URBAN_DRIVING", "B")
    assert decision.trace.node("A").cost == 2.0
    assert decision.trace.node("B").cost == 1.0


def test_estimator_sees_all_candidates_with_command_and_active_flag() -> None:
    seen: list[list[tuple[str, Any, bool]]] = []

    def estimate(candidates: Sequence[Candidate], context: Any) -> list[float]:
        seen.append([(c.option.name, c.command, c.active) for c in candidates])
        return [1.0 if c.option.name == "A" else 2.0 for c in candidates]

    a, b, c = Dummy("A"), Dummy("B"), Dummy("C")
    arbitrator = CostArbitrator("ARB", estimate)
    arbitrator.add(a, interruptable=True).add(b).add(c)
    arbitrator.tick(situation(a, b, c, invocable=("A", "B")))
    arbitrator.tick(situation(a, b, c, invocable=("A", "B")))
    assert seen[0] == [("A", "A", False), ("B", "B", False)]
    assert seen[1] == [("A", "A", True), ("B", "B", False)]


def hysteresis_graph(costs: dict[str, float]) -> tuple[CostArbitrator, Dummy, Dummy]:
    a, b = Dummy("A"), Dummy("B")
    arbitrator = CostArbitrator("ARB", estimator_from(costs), hysteresis=1.0)
    arbitrator.add(a, interruptable=True).add(b, interruptable=True)
    return arbitrator, a, b


def test_hysteresis_keeps_the_active_option_against_a_slightly_cheaper_rival() -> None:
    costs = {"A": 0.0, "B": 1.0}
    arbitrator, a, b = hysteresis_graph(costs)
    assert arbitrator.tick(situation(a, b, invocable=("A", "B"))).path[-1] == "A"
    costs["B"] = -0.9  # cheaper by 0.9, less than the hysteresis
    assert arbitrator.tick(situation(a, b, invocable=("A", "B"))).path[-1] == "A"
    costs["B"] = -1.0  # cheaper by exactly the hysteresis: not more, so A stays
    assert arbitrator.tick(situation(a, b, invocable=("A", "B"))).path[-1] == "A"


def test_hysteresis_switches_when_the_rival_is_cheaper_by_more() -> None:
    costs = {"A": 0.0, "B": 1.0}
    arbitrator, a, b = hysteresis_graph(costs)
    arbitrator.tick(situation(a, b, invocable=("A", "B")))
    costs["B"] = -1.5
    assert arbitrator.tick(situation(a, b, invocable=("A", "B"))).path[-1] == "B"
    assert (a.losses, b.gains) == (1, 1)


def test_without_hysteresis_the_choice_follows_the_cost() -> None:
    a, b = Dummy("A"), Dummy("B")
    costs = {"A": 0.0, "B": 1.0}
    arbitrator = CostArbitrator("ARB", estimator_from(costs))
    arbitrator.add(a, interruptable=True).add(b, interruptable=True)
    arbitrator.tick(situation(a, b, invocable=("A", "B")))
    costs["B"] = -0.01
    assert arbitrator.tick(situation(a, b, invocable=("A", "B"))).path[-1] == "B"


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "cheap", None, True])
def test_nan_or_infinite_cost_rejects_the_option_and_is_recorded(bad: object) -> None:
    a, b = Dummy("A"), Dummy("B")
    arbitrator = CostArbitrator("ARB", estimator_from({"A": bad, "B": 5.0}))  # type: ignore[dict-item]
    arbitrator.add(a).add(b)
    decision = arbitrator.tick(situation(a, b, invocable=("A", "B")))
    assert decision.path[-1] == "B"
    node = decision.trace.node("A")
    assert node.cost_rejected is not None and not node.chosen
    assert decision.trace.node("B").cost_rejected is None


def test_committed_non_interruptable_option_keeps_control_regardless_of_cost() -> None:
    costs = {"A": 0.0, "B": 10.0}
    a, b = Dummy("A"), Dummy("B")
    arbitrator = CostArbitrator("ARB", estimator_from(costs))
    arbitrator.add(a).add(b)
    arbitrator.tick(situation(a, b, invocable=("A", "B")))
    costs["B"] = -100.0
    decision = arbitrator.tick(situation(a, b, invocable=("A", "B"), committed=("A",)))
    assert decision.path[-1] == "A"


def test_failing_command_is_not_costed() -> None:
    a, b = Dummy("A"), Dummy("B")
    a.fail = True
    arbitrator = CostArbitrator("ARB", estimator_from({"A": 0.0, "B": 1.0}))
    arbitrator.add(a).add(b)
    decision = arbitrator.tick(situation(a, b, invocable=("A", "B")))
    assert decision.path[-1] == "B"
    assert decision.trace.node("A").cost is None
    assert decision.trace.node("A").error is not None


def test_raising_estimator_loses_the_arbitrators_tick() -> None:
    def estimate(candidates: Sequence[Candidate], context: Any) -> list[float]:
        raise ZeroDivisionError("no costs today")

    a, stop = Dummy("A"), Dummy("SafeStop")
    urban = CostArbitrator("URBAN", estimate)
    urban.add(a)
    root = PriorityArbitrator("ROOT")
    root.add(urban).add(stop)
    decision = root.tick(situation(a, stop, invocable=("A", "SafeStop")))
    assert decision.path == ("ROOT", "SafeStop")
    assert decision.trace.node("URBAN").error == "cost estimation raised ZeroDivisionError: no costs today"
    assert decision.trace.node("A").attempted


def urban_under_a_root(estimate: Any) -> tuple[PriorityArbitrator, Any]:
    a, b, stop = Dummy("A"), Dummy("B"), Dummy("SafeStop")
    urban = CostArbitrator("URBAN", estimate)
    urban.add(a).add(b)
    root = PriorityArbitrator("ROOT")
    root.add(urban).add(stop)
    return root, situation(a, b, stop, invocable=("A", "B", "SafeStop"))


@pytest.mark.parametrize(
    "result",
    [
        {0: 5.0, 1: 1.0},  # a dict of the right length: its keys must not be taken as costs
        {"A": 1.0, "B": 2.0},
        {1.0, 2.0},
        "12",
        b"12",
        iter([1.0, 2.0]),
        (cost for cost in [1.0, 2.0]),
        1.0,
        None,
    ],
    ids=["dict-int-keys", "dict", "set", "str", "bytes", "iterator", "generator", "number", "none"],
)
def test_an_estimator_result_that_is_not_a_sequence_of_costs_loses_the_arbitrators_tick(
    result: object,
) -> None:
    root, values = urban_under_a_root(lambda candidates, context: result)
    decision = root.tick(values)
    assert decision.path == ("ROOT", "SafeStop")
    error = decision.trace.node("URBAN").error
    assert error == (
        f"cost estimator of 'URBAN' returned a {type(result).__name__}, not a sequence of 2 costs "
        "(one per candidate)"
    )
    assert decision.trace.node("A").cost is None and decision.trace.node("A").attempted


def test_an_estimator_result_of_the_wrong_length_loses_the_arbitrators_tick() -> None:
    root, values = urban_under_a_root(lambda candidates, context: [1.0, 2.0, 3.0])
    decision = root.tick(values)
    assert decision.path == ("ROOT", "SafeStop")
    assert decision.trace.node("URBAN").error == "cost estimator of 'URBAN' returned 3 costs for 2 candidates"


@pytest.mark.parametrize("kind", ["tuple", "range", "numpy"])
def test_tuples_and_one_dimensional_arrays_are_sequences_of_costs(kind: str) -> None:
    results: dict[str, Any] = {"tuple": (2.0, 1.0), "range": range(2, 0, -1)}
    if kind == "numpy":
        numpy = pytest.importorskip("numpy")
        results["numpy"] = numpy.array([2.0, 1.0])
    root, values = urban_under_a_root(lambda candidates, context: results[kind])
    decision = root.tick(values)
    assert decision.path == ("ROOT", "URBAN", "B")
    assert decision.trace.node("A").cost == 2.0 and decision.trace.node("B").cost == 1.0


def test_a_two_dimensional_array_is_not_a_sequence_of_costs() -> None:
    numpy = pytest.importorskip("numpy")
    root, values = urban_under_a_root(lambda candidates, context: numpy.array([[2.0], [1.0]]))
    decision = root.tick(values)
    assert decision.path == ("ROOT", "SafeStop")
    error = decision.trace.node("URBAN").error
    assert error is not None and error.startswith(
        "cost estimator of 'URBAN' returned a ndarray, not a sequence"
    )


def test_verifier_rejection_falls_to_the_next_cheapest() -> None:
    a, b, c = Dummy("A"), Dummy("B"), Dummy("C")
    arbitrator = CostArbitrator(
        "ARB",
        estimator_from({"A": 1.0, "B": 2.0, "C": 3.0}),
        verifier=lambda command, context: command != "A",
    )
    arbitrator.add(a).add(b).add(c)
    decision = arbitrator.tick(situation(a, b, c, invocable=("A", "B", "C")))
    assert decision.path[-1] == "B"
    assert decision.trace.node("A").verification is False


def test_symbolic_costs_without_an_estimator() -> None:
    x = real("x", low=0.0, high=10.0)
    arbitrator = CostArbitrator("ARB", hysteresis=0.5)
    arbitrator.add(Behavior("Left", invocation=True, command=lambda c: "l"), cost=x, interruptable=True)
    arbitrator.add(
        Behavior("Right", invocation=True, command=lambda c: "r"), cost=5.0 - x, interruptable=True
    )
    assert arbitrator.tick({"x": 1.0}).path[-1] == "Left"
    assert arbitrator.tick({"x": 2.6}).path[-1] == "Left"  # Right cheaper by 0.2 < hysteresis
    assert arbitrator.tick({"x": 3.0}).path[-1] == "Right"
    with pytest.raises(GraphError, match="needs a cost= term"):
        arbitrator.add(Behavior("Other", invocation=True, command=lambda c: "o"))


def kmh(value: float) -> float:
    return value / 3.6


def test_paper_point_e() -> None:
    """v_hat 25.0 and 33.4 km/h with one and zero lane changes needed: J = -15.0 and -28.4."""
    lane_change_needed, lane_change_maneuver = kmh(10.0), kmh(5.0)
    estimates = {"FollowEgoLane": (kmh(25.0), 1, False), "ChangeLaneRight": (kmh(33.4), 0, True)}

    def urban_cost(candidates: Sequence[Candidate], context: Any) -> list[float]:
        costs = []
        for candidate in candidates:
            v_hat, needed, changes = estimates[candidate.option.name]
            costs.append(-v_hat + needed * lane_change_needed + (lane_change_maneuver if changes else 0.0))
        return costs

    follow, right = Dummy("FollowEgoLane"), Dummy("ChangeLaneRight")
    urban = CostArbitrator("URBAN_DRIVING", urban_cost, hysteresis=kmh(1.0))
    urban.add(follow, interruptable=True).add(right, interruptable=True)
    decision = urban.tick(situation(follow, right, invocable=("FollowEgoLane", "ChangeLaneRight")))
    assert decision.path == ("URBAN_DRIVING", "ChangeLaneRight")
    assert decision.trace.node("FollowEgoLane").cost == pytest.approx(kmh(-15.0))
    assert decision.trace.node("ChangeLaneRight").cost == pytest.approx(kmh(-28.4))


# --- exact costs and hysteresis ------------------------------------------------------------------

CA, CB = real("cost.a"), real("cost.b")


def symbolic_pair(hysteresis: float, cost_a: Term = CA, cost_b: Term = CB) -> CostArbitrator:
    arbitrator = CostArbitrator("ARB", hysteresis=hysteresis)
    arbitrator.add(Behavior("A", invocation=True, command=lambda c: "a"), cost=cost_a, interruptable=True)
    arbitrator.add(Behavior("B", invocation=True, command=lambda c: "b"), cost=cost_b, interruptable=True)
    return arbitrator


def path_from_a(arbitrator: CostArbitrator, values: dict[str, float]) -> tuple[str, ...]:
    arbitrator.reset()
    arbitrator.active_index = 0
    return arbitrator.tick(values).path


def test_hysteresis_is_decided_on_the_exact_difference() -> None:
    # In doubles 1.0 - 0.3 rounds to 0.7, so 0.7 < 1.0 - 0.3 is false; exactly, the double 0.7 is
    # below 1.0 minus the double 0.3 (which is below 3/10), so B takes over, as the Z3 model says.
    assert not 0.7 < 1.0 - 0.3
    assert path_from_a(symbolic_pair(0.3), {"cost.a": 1.0, "cost.b": 0.7}) == ("ARB", "B")
    # The same with estimated costs.
    arbitrator = CostArbitrator("ARB", estimator_from({"A": 1.0, "B": 0.7}), hysteresis=0.3)
    arbitrator.add(Dummy("A"), interruptable=True).add(Dummy("B"), interruptable=True)
    arbitrator.active_index = 0
    values = situation(*arbitrator_dummies(arbitrator), invocable=("A", "B"))
    assert arbitrator.tick(values).path == ("ARB", "B")


def arbitrator_dummies(arbitrator: CostArbitrator) -> list[Dummy]:
    return [placement.option for placement in arbitrator.options]  # type: ignore[misc]


@pytest.mark.parametrize("steps", [-2, -1, 0, 1, 2])
@pytest.mark.parametrize(("active", "hysteresis"), [(1.0, 0.3), (0.3, 0.1), (1e16, 1.0), (5e-324, 5e-324)])
def test_hysteresis_at_the_boundary_agrees_with_fractions(
    steps: int, active: float, hysteresis: float
) -> None:
    rival = active - hysteresis
    for _ in range(abs(steps)):
        rival = math.nextafter(rival, math.inf if steps > 0 else -math.inf)
    expected = Fraction(rival) < Fraction(active) - Fraction(hysteresis)
    assert beats(rival, active, hysteresis) is expected
    winner = "B" if expected else "A"
    assert path_from_a(symbolic_pair(hysteresis), {"cost.a": active, "cost.b": rival}) == ("ARB", winner)


def test_symbolic_cost_terms_are_compared_exactly() -> None:
    # 0.1 + 0.2 (doubles) is 0.30000000000000004 rounded, a little more exactly; cost B is that double.
    arbitrator = symbolic_pair(0.0, cost_a=CA + 0.2, cost_b=CB)
    arbitrator.reset()
    decision = arbitrator.tick({"cost.a": 0.1, "cost.b": 0.30000000000000004})
    assert decision.path == ("ARB", "A")  # exactly 0.1 + 0.2 < 0.30000000000000004
    assert decision.trace.node("A").cost == 0.30000000000000004  # shown as the nearest double


def test_huge_integer_costs_are_exact_and_beyond_doubles_not_infinite() -> None:
    n, m = integer("n"), integer("m")
    arbitrator = symbolic_pair(0.0, cost_a=n, cost_b=m)
    arbitrator.reset()
    assert arbitrator.tick({"n": 2**60 + 1, "m": 2**60}).path == ("ARB", "B")
    assert arbitrator.tick({"n": 10**400, "m": 10**400 + 1}).path == ("ARB", "A")
    assert arbitrator.tick({"n": 10**400, "m": 10**400 + 1}).trace.node("A").cost_rejected is None
