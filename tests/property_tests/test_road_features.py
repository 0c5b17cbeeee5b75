"""The ODD's road features (on-ramps, junctions, parking lots, garage starts): generated as the
built-ins model them, real CommonRoad, inside the ODD, counted in its grid, shrunk away, and driven
by the default graph.

Finding, fixed: in a lot the road meets at an angle ParkNearGoal found no path (``no_command_failure``,
7 of 20 runs of the every-feature lot slice, each on a road with a bend): the rounding crack between
access lane and lot, which the planner's drivable area now closes. The corpus keeps it as the fixed
entry ``parking_lot_at_an_angle``; a test below parks in such a lot.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import HealthCheck, Phase, find, given, settings
from lxml import etree

from behaviors.graphs import automated_driving, situation
from property_tests import (
    DEFAULT_ODD,
    GeneratedScenario,
    OperationalDesignDomain,
    Range,
    check_all,
    generated_scenarios,
)
from property_tests.shrink import ChoiceDraws, generate, shrink_seed
from property_tests.strategies import seeded_scenario
from scenario_library.commonroad import read_bytes, to_bytes
from scenario_library.commonroad.model import Interval, Rectangle, Scenario
from scenario_library.network import RoadNetwork
from simulation import simulate
from tests.scenario_library.commonroad.support import schema_2020a

FAST = settings(max_examples=15, deadline=None, suppress_health_check=list(HealthCheck))
_URBAN = Range(30.0, 75.0, "km/h", 4)

RAMPS = replace(DEFAULT_ODD, every_feature=True, junctions=0, parking_lots=0, exits=0)
"""Every road has an on-ramp and the ego starts on it."""
JUNCTIONS = replace(DEFAULT_ODD, every_feature=True, on_ramps=0, parking_lots=0, exits=0, speed_limit=_URBAN)
"""Every road crosses another at a junction with crossing traffic and a pedestrian."""
LOTS = replace(DEFAULT_ODD, every_feature=True, on_ramps=0, junctions=0, exits=0, speed_limit=_URBAN)
"""Every road ends at a parking lot, the ego starting on its access lane."""
GARAGES = replace(
    DEFAULT_ODD, every_feature=True, on_ramps=0, junctions=0, parking_lots=0, speed_limit=_URBAN
)
"""Every road has a garage lot before its start, the ego parked in it."""
NONE = replace(DEFAULT_ODD, on_ramps=0, junctions=0, parking_lots=0, garage_starts=0)

FEATURES = {"on_ramp_length", "junction_distance", "crossing_speed", "parking_speed_limit"}


def _round_trips(scenario: Scenario) -> None:
    data = to_bytes(scenario)
    assert read_bytes(data) == scenario
    schema = schema_2020a()
    assert schema.validate(etree.fromstring(data)), schema.error_log.last_error


def _ego_lanelets(scenario: Scenario) -> tuple[RoadNetwork, tuple[int, ...]]:
    net = RoadNetwork.from_scenario(scenario)
    start = next(iter(scenario.planning_problems.values())).initial_state.point
    assert start is not None
    return net, tuple(net.lanelets_at(float(start[0]), float(start[1])))


@FAST
@given(generated_scenarios(RAMPS))
def test_an_on_ramp_joins_an_acceleration_lane_that_ends_beside_the_right_lane(
    generated: GeneratedScenario,
) -> None:
    road, scenario = generated.road, generated.scenario
    assert road.on_ramp is not None and generated.traffic.ego_start == "ramp"
    _round_trips(scenario)
    accelerating = [
        lanelet
        for lanelet in scenario.lanelets.values()
        if "accessRamp" in lanelet.lanelet_types and lanelet.adjacent_left is not None
    ]
    assert len(accelerating) == 1
    lane = accelerating[0]
    assert not lane.successors, "the acceleration lane ends"
    assert lane.adjacent_left_same_direction
    ramp = scenario.lanelets[lane.predecessors[0]]
    assert "accessRamp" in ramp.lanelet_types and ramp.adjacent_left is None
    assert "highway" in lane.lanelet_types if road.highway else "urban" in lane.lanelet_types
    _, under = _ego_lanelets(scenario)
    assert ramp.lanelet_id in under, "the ego starts on the ramp"
    assert RAMPS.on_ramp_length.contains(generated.parameters["on_ramp_length"])
    assert "merging_lanes" in scenario.tags


@FAST
@given(generated_scenarios(JUNCTIONS))
def test_a_junction_is_an_intersection_with_crossing_traffic(generated: GeneratedScenario) -> None:
    road, scenario = generated.road, generated.scenario
    assert road.junction is not None
    _round_trips(scenario)
    (intersection,) = scenario.intersections.values()
    assert len(intersection.incomings) == 3, "the road and the crossing road's two arms"
    mine = intersection.incomings[0]
    assert len(mine.incoming_lanelets) == road.lanes == len(mine.successors_straight)
    assert all("intersection" in scenario.lanelets[k].lanelet_types for k in mine.successors_straight)
    codes = {
        element.traffic_sign_element_id
        for sign in scenario.traffic_signs.values()
        for element in sign.traffic_sign_elements
    }
    assert ("205" in codes and "306" in codes) != road.right_before_left
    crossing = [a for a in generated.traffic.actors if a.kind == "crossing"]
    assert crossing, "every_feature puts at least one vehicle on the crossing road"
    if road.right_before_left:
        assert all(a.lane == 0 for a in crossing), "only from the right where the right goes first"
    assert any(a.kind == "pedestrian" for a in generated.traffic.actors)
    assert JUNCTIONS.violations(generated.parameters) == []
    assert {"junction_distance", "crossing_speed"} <= generated.parameters.keys()
    assert "intersection" in scenario.tags


@FAST
@given(generated_scenarios(LOTS))
def test_a_parking_lot_has_its_goal_in_a_free_spot(generated: GeneratedScenario) -> None:
    road, scenario, spec = generated.road, generated.scenario, generated.traffic
    assert road.parking_limit is not None and spec.goal_spot is not None
    _round_trips(scenario)
    net = RoadNetwork.from_scenario(scenario)
    (lot,) = net.ids_of_type("parking")
    area = net.polygon(lot)
    goal = next(iter(scenario.planning_problems.values())).goal_states[0]
    assert isinstance(goal.position, Rectangle) and isinstance(goal.orientation, Interval)
    assert area.contains(goal.position.geometry())
    parked = [scenario.obstacles[800 + k] for k, a in enumerate(spec.actors) if a.kind == "parked"]
    assert len(parked) <= LOTS.parked_vehicles
    assert all(o.obstacle_type == "parkedVehicle" and o.kind == "static" for o in parked)
    centre = goal.position.center
    for car in parked:
        point, heading = car.initial_state.point, car.initial_state.orientation
        assert point is not None and isinstance(heading, float) and isinstance(car.shape, Rectangle)
        footprint = Rectangle(car.shape.length, car.shape.width, point, heading)
        assert area.contains(footprint.geometry())
        assert abs(point[0] - centre[0]) + abs(point[1] - centre[1]) > 1.0, "the goal spot is free"
    _, under = _ego_lanelets(scenario)
    assert spec.ego_start == "access" and any(net.speed_limit(k) == road.parking_limit / 3.6 for k in under)
    assert LOTS.parking_speed_limit.contains(generated.parameters["parking_speed_limit"])


@FAST
@given(generated_scenarios(GARAGES))
def test_a_garage_start_parks_the_ego_at_rest_in_a_lot_before_the_road(
    generated: GeneratedScenario,
) -> None:
    road, scenario, spec = generated.road, generated.scenario, generated.traffic
    assert spec.ego_start == "garage" and spec.start_spot is not None and spec.goal_spot is None
    _round_trips(scenario)
    net = RoadNetwork.from_scenario(scenario)
    (lot,) = net.ids_of_type("parking")
    area = net.polygon(lot)
    problem = next(iter(scenario.planning_problems.values()))
    ego = problem.initial_state
    assert ego.velocity == 0.0 and ego.point is not None and isinstance(ego.orientation, float)
    footprint = Rectangle(4.5, 1.8, ego.point, ego.orientation).geometry()
    assert area.contains(footprint), "the ego stands inside the lot"
    road_lanelets = [k for k in net.ids if k != lot]
    assert all(area.intersection(net.polygon(k)).area < 1e-6 for k in road_lanelets)
    assert max(area.exterior.xy[0]) <= 1e-6 < max(net.polygon(road_lanelets[0]).exterior.xy[0])
    parked = [scenario.obstacles[800 + k] for k, a in enumerate(spec.actors) if a.kind == "parked"]
    assert len(parked) <= GARAGES.parked_vehicles
    for car in parked:
        point = car.initial_state.point
        assert point is not None and abs(point[0] - ego.point[0]) + abs(point[1] - ego.point[1]) > 1.0
    assert "ego_speed" not in generated.parameters, "a parked ego starts at no share of a limit"
    assert GARAGES.violations(generated.parameters) == []
    assert not isinstance(problem.goal_states[0].position, Rectangle) or road.exit is False


def test_a_garage_start_leaves_every_earlier_choice_of_its_seed_as_it_was() -> None:
    """Drawn last: the road and its users are the seed's with or without garage starts and
    vehicles off on-ramps."""
    without = replace(DEFAULT_ODD, garage_starts=0, ramp_vehicles=0)
    garages = merging = 0
    for seed in range(60):
        generated, plain = seeded_scenario(seed, DEFAULT_ODD), seeded_scenario(seed, without)
        assert generated.road == plain.road
        n = len(plain.traffic.actors)
        assert generated.traffic.actors[:n] == plain.traffic.actors
        added = {a.kind for a in generated.traffic.actors[n:]}
        if generated.traffic.ego_start == "garage":
            garages += 1
            assert added <= {"parked", "walker"}
        else:
            assert added <= {"merging"}
            merging += bool(added)
            if not added:
                assert generated.scenario == plain.scenario
    assert garages and merging, "the default ODD draws garage starts and vehicles off on-ramps"


@FAST
@given(generated_scenarios())
def test_feature_parameters_are_there_exactly_when_the_road_has_the_feature(
    generated: GeneratedScenario,
) -> None:
    road, parameters = generated.road, generated.parameters
    assert DEFAULT_ODD.violations(parameters) == []
    assert ("on_ramp_length" in parameters) == (road.on_ramp is not None)
    assert ("junction_distance" in parameters) == (road.junction is not None)
    assert ("parking_speed_limit" in parameters) == (road.parking_limit is not None)
    assert ("ego_speed" in parameters) == (generated.traffic.ego_start != "garage")
    assert road.on_ramp is None or road.junction is None, "a road starts with one of them at most"
    assert not (road.exit and road.parking_limit is not None), "and ends in one of them at most"
    if road.highway:
        assert road.junction is None and road.parking_limit is None


def test_an_odd_without_features_draws_plain_roads() -> None:
    for seed in range(30):
        generated = seeded_scenario(seed, NONE)
        assert generated.road.on_ramp is None and generated.road.junction is None
        assert generated.road.parking_limit is None and generated.traffic.ego_start == "road"
        assert not FEATURES & generated.parameters.keys()
        assert not generated.scenario.intersections


def test_the_default_odd_draws_every_feature_and_its_grid_counts_them() -> None:
    names = [name for name, _, _ in DEFAULT_ODD.axes()]
    assert set(names) >= FEATURES
    seen: dict[str, set[int]] = {name: set() for name in FEATURES}
    for seed in range(200):
        generated = seeded_scenario(seed, DEFAULT_ODD)
        cell = DEFAULT_ODD.cell(generated.parameters)
        for name in FEATURES:
            seen[name].add(cell[names.index(name)])
    for name in FEATURES:
        r = dict(DEFAULT_ODD.ranges())[name]
        assert seen[name] == {-1, *range(r.bins)}, (name, seen[name])


def test_to_dict_lists_the_features() -> None:
    described = DEFAULT_ODD.to_dict()
    for name in (
        "on_ramps",
        "junctions",
        "parking_lots",
        "garage_starts",
        "crossing_vehicles",
        "parked_vehicles",
    ):
        assert described[name] == getattr(DEFAULT_ODD, name)
    assert described["on_ramp_length"]["unit"] == "m"
    assert described["parking_speed_limit"]["high"] == 30.0


@pytest.mark.parametrize(
    "bad",
    [
        {"on_ramps": 2},
        {"junctions": -1},
        {"parked_vehicles": 10},
        {"crossing_vehicles": -1},
        {"garage_starts": 2},
        {"ramp_vehicles": -1},
    ],
)
def test_feature_counts_out_of_bounds_are_refused(bad: dict[str, int]) -> None:
    from property_tests import OddError

    with pytest.raises(OddError):
        OperationalDesignDomain(**bad)  # type: ignore[arg-type]


_SHRINK = settings(max_examples=400, deadline=None, phases=[Phase.generate, Phase.shrink], database=None)


def test_shrinking_drops_every_feature_the_predicate_does_not_need() -> None:
    smallest = find(generated_scenarios(), lambda g: len(g.traffic.actors) >= 1, settings=_SHRINK)
    road = smallest.road
    assert road.on_ramp is None and road.junction is None and road.parking_limit is None
    assert smallest.traffic.ego_start == "road"


@pytest.mark.parametrize(
    ("feature", "low"),
    [("on_ramp", DEFAULT_ODD.on_ramp_length.low), ("junction", DEFAULT_ODD.junction_distance.low)],
)
def test_shrinking_keeps_a_needed_feature_at_its_simplest(feature: str, low: float) -> None:
    smallest = find(generated_scenarios(), lambda g: getattr(g.road, feature) is not None, settings=_SHRINK)
    assert getattr(smallest.road, feature) == low
    assert smallest.traffic.actors == () and smallest.road.lanes == 1 and smallest.road.radius is None
    other = {"on_ramp", "junction", "parking_limit"} - {feature}
    assert all(getattr(smallest.road, name) is None for name in other) and not smallest.road.exit


def test_a_seeded_failure_shrinks_its_features_away() -> None:
    seed = next(
        s
        for s in range(100)
        if seeded_scenario(s).road.on_ramp is not None and len(seeded_scenario(s).scenario.obstacles) >= 3
    )
    shrunk = shrink_seed(seed, DEFAULT_ODD, lambda g: len(g.scenario.obstacles) >= 2, max_evaluations=300)
    road = shrunk.generated.road
    assert road.on_ramp is None and road.junction is None and road.parking_limit is None
    again = generate(ChoiceDraws(list(shrunk.choices)), DEFAULT_ODD)
    assert again.scenario == shrunk.generated.scenario


def _behaviors_in(odd: OperationalDesignDomain, seeds: range) -> set[str]:
    seen: set[str] = set()
    for seed in seeds:
        generated = seeded_scenario(seed, odd)
        run = simulate(generated.scenario, automated_driving(), situation, duration=odd.duration, seed=seed)
        seen.update(run.behaviors())
    return seen


def test_the_default_graph_merges_from_generated_on_ramps() -> None:
    highway = replace(RAMPS, speed_limit=Range(80.0, 130.0, "km/h"))
    urban = replace(RAMPS, speed_limit=_URBAN)
    assert "MergeOntoHighway" in _behaviors_in(highway, range(3))
    seen = _behaviors_in(urban, range(4))
    assert {"ChangeLaneLeft", "ApproachGapLeft"} & seen, seen


def test_the_default_graph_crosses_generated_junctions() -> None:
    assert "CrossIntersection" in _behaviors_in(JUNCTIONS, range(3))


def test_the_default_graph_parks_in_generated_lots() -> None:
    straight = replace(LOTS, curves=False)
    assert "ParkNearGoal" in _behaviors_in(straight, range(3))


RAMP_TRAFFIC = replace(
    DEFAULT_ODD, junctions=0, parking_lots=0, garage_starts=0, exits=0, speed_limit=Range(80.0, 130.0, "km/h")
)
"""Highways, half of them with an on-ramp, some with a vehicle coming off it."""


def _merging_seeds(count: int) -> list[int]:
    found = []
    for seed in range(200):
        if any(a.kind == "merging" for a in seeded_scenario(seed, RAMP_TRAFFIC).traffic.actors):
            found.append(seed)
            if len(found) == count:
                break
    return found


def test_a_vehicle_off_the_ramp_changes_into_the_right_lane_before_the_acceleration_lane_ends() -> None:
    seeds = _merging_seeds(4)
    assert len(seeds) == 4
    for seed in seeds:
        generated = seeded_scenario(seed, RAMP_TRAFFIC)
        scenario, spec = generated.scenario, generated.traffic
        _round_trips(scenario)
        assert spec.ego_start == "road"
        net = RoadNetwork.from_scenario(scenario)
        (accelerating,) = [
            k
            for k, ll in scenario.lanelets.items()
            if "accessRamp" in ll.lanelet_types and ll.adjacent_left is not None
        ]
        right_lane = scenario.lanelets[accelerating].adjacent_left
        assert right_lane is not None
        for k, actor in enumerate(spec.actors):
            if actor.kind != "merging":
                continue
            car = scenario.obstacles[800 + k]
            assert car.trajectory is not None
            states = car.trajectory
            first, last = car.initial_state.point, states[-1].point
            assert first is not None and last is not None
            under_first = set(net.lanelets_at(float(first[0]), float(first[1])))
            assert {k for k in under_first if "accessRamp" in net.types(k)}, "it starts up the ramp"
            done = next(s for s in states if s.time_step * 0.1 >= actor.start + 3.0)
            assert done.point is not None
            under = set(net.lanelets_at(float(done.point[0]), float(done.point[1])))
            assert accelerating not in under, "its change is done before the acceleration lane ends"
            assert under, "on the road"


def test_the_default_graph_lets_vehicles_off_the_ramp_in_without_fault() -> None:
    """Each merging vehicle becomes the lead of an ego in the right lane, and no run has a
    collision, a missing command or a failed command. The RSS distance right after such a
    cut-in is not asserted: the ego may take up to a response time, then eases off a gap that
    opens (seed 29 is 0.2 m short 0.6 s after the cut-in), which `rss_distance_kept` reports, as
    on the built-in ``cut_in``."""
    led = 0
    for seed in _merging_seeds(4):
        generated = seeded_scenario(seed, RAMP_TRAFFIC)
        run = simulate(generated.scenario, automated_driving(), situation, duration=RAMP_TRAFFIC.duration)
        verdicts = {v.property: v for v in check_all(run)}
        for name in ("command_every_tick", "no_command_failure", "no_collision_at_fault"):
            assert verdicts[name].holds, (seed, verdicts[name])
        merging = {800 + k for k, a in enumerate(generated.traffic.actors) if a.kind == "merging"}
        led += any(record.metrics.lead_id in merging for record in run.ticks)
    assert led, "a merging vehicle cut in ahead of the ego"


def test_the_default_graph_leaves_generated_garages_onto_the_road() -> None:
    longer = replace(GARAGES, duration=40.0)
    for seed in range(3):
        generated = seeded_scenario(seed, longer)
        run = simulate(generated.scenario, automated_driving(), situation, duration=40.0, seed=seed)
        assert run.behaviors()[0] == "LeaveGarage", run.behaviors()
        assert "FollowEgoLane" in run.behaviors(), f"seed {seed} did not reach the road"
        failed = [v for v in check_all(run) if not v.holds]
        assert not failed, failed


def test_a_garage_start_draws_only_on_roads_with_room_for_the_lot() -> None:
    from property_tests.strategies import TrafficSpec, build_scenario, has_garage_room

    junction = seeded_scenario(0, JUNCTIONS).road
    assert not has_garage_room(junction)
    with pytest.raises(ValueError, match="garage start"):
        build_scenario(junction, TrafficSpec(0, 0.0, (), None, "garage", None, 0))
    for seed in range(40):
        generated = seeded_scenario(seed, DEFAULT_ODD)
        if generated.traffic.ego_start == "garage":
            assert has_garage_room(generated.road)


def test_the_default_graph_parks_in_a_lot_met_at_an_angle() -> None:
    """Seed 4 of the lot slice bends 5 degrees before its lot: the finding `parking_lot_at_an_angle`."""
    generated = seeded_scenario(4, LOTS)
    assert generated.road.radius is not None
    run = simulate(generated.scenario, automated_driving(), situation, duration=LOTS.duration, seed=4)
    assert "ParkNearGoal" in run.behaviors()
    verdict = next(v for v in check_all(run) if v.property == "no_command_failure")
    assert verdict.holds, verdict


def test_a_focused_event_slice_keeps_to_plain_roads_unless_it_asks_for_features() -> None:
    events = replace(DEFAULT_ODD, every_event=True)
    both = replace(events, every_feature=True, speed_limit=_URBAN)
    for seed in range(20):
        road = seeded_scenario(seed, events).road
        assert road.on_ramp is None and road.junction is None and road.parking_limit is None
        featured = seeded_scenario(seed, both).road
        assert featured.junction is not None, "an urban road takes the junction"
        assert featured.exit and featured.parking_limit is None, "every event: the exit, so no lot"
