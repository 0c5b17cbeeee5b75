"""Counterexamples are situations the runtime can receive: doubles, replayed as they are."""

from __future__ import annotations

import json
from fractions import Fraction

import pytest

from arbitration import Behavior, Domain, PriorityArbitrator, real
from verification import check, no_undefined_state
from verification.counterexample import Counterexample, Tick, as_runtime, runtime_typed


def _third() -> tuple[PriorityArbitrator, Domain]:
    """Undefined exactly at x = 1/3, which no double is."""
    x = real("x", low=0.0, high=1.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Below", x * 3 < 1.0, command=lambda c: "below"))
    root.add(Behavior("Above", x * 3 > 1.0, command=lambda c: "above"))
    return root, Domain([x])


def _reproducer_three() -> tuple[PriorityArbitrator, Domain]:
    """A: x*3 >= 1, B: x <= 0.3333333333333333; only reals strictly between the two are uncovered."""
    x = real("x", low=0.0, high=1.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("A", x * 3 >= 1, command=lambda c: "a"))
    root.add(Behavior("B", x <= 0.3333333333333333, command=lambda c: "b"))
    return root, Domain([x])


def _near_third() -> tuple[PriorityArbitrator, Domain]:
    """Uncovered on (1/3 - 2**-50, 1/3), where doubles do lie: a true counterexample."""
    x = real("x", low=0.0, high=1.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("A", x * 3 >= 1, command=lambda c: "a"))
    root.add(Behavior("B", x <= 1 / 3 - 2**-50, command=lambda c: "b"))
    return root, Domain([x])


@pytest.mark.parametrize("graph", [_third, _reproducer_three])
def test_a_witness_no_double_reaches_is_no_counterexample(graph: object) -> None:
    root, domain = graph()  # type: ignore[operator]
    assert no_undefined_state(root, domain).status == "proved"


def test_reproducer_three_is_proved_by_the_session_itself() -> None:
    root, domain = _reproducer_three()
    assert no_undefined_state(root, domain).status == "proved"


def test_a_true_boundary_counterexample_is_made_of_doubles_and_replayed() -> None:
    root, domain = _near_third()
    result = no_undefined_state(root, domain)
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.reproduced, witness.text()
    x = witness.situation["x"]
    assert type(x) is float and 1 / 3 - 2**-50 < x < Fraction(1, 3)
    assert witness.runtime_situation and witness.commands_stubbed
    assert root.tick({"x": 0.0}).path == ("ROOT", "B")
    with pytest.raises(Exception, match="no option"):
        root.reset()
        root.tick({"x": x})


def test_the_replay_says_what_it_confirms() -> None:
    tick = Tick(situation={"x": 0.5}, active={}, expected=("ROOT", "A"), observed=("ROOT", "A"))
    witness = Counterexample((tick,), True, "summary")
    assert witness.confirms.startswith("selection reproduced, commands stubbed")
    assert "commands stubbed" in witness.text()
    data = witness.to_dict()
    assert data["commands_stubbed"] is True and data["runtime_situation"] is True
    exact = Counterexample((Tick({"x": Fraction(1, 3)}, {}, None, None),), False, "s")
    assert not exact.runtime_situation and "NOT" not in exact.text() and "cannot receive" in exact.text()


def test_runtime_values_are_doubles_where_a_double_is_the_number() -> None:
    assert as_runtime(Fraction(1, 4)) == 0.25 and isinstance(as_runtime(Fraction(1, 4)), float)
    assert as_runtime(Fraction(1, 3)) == Fraction(1, 3)
    assert as_runtime(Fraction(2**60 + 1)) == Fraction(2**60 + 1)
    assert runtime_typed({"x": 0.5, "n": 3, "b": True, "mode": "urban"})
    assert not runtime_typed({"x": Fraction(1, 3)})


def test_report_serialises_to_json() -> None:
    root, domain = _near_third()
    report = check(root, domain, k=None)
    data = json.loads(report.to_json())
    assert data["status"] == "counterexample"
    assert {r["name"] for r in data["results"]} >= {
        "no_undefined_state",
        "fallback_reachable",
        "no_dead_behavior",
    }
    first = data["results"][0]
    assert first["counterexamples"][0]["reproduced"] is True
    assert first["counterexamples"][0]["confirms"].startswith("selection reproduced, commands stubbed")
    assert report.exit_code == 1
