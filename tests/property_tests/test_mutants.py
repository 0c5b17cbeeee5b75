"""The tester tested: deliberately broken graphs must fail the properties within the default budget.

The default budget is the first `BUDGET` seeded scenarios of the mutant's ODD slice (what
``arbiter fuzz --examples 12`` runs on that slice). A catch counts only where the unbroken
reference graph keeps the property on the same scenario: a property that fails on both says
nothing about the mutant. `CAUGHT` names the mutants the budget catches; the others stay strict
``xfail`` (under ``-m slow``) until it does.

"cost without hysteresis" is live but safe: no safety property tells it from the reference. In
`automated_driving` every option of a cost arbitrator but the two lane followers is placed
non-interruptable and commits from the tick after it is chosen (a lane change while its signal is fresh
or it straddles the boundary, a merge phase while its gap lasts, EmergencyStop whenever invocable or
moving, EvadeObject whenever a collision is predicted), so `Arbitrator.try_kept` holds it and no
cost is compared against it until its maneuver is over. The hysteresis thus decides only while a
lane follower is active: whether it is left for a maneuver cheaper by at most the hysteresis (a
speed gain between ``J_LC_MANEUVER`` and ``J_LC_MANEUVER`` plus the hysteresis, 5 to 7 km/h in town,
5 to 8 on the highway); in AVOID_COLLISION_IN_LAST_RESORT it never decides. The mutant changes lanes
a little more eagerly and cannot flip-flop: what it leaves a follower for commits at once.
`test_hysteresis_decides_only_while_a_lane_follower_is_active` and
`test_without_hysteresis_only_when_a_follower_is_left_changes` check both halves on the budget; the
baseline comparison (``arbiter fuzz --baseline``) shows the difference, the properties could only by
restating the hysteresis itself.

"lane-change gaps near zero" is not caught by the budget either. Its earlier catch (seed 9 of its
slice, `rss_gap_to_follower`) was the property's own mistake: the ego passed from a lanelet to its
successor, its outline over both, which the property took for the end of a lane change (now
`StepMetrics.within_lane`). On its slice the ego rarely changes lanes with anyone behind it in the
target lane: traffic starts ahead of the ego but for the first 30 m of road, and the mutant's lane
changes are those of the reference, sooner. A slice with traffic coming from behind in the lanes
the route needs is what would show it.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from lxml import etree

from behaviors.graphs import automated_driving, situation
from property_tests import GeneratedScenario, check_all
from property_tests.baseline import compare
from property_tests.shrink import Shrunk, shrink_seed
from property_tests.strategies import build_scenario, seeded_scenario
from scenario_library.commonroad import read_bytes, to_bytes
from simulation import Experiment, RunResult, simulate
from tests.property_tests.mutants import _EMERGING, MUTANTS, Mutant, no_hysteresis
from tests.scenario_library.commonroad.support import schema_2020a

BUDGET = 12
"""Seeded scenarios per mutant."""

CAUGHT: frozenset[str] = frozenset(
    {
        "fallback removed",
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
            m,
            marks=pytest.mark.xfail(strict=True, reason="not caught by the budget: see the module docstring"),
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
    run = simulate(smallest.scenario, mutant.build(), situation, duration=mutant.odd.duration)
    failed = next(v for v in check_all(run) if v.property in mutant.caught_by and not v.holds)
    sizes = (
        f"{mutant.name}: {len(smallest.scenario.obstacles)} obstacles, {smallest.road.lanes} lanes, "
        f"{smallest.road.total_length:.0f} m of road, {mutant.odd.duration:.0f} s run, "
        f"{failed.property} fails at t={failed.time or 0.0:.1f} s"
    )
    print(sizes)
    assert len(smallest.scenario.obstacles) <= mutant.shrinks_to, sizes
    assert smallest.road.lanes == mutant.odd.lanes.low, smallest
    for index in range(len(smallest.traffic.actors)):  # no object can go alone: ddmin ran to the end
        actors = smallest.traffic.actors[:index] + smallest.traffic.actors[index + 1 :]
        fewer = build_scenario(smallest.road, replace(smallest.traffic, actors=actors), mutant.odd)
        assert len(fewer.scenario.obstacles) < len(smallest.scenario.obstacles)
        assert not _catches(mutant, fewer), f"{sizes}: actor {index} could go"
    data = to_bytes(smallest.scenario)
    assert read_bytes(data) == smallest.scenario
    schema = schema_2020a()
    assert schema.validate(etree.fromstring(data)), schema.error_log.last_error


def _no_hysteresis() -> Mutant:
    return next(m for m in MUTANTS if m.name == "cost without hysteresis")


def _hysteresis_decisions(run: RunResult) -> list[tuple[str, str, bool]]:
    """Where the hysteresis decided a tick of ``run``: (cost arbitrator, its active option, whether
    that option is interruptable) for each tick on which the active option was costed, a rival was
    cheaper, and the active one was kept."""
    found = []
    for record in run.ticks:
        assert record.decision is not None
        for node in record.decision.trace.tree.walk():
            if node.kind != "cost":
                continue
            costed = [child for child in node.children if child.cost is not None]
            active = next((child for child in costed if child.active), None)
            if active is None or active.cost is None or not active.chosen:
                continue
            if min(child.cost for child in costed if child.cost is not None) < active.cost:
                found.append((node.name, active.name, active.interruptable))
    return found


@pytest.mark.slow
def test_hysteresis_decides_only_while_a_lane_follower_is_active() -> None:
    decided: list[tuple[str, str, bool]] = []
    last_resort_ticks = 0
    for odd in (_no_hysteresis().odd, _EMERGING):
        for seed in range(BUDGET):
            run = simulate(
                seeded_scenario(seed, odd).scenario, automated_driving(), situation, duration=odd.duration
            )
            decided += _hysteresis_decisions(run)
            last_resort_ticks += sum("AVOID_COLLISION_IN_LAST_RESORT" in record.path for record in run.ticks)
    assert decided, "the hysteresis never decided: the check below would say nothing"
    assert last_resort_ticks, "the last-resort branch never drove: its hysteresis was not exercised"
    assert all(interruptable for _, _, interruptable in decided), sorted(set(decided))
    assert not [d for d in decided if d[0] == "AVOID_COLLISION_IN_LAST_RESORT"]


@pytest.mark.slow
def test_without_hysteresis_only_when_a_follower_is_left_changes() -> None:
    mutant = _no_hysteresis()
    differences = []
    for seed in range(BUDGET):
        ours, theirs = Experiment(no_hysteresis(), situation), Experiment(automated_driving(), situation)
        found = compare(
            seeded_scenario(seed, mutant.odd).scenario, ours, theirs, mutant.odd.duration, seed=seed
        )
        if found is not None:
            differences.append(found)
    assert differences, "the mutant drove as the reference everywhere: it would be equivalent"
    for found in differences:
        assert not found.verdicts, found  # the same verdicts: no property can tell them apart
        assert found.parted is not None
        left = [name for name, start in found.theirs if start < found.parted][-1]
        assert left in ("FollowEgoLane", "FollowHighwayLane"), found  # the mutant left a follower sooner
