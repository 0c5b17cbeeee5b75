"""Proofs hold under the domain the runtime monitors: the root's own; results name the domain."""

from __future__ import annotations

import pytest

from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, real
from verification import DomainMismatchError, check, invariant, no_undefined_state, selected
from verification.session import Budget, graph_domain

V = real("v", low=0.0, high=10.0)


def _root(domain: Domain | None) -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT", domain=domain)
    root.add(Behavior("Fast", V > 5.0, command=lambda c: "fast"))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    return root


def test_a_root_with_a_domain_proves_under_it() -> None:
    domain = Domain([V])
    root = _root(domain)
    assert graph_domain(root, None) is domain
    assert graph_domain(root, domain) is domain
    result = no_undefined_state(root)
    assert result.status == "proved"
    assert result.domain.startswith("the domain of 'ROOT', monitored every tick")


def test_another_domain_is_refused() -> None:
    root = _root(Domain([V]))
    narrower = Domain([V], assumptions=[V < 5.0])
    with pytest.raises(DomainMismatchError, match="monitors its own domain"):
        no_undefined_state(root, narrower)
    with pytest.raises(DomainMismatchError):
        check(root, narrower)


def test_the_driving_graph_refuses_a_domain_that_assumes_away_collisions() -> None:
    """Reproducer 4: under an extra ~collision.imminent, "EmergencyStop never gains control" would be
    proved, while the running graph, which monitors only its own domain, selects EmergencyStop."""
    from behaviors.graphs import automated_driving
    from behaviors.situation import COLLISION_IMMINENT, DOMAIN

    root = automated_driving()
    narrower = Domain(list(DOMAIN.variables.values()), assumptions=(*DOMAIN.assumptions, ~COLLISION_IMMINENT))
    claim = invariant("no emergency stop", ~selected("EmergencyStop"))
    with pytest.raises(DomainMismatchError):
        claim.check(root, narrower)
    assert claim.check(root, DOMAIN, timeout_s=120).status == "counterexample"


def test_a_root_without_a_domain_says_its_proof_is_not_monitored() -> None:
    root = _root(None)
    result = no_undefined_state(root, Domain([V]))
    assert "does not monitor" in result.domain


def test_an_infinite_budget_never_overflows() -> None:
    assert Budget(float("inf")).remaining_ms() > 0
