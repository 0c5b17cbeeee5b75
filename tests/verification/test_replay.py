"""Counterexamples are faithful at boundaries: exact rationals where no float will do."""

from __future__ import annotations

import json
from fractions import Fraction

from arbitration import Behavior, Domain, PriorityArbitrator, real
from verification import check, no_undefined_state
from verification.counterexample import as_runtime


def _third() -> tuple[PriorityArbitrator, Domain]:
    x = real("x", low=0.0, high=1.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Below", x * 3 < 1.0, command=lambda c: "below"))
    root.add(Behavior("Above", x * 3 > 1.0, command=lambda c: "above"))
    return root, Domain([x])


def test_a_boundary_no_float_hits_stays_exact_and_is_reproduced() -> None:
    root, domain = _third()
    result = no_undefined_state(root, domain)
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.situation["x"] == Fraction(1, 3)
    assert witness.reproduced, witness.text()
    assert witness.to_dict()["situation"]["x"] == "1/3"


def test_floats_are_preferred_where_they_are_exact() -> None:
    assert as_runtime(Fraction(1, 4)) == 0.25 and isinstance(as_runtime(Fraction(1, 4)), float)
    assert as_runtime(Fraction(1, 3)) == Fraction(1, 3)


def test_report_serialises_to_json() -> None:
    root, domain = _third()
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
    assert report.exit_code == 1
