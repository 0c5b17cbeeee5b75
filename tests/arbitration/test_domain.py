"""The operational design domain: declared variables, bounds as assumptions, checks."""

from __future__ import annotations

import doctest

import pytest

import arbitration.domain
from arbitration import Domain, ExpressionError, MissingVariableError, UndeclaredVariableError, boolean, real

V = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
TTC = real("lead.ttc", unit="s", low=0.0)
IMMINENT = boolean("collision.imminent")


def test_doctests() -> None:
    assert doctest.testmod(arbitration.domain).failed == 0


def test_bounds_count_as_assumptions() -> None:
    domain = Domain([V, TTC, IMMINENT], assumptions=[IMMINENT.implies(TTC < 2.0)])
    assert [str(c) for c in domain.bounds] == [
        "ego.velocity >= 0.0",
        "ego.velocity <= 60.0",
        "lead.ttc >= 0.0",
        "lead.ttc <= 1.7976931348623157e+308",  # the missing side: the largest float
    ]
    assert [str(c) for c in domain.all_assumptions()][-1] == "collision.imminent -> lead.ttc < 2.0"


def test_non_finite_reals_always_violate_the_domain() -> None:
    free = real("x")
    domain = Domain([free, TTC])
    assert domain.check({"x": 1e300, "lead.ttc": 0.0}) == ()
    assert len(domain.check({"x": float("nan"), "lead.ttc": 0.0})) == 2
    assert [str(c) for c in domain.check({"x": 0.0, "lead.ttc": float("inf")})] == [
        "lead.ttc <= 1.7976931348623157e+308"
    ]


def test_check_returns_the_violated_assumptions() -> None:
    domain = Domain([V, TTC, IMMINENT], assumptions=[IMMINENT.implies(TTC < 2.0)])
    ok = {"ego.velocity": 10.0, "lead.ttc": 1.0, "collision.imminent": True}
    assert domain.check(ok) == ()
    bad = {"ego.velocity": -1.0, "lead.ttc": 5.0, "collision.imminent": True}
    assert [str(c) for c in domain.check(bad)] == [
        "ego.velocity >= 0.0",
        "collision.imminent -> lead.ttc < 2.0",
    ]
    with pytest.raises(MissingVariableError, match=r"lead\.ttc"):
        domain.check({"ego.velocity": 1.0, "collision.imminent": False})


def test_conflicting_declarations_and_undeclared_assumptions() -> None:
    with pytest.raises(ExpressionError, match="declared twice"):
        Domain([V, real("ego.velocity", unit="m/s", low=0.0, high=70.0)])
    with pytest.raises(UndeclaredVariableError, match=r"lead\.ttc"):
        Domain([V], assumptions=[TTC > 0.0])
