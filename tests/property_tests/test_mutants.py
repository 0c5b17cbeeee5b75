"""The tester tested: deliberately broken graphs must fail the properties within the default budget.

The default budget is the first `BUDGET` seeded scenarios of the mutant's ODD slice (what
``arbiter fuzz --examples 12`` runs). No mutant is caught by it yet: a removed fallback needs a
situation where nothing else applies (the ODD has no lane ends or exits yet), the others need denser
critical events than the generator draws, and the one property that fires on reckless lane changes
(the RSS distance) fires on the unbroken graph too. The tests run under ``-m slow`` as strict
``xfail``: the day a mutant is caught its marker must go, and `CAUGHT` names it.
"""

from __future__ import annotations

import pytest

from behaviors.graphs import situation
from property_tests import check_all
from property_tests.strategies import seeded_scenario
from simulation import simulate
from tests.property_tests.mutants import MUTANTS, Mutant

BUDGET = 12
"""Seeded scenarios per mutant."""

CAUGHT: frozenset[str] = frozenset()
"""Mutants the default budget catches today."""


def first_catch(mutant: Mutant) -> tuple[int, list[str]] | None:
    """The first seed whose run breaks a property the mutant should break, with what broke."""
    for seed in range(BUDGET):
        generated = seeded_scenario(seed, mutant.odd)
        run = simulate(generated.scenario, mutant.build(), situation, duration=mutant.odd.duration)
        broken = [v.property for v in check_all(run) if not v.holds]
        if any(name in mutant.caught_by for name in broken):
            return seed, broken
    return None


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
