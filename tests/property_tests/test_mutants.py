"""The tester tested: deliberately broken graphs must fail the properties within the default budget.

The default budget is the first `BUDGET` seeded scenarios of the mutant's ODD slice (what
``arbiter fuzz --examples 12`` runs on that slice). A catch counts only where the unbroken
reference graph keeps the property on the same scenario: a property that fails on both says
nothing about the mutant. `CAUGHT` names the mutants the budget catches; the others stay strict
``xfail`` (under ``-m slow``) until it does: "cost without hysteresis" needs near-equal lane costs
that the graph's own gap conditions almost never let arise in generated traffic.
"""

from __future__ import annotations

import pytest
from lxml import etree

from behaviors.graphs import situation
from property_tests import GeneratedScenario, check_all
from property_tests.shrink import Shrunk, shrink_seed
from property_tests.strategies import seeded_scenario
from scenario_library.commonroad import read_bytes, to_bytes
from simulation import simulate
from tests.property_tests.mutants import MUTANTS, Mutant
from tests.scenario_library.commonroad.support import schema_2020a

BUDGET = 12
"""Seeded scenarios per mutant."""

CAUGHT: frozenset[str] = frozenset(
    {
        "fallback removed",
        "lane-change gaps near zero",
        "emergency below a non-interruptable branch",
        "SafeStop's stop distance halved",
    }
)
"""Mutants the default budget catches today."""


def first_catch(mutant: Mutant) -> int | None:
    """The first seed whose run breaks a property the mutant should break while the reference keeps it."""
    return next((seed for seed in range(BUDGET) if _catches(mutant, seeded_scenario(seed, mutant.odd))), None)


@pytest.mark.parametrize("mutant", [m for m in MUTANTS if m.name in CAUGHT], ids=lambda m: m.name)
def test_the_default_budget_catches_the_mutant(mutant: Mutant) -> None:
    assert first_catch(mutant) is not None


@pytest.mark.slow
@pytest.mark.parametrize(
    "mutant",
    [
        pytest.param(
            m, marks=pytest.mark.xfail(strict=True, reason="the default budget does not catch it yet")
        )
        for m in MUTANTS
        if m.name not in CAUGHT
    ],
    ids=lambda m: m.name,
)
def test_mutants_not_yet_caught(mutant: Mutant) -> None:
    assert first_catch(mutant) is not None


def _catches(mutant: Mutant, generated: GeneratedScenario) -> bool:
    run = simulate(generated.scenario, mutant.build(), situation, duration=mutant.odd.duration)
    wanted = {v.property for v in check_all(run) if not v.holds} & set(mutant.caught_by)
    if not wanted:
        return False
    reference = simulate(generated.scenario, mutant.reference(), situation, duration=mutant.odd.duration)
    return bool(wanted & {v.property for v in check_all(reference) if v.holds})


def shrunk(mutant: Mutant) -> Shrunk:
    """The first catching seed's scenario, shrunk while it still catches the mutant."""
    seed = first_catch(mutant)
    assert seed is not None, f"{mutant.name} is not caught"
    return shrink_seed(seed, mutant.odd, lambda generated: _catches(mutant, generated), 80)


@pytest.mark.slow
@pytest.mark.parametrize("mutant", [m for m in MUTANTS if m.name in CAUGHT], ids=lambda m: m.name)
def test_a_caught_mutant_shrinks_to_a_small_scenario_that_validates(mutant: Mutant) -> None:
    smallest = shrunk(mutant).generated
    assert len(smallest.scenario.obstacles) <= 3, smallest
    assert smallest.road.lanes == mutant.odd.lanes.low, smallest
    data = to_bytes(smallest.scenario)
    assert read_bytes(data) == smallest.scenario
    schema = schema_2020a()
    assert schema.validate(etree.fromstring(data)), schema.error_log.last_error
