"""Shrinking replays a seed's choices exactly, then simplifies them while the predicate holds."""

from __future__ import annotations

from dataclasses import replace

import pytest

from property_tests import DEFAULT_ODD, GeneratedScenario, Range
from property_tests.shrink import ChoiceDraws, generate, recorded_choices, shrink_seed
from property_tests.strategies import seeded_scenario


@pytest.mark.parametrize("seed", range(8))
def test_replaying_a_seeds_choices_gives_its_scenario(seed: int) -> None:
    replayed = generate(ChoiceDraws(recorded_choices(seed, DEFAULT_ODD)), DEFAULT_ODD)
    assert replayed.scenario == seeded_scenario(seed, DEFAULT_ODD).scenario


def test_out_of_range_and_missing_choices_still_give_a_scenario_of_the_odd() -> None:
    wild = generate(ChoiceDraws([99, -5, 10**6, None, 3.5]), DEFAULT_ODD)
    assert DEFAULT_ODD.violations(wild.parameters) == []
    assert wild.road.lanes == DEFAULT_ODD.lanes.high  # 99 clamped to the top of its range


def _two_objects(generated: GeneratedScenario) -> bool:
    return len(generated.scenario.obstacles) >= 2


def test_shrinking_keeps_the_predicate_and_simplifies_the_rest() -> None:
    seed = next(s for s in range(50) if len(seeded_scenario(s).scenario.obstacles) >= 5)
    shrunk = shrink_seed(seed, DEFAULT_ODD, _two_objects, max_evaluations=200)
    assert len(shrunk.generated.scenario.obstacles) == 2
    road = shrunk.generated.road
    assert road.lanes == DEFAULT_ODD.lanes.low and road.radius is None
    assert road.speed_limit == DEFAULT_ODD.speed_limit.low and not road.exit
    again = generate(ChoiceDraws(list(shrunk.choices)), DEFAULT_ODD)
    assert again.scenario == shrunk.generated.scenario, "the choices kept rebuild the shrunk scenario"


def test_the_budget_bounds_the_evaluations() -> None:
    calls: list[int] = []

    def counted(generated: GeneratedScenario) -> bool:
        calls.append(1)
        return True

    shrunk = shrink_seed(3, DEFAULT_ODD, counted, max_evaluations=5)
    assert shrunk.evaluations == len(calls) <= 5


def test_a_predicate_false_of_the_seed_is_refused() -> None:
    with pytest.raises(ValueError, match="seed 4"):
        shrink_seed(4, DEFAULT_ODD, lambda generated: False)


_CROWDED = replace(
    DEFAULT_ODD,
    lanes=Range(4, 4, "lanes"),
    road_length=Range(900.0, 900.0, "m"),
    density=Range(3.0, 3.0, "vehicles per lane and 100 m"),
    max_vehicles=40,
    cut_ins=0,
    hard_braking_leaders=0,
    stopped_vehicles=0,
    crossing_pedestrians=0,
    emerging_vehicles=0,
)


def test_objects_go_in_chunks_in_fewer_calls_than_there_are_objects() -> None:
    crowded = [s for s in range(8) if len(seeded_scenario(s, _CROWDED).traffic.actors) >= 25]
    assert crowded
    for seed in crowded:
        actors = seeded_scenario(seed, _CROWDED).traffic.actors
        wanted = {actors[0], actors[-1]}  # the first and the last: any chunk between can go

        def both(generated: GeneratedScenario, wanted: set[object] = wanted) -> bool:
            return wanted <= set(generated.traffic.actors)

        # one object at a time needs a call per object dropped: len(actors) - 2 at the very least
        shrunk = shrink_seed(seed, _CROWDED, both, max_evaluations=len(actors) - 3)
        assert set(shrunk.generated.traffic.actors) == wanted, (seed, len(actors))


def test_a_switch_lowered_to_none_keeps_the_choices_after_its_own_in_place() -> None:
    """A straight road draws no bend: without the bend's choice removed with the radius, every
    later choice would be read one draw early and the same traffic could not stay."""
    seed = next(
        s
        for s in range(100)
        if seeded_scenario(s).road.radius is not None and len(seeded_scenario(s).traffic.actors) >= 3
    )
    actors = seeded_scenario(seed).traffic.actors
    shrunk = shrink_seed(seed, DEFAULT_ODD, lambda g: g.traffic.actors == actors, max_evaluations=150)
    assert shrunk.generated.road.radius is None
    assert shrunk.generated.traffic.actors == actors
