"""Generated scenarios are real CommonRoad: they round-trip through XML, validate, stay in the ODD
and shrink toward simple roads with few, slow objects."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, find, given, settings
from hypothesis import strategies as st
from lxml import etree

from property_tests import (
    DEFAULT_ODD,
    GeneratedScenario,
    OperationalDesignDomain,
    Range,
    generated_scenarios,
    roads,
)
from property_tests.strategies import _state, _states
from scenario_library.commonroad import read_bytes, to_bytes
from scenario_library.commonroad.model import LaneletSet
from scenario_library.network import RoadNetwork
from tests.scenario_library.commonroad.support import schema_2020a

FAST = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))


@FAST
@given(generated_scenarios())
def test_a_generated_scenario_reads_back_equal_and_validates(generated: GeneratedScenario) -> None:
    data = to_bytes(generated.scenario)
    assert read_bytes(data) == generated.scenario
    schema = schema_2020a()
    assert schema.validate(etree.fromstring(data)), schema.error_log.last_error


@FAST
@given(generated_scenarios())
def test_generated_parameters_lie_in_the_odd(generated: GeneratedScenario) -> None:
    assert DEFAULT_ODD.violations(generated.parameters) == []
    assert generated.scenario.planning_problems
    net = RoadNetwork.from_scenario(generated.scenario)
    start = next(iter(generated.scenario.planning_problems.values())).initial_state.point
    assert start is not None
    assert net.locate(float(start[0]), float(start[1])).inside


def test_a_narrow_odd_is_kept() -> None:
    narrow = OperationalDesignDomain(
        lanes=Range(2, 2, "lanes"), speed_limit=Range(50.0, 50.0, "km/h"), curves=False
    )

    @settings(max_examples=10, deadline=None, suppress_health_check=list(HealthCheck))
    @given(roads(narrow))
    def check(road: object) -> None:
        assert road.lanes == 2 and road.speed_limit == 50.0 and road.radius is None  # type: ignore[attr-defined]

    check()


def test_shrinking_goes_toward_one_straight_slow_lane_and_few_objects() -> None:
    smallest = find(
        generated_scenarios(),
        lambda g: len(g.traffic.actors) >= 1,
        settings=settings(
            max_examples=300, deadline=None, phases=[Phase.generate, Phase.shrink], database=None
        ),
    )
    assert len(smallest.traffic.actors) == 1
    assert smallest.road.lanes == 1 and smallest.road.radius is None
    assert smallest.road.speed_limit == DEFAULT_ODD.speed_limit.low
    assert smallest.road.length == DEFAULT_ODD.road_length.low


@pytest.mark.parametrize(
    "bad",
    [
        {"lanes": Range(0, 2, "lanes")},
        {"speed_limit": Range(0.0, 50.0, "km/h")},
        {"duration": float("nan")},
        {"cut_ins": -1},
    ],
)
def test_an_odd_out_of_its_own_bounds_is_refused(bad: dict[str, object]) -> None:
    from property_tests import OddError

    with pytest.raises(OddError):
        OperationalDesignDomain(**bad)  # type: ignore[arg-type]


def test_a_reversed_range_is_refused() -> None:
    from property_tests import OddError

    with pytest.raises(OddError, match="empty"):
        Range(5.0, 1.0, "m")
    with pytest.raises(OddError, match="not finite"):
        Range(0.0, float("inf"), "m")


EVENTFUL = OperationalDesignDomain(every_event=True, curves=False, lanes=Range(2, 3, "lanes"))
"""Every event at least once: exits and emerging vehicles included."""


@FAST
@given(generated_scenarios(EVENTFUL))
def test_an_exit_road_has_its_goal_on_the_ramp_and_round_trips(generated: GeneratedScenario) -> None:
    assert generated.road.exit
    scenario = generated.scenario
    data = to_bytes(scenario)
    assert read_bytes(data) == scenario
    schema = schema_2020a()
    assert schema.validate(etree.fromstring(data)), schema.error_log.last_error
    goal = next(iter(scenario.planning_problems.values())).goal_states[0].position
    assert isinstance(goal, LaneletSet) and len(goal.lanelet_ids) == 1
    ramp = scenario.lanelets[goal.lanelet_ids[0]]
    assert ramp.predecessors, "the ramp leaves the taper's exit lane"
    taper_exit_lane = scenario.lanelets[ramp.predecessors[0]]
    assert taper_exit_lane.adjacent_left is not None, "the exit lane runs beside the road"
    assert "slip_road" in scenario.tags


@FAST
@given(generated_scenarios(EVENTFUL))
def test_an_emerging_vehicle_is_out_of_sight_then_stands_in_the_lane(generated: GeneratedScenario) -> None:
    emerging = [a for a in generated.traffic.actors if a.kind == "emerging"]
    assume(emerging)  # none where it would have stood beyond the road's end
    actor = emerging[0]
    assert EVENTFUL.emerging_gap.contains(actor.gap)
    assert generated.parameters["emerging_gap"] == actor.gap
    index = generated.traffic.actors.index(actor)
    obstacle = generated.scenario.obstacles[800 + index]
    states = (obstacle.initial_state, *obstacle.trajectory)
    net = RoadNetwork.from_scenario(generated.scenario)
    seen = [s for s in states if s.time_step * 0.1 >= actor.start - 1e-9]
    hidden = [s for s in states if s.time_step * 0.1 < actor.start - 1e-9]
    assert hidden and seen
    assert all(not net.locate(float(s.point[0]), float(s.point[1])).inside for s in hidden)
    assert all(net.locate(float(s.point[0]), float(s.point[1])).inside for s in seen)
    assert all(s.velocity == 0.0 for s in states)


_COORDINATE = st.floats(-1e4, 1e4, allow_nan=False) | st.floats(-1e4, 1e4).map(np.float64)


@given(st.lists(st.tuples(_COORDINATE, _COORDINATE, st.floats(-4.0, 4.0), st.floats(0.0, 60.0)), max_size=8))
def test_states_built_at_once_equal_the_states_built_one_by_one(
    rows: list[tuple[float, float, float, float]],
) -> None:
    """The recorded actors' states come from `_states`, which skips the per-state checks; they must
    be the states `_state` builds, field for field, with read-only points."""
    fast = _states(rows)
    reference = [_state(k, *row) for k, row in enumerate(rows)]
    assert fast == reference
    for built, expected in zip(fast, reference, strict=True):
        assert built.position is not None and isinstance(built.position, np.ndarray)
        assert not built.position.flags.writeable and built.position.dtype == np.float64
        assert type(built.orientation) is type(expected.orientation)
        assert type(built.velocity) is type(expected.velocity)
        assert repr(built) == repr(expected)
