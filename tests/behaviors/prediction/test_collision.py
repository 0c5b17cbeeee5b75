"""The collision assessment: when a collision is predicted, imminent, avoidable by braking, evadable."""

from __future__ import annotations

import dataclasses
import math
from typing import Any
from unittest import mock

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from behaviors.prediction import collision as c
from behaviors.prediction.collision import CollisionAssessment, assess_collision, ego_path
from scenario_library.commonroad import Scenario
from scenario_library.lane_frame import LaneFrame
from scenario_library.library import load
from scenario_library.network import RoadNetwork
from scenario_library.vehicle import BMW_320I, VehicleParameters
from scenario_library.world import EgoState, World
from tests.behaviors.planning import emergency_worlds as ew

EGO_X = 20.0
FRONT = EGO_X + 0.5 * 4.508


def ahead(gap: float, lane_y: float = 1.75, kind: str = "car", object_id: int = 7) -> ew.Row:
    """A standing object whose rear is ``gap`` metres ahead of the ego's front bumper."""
    length = 0.6 if kind == "pedestrian" else 4.5
    return (object_id, kind, FRONT + gap + 0.5 * length, lane_y, 0.0, 0.0)


def assess(rows: list[ew.Row], speed: float, lanes: int = 2, lane_y: float = 1.75) -> CollisionAssessment:
    return assess_collision(ew.world(ew.straight_road(lanes), (EGO_X, lane_y, 0.0, speed), rows))


def test_a_free_road_predicts_nothing() -> None:
    a = assess([], 15.0)
    assert a == CollisionAssessment()
    assert not a.collision_predicted and not a.imminent and a.avoidable_by_braking
    assert a.damage_stop == 0.0 and a.damage_evade == math.inf


def test_a_far_standing_car_is_predicted_but_comfortable_braking_avoids_it() -> None:
    a = assess([ahead(55.0)], 15.0)
    assert a.collision_predicted and a.object_id == 7 and a.obstacle_type == "car"
    assert a.time_to_collision == pytest.approx(55.0 / 15.0, abs=0.11)
    assert a.required_deceleration == pytest.approx(15.0**2 / (2 * 55.0), abs=0.5)
    assert not a.imminent and a.avoidable_by_braking and a.damage_stop == 0.0


def test_a_near_standing_car_is_imminent_but_full_braking_stops_in_time() -> None:
    a = assess([ahead(20.0)], 15.0)
    assert a.imminent and a.avoidable_by_braking
    assert a.required_deceleration > c.IMMINENT_DECELERATION
    assert a.required_deceleration >= 15.0**2 / (2 * 20.0)
    assert a.damage_stop == 0.0 and a.impact_speed_stop == 0.0


def test_too_close_for_full_braking_gives_the_impact_speed() -> None:
    a = assess([ahead(12.0)], 20.0)
    assert a.imminent and not a.avoidable_by_braking and a.required_deceleration == math.inf
    expected = math.sqrt(20.0**2 - 2 * c.full_braking() * 12.0)  # full braking over the gap
    assert a.impact_speed_stop == pytest.approx(expected, abs=1.0)
    assert a.damage_stop == pytest.approx(a.impact_speed_stop**2)


def test_a_short_time_to_collision_is_imminent_whatever_the_deceleration() -> None:
    a = assess([ahead(0.8)], 1.0)
    assert a.time_to_collision < c.IMMINENT_TTC
    assert a.required_deceleration <= c.IMMINENT_DECELERATION
    assert a.imminent


def test_evading_to_the_free_left_lane() -> None:
    a = assess([ahead(25.0)], 20.0)
    assert a.imminent and a.evadable and a.evadable_left and not a.evadable_right
    assert a.evade_side == "left" and a.evade_offset > 0
    # The offset clears the obstacle's box with the margin: half widths plus the clearance.
    assert a.evade_offset >= 0.9 + 0.805 + c.EVADE_CLEARANCE - 0.25
    assert a.damage_evade == c.EVASION_RISK
    assert a.damage_stop <= a.damage_evade  # both avoid: braking is preferred


def test_a_single_lane_has_no_side_to_evade_to() -> None:
    a = assess([ahead(25.0)], 20.0, lanes=1)
    assert a.imminent and not a.evadable and a.evade_side is None
    assert a.damage_evade == math.inf


def test_a_sidewalk_is_no_drivable_area() -> None:
    scenario = ew.straight_road(1, sidewalk=True)
    a = assess_collision(ew.world(scenario, (EGO_X, 1.75, 0.0, 20.0), [ahead(25.0)]))
    assert not a.evadable_right and a.evade_side is None


def test_a_car_alongside_blocks_the_left_so_the_evasion_goes_right() -> None:
    alongside = (8, "car", EGO_X + 2.0, 8.75, 0.0, 20.0)
    a = assess([ahead(25.0, lane_y=5.25), alongside], 20.0, lanes=3, lane_y=5.25)
    assert a.imminent and a.evadable and not a.evadable_left and a.evadable_right
    assert a.evade_side == "right" and a.evade_offset < 0


def test_both_sides_blocked() -> None:
    left = (8, "car", EGO_X + 2.0, 8.75, 0.0, 20.0)
    right = (9, "car", EGO_X + 2.0, 1.75, 0.0, 20.0)
    a = assess([ahead(25.0, lane_y=5.25), left, right], 20.0, lanes=3, lane_y=5.25)
    assert a.imminent and not a.evadable and not a.evadable_left and not a.evadable_right
    assert a.damage_evade > c.EVASION_RISK  # drivable, but into the neighbours


def test_a_crossing_pedestrian_is_predicted_and_weighs_heavily() -> None:
    # The pedestrian reaches the lane centre when the ego (14 m/s) gets there: 2.5 s from now.
    walker = (7, "pedestrian", FRONT + 35.0, 1.75 - 2.5 * 1.4, math.pi / 2, 1.4)
    a = assess([walker], 14.0)
    assert a.collision_predicted and a.obstacle_type == "pedestrian"
    assert a.time_to_collision == pytest.approx(2.4, abs=0.3)
    assert not a.imminent  # 3 m/s^2 or so suffice from 35 m


def test_a_pedestrian_costs_more_than_a_car_at_the_same_impact() -> None:
    car = assess([ahead(8.0)], 16.0)
    walker = assess([ahead(8.0, kind="pedestrian")], 16.0)
    assert not car.avoidable_by_braking and not walker.avoidable_by_braking
    assert walker.impact_speed_stop == pytest.approx(car.impact_speed_stop, abs=1.2)
    assert walker.damage_stop > 5 * car.damage_stop


def test_damage_orders_the_options() -> None:
    # Too close to stop, no room to evade cleanly: evading brakes less and hits harder.
    a = assess([ahead(10.0)], 20.0)
    assert a.damage_stop < a.damage_evade < math.inf
    # Braking stops in time: it beats any evasion.
    b = assess([ahead(25.0)], 20.0)
    assert b.damage_stop == 0.0 < b.damage_evade
    # Faster means a harder impact.
    slow, fast = assess([ahead(8.0)], 14.0), assess([ahead(8.0)], 20.0)
    assert 0.0 < slow.damage_stop < fast.damage_stop


def test_a_follower_is_not_the_egos_collision() -> None:
    assert not assess([(7, "car", EGO_X - 10.0, 1.75, 0.0, 25.0)], 14.0).collision_predicted


def test_oncoming_traffic_in_its_own_lane_passes() -> None:
    assert not assess([(7, "car", EGO_X + 60.0, 5.25, math.pi, 14.0)], 14.0).collision_predicted


def test_an_oncoming_car_in_the_ego_lane_is_a_collision() -> None:
    a = assess([(7, "car", EGO_X + 60.0, 1.75, math.pi, 14.0)], 14.0)
    assert a.collision_predicted and a.time_to_collision == pytest.approx((60.0 - 4.5) / 28.0, abs=0.11)


def test_a_leader_at_the_same_speed_is_no_collision() -> None:
    assert not assess([(7, "car", EGO_X + 12.0, 1.75, 0.0, 15.0)], 15.0).collision_predicted


def test_a_slower_leader_needs_only_light_braking() -> None:
    a = assess([(7, "car", EGO_X + 25.0, 1.75, 0.0, 10.0)], 15.0)
    assert a.collision_predicted and not a.imminent and a.required_deceleration <= 1.0


def test_the_ego_at_standstill_causes_nothing() -> None:
    a = assess([ahead(1.0)], 0.0)
    assert not a.collision_predicted and not a.imminent


def test_something_driving_into_a_standing_ego_is_imminent_and_not_evadable() -> None:
    a = assess([(7, "car", EGO_X + 12.0, 1.75, math.pi, 10.0)], 0.0)
    assert a.imminent and not a.avoidable_by_braking and not a.evadable
    assert a.impact_speed_stop == pytest.approx(10.0)


def in_bend(radius: float, degrees: float, speed: float, *, oncoming: bool = False) -> ew.Row:
    """Car 7 ``degrees`` into the left bend of radius ``radius`` that starts at x = 20 (the roads of
    ``ew.curved_road`` and ``ew.two_way_curve``): on the ego's lane, or on the inner lane facing it."""
    th = math.radians(degrees)
    distance = radius - 3.5 if oncoming else radius  # from the bend's centre (20, radius)
    x, y = 20.0 + distance * math.sin(th), radius - distance * math.cos(th)
    return (7, "car", x, y, th + math.pi if oncoming else th, speed)


def assess_in_bend(road: Scenario, speed: float, row: ew.Row, framed: bool = False) -> CollisionAssessment:
    """The assessment for an ego at x = 5 on ``road`` driving ``speed`` with ``row`` about."""
    return assess_collision(ew.world(road, (5.0, 0.0, 0.0, speed), [row], framed=framed))


def test_the_prediction_follows_a_curved_lane() -> None:
    road = ew.curved_road(40.0)
    a = assess_in_bend(road, 12.0, in_bend(40.0, 35.0, 0.0))
    assert a.collision_predicted and a.object_id == 7
    # A car straight ahead, beside the bend: a straight-line prediction would hit it, the lane does not.
    assert not assess_in_bend(road, 12.0, (8, "car", 50.0, 0.0, 0.0, 0.0)).collision_predicted


@pytest.mark.parametrize("angle", [10.0, 20.0, 35.0])
def test_oncoming_traffic_in_a_bend_keeps_to_its_lane(angle: float) -> None:
    # Leaving the bend towards the ego, its straight-line prediction would cut across the ego's lane.
    a = assess_in_bend(ew.two_way_curve(40.0), 12.0, in_bend(40.0, angle, 12.0, oncoming=True))
    assert not a.collision_predicted and not a.imminent


@pytest.mark.parametrize("framed", [False, True], ids=["map", "lane frame"])
@pytest.mark.parametrize(
    ("radius", "angle", "speed"),
    [(40.0, 30.0, 2.0), (15.0, 20.0, 6.0), (15.0, 60.0, 6.0), (25.0, 45.0, 6.0)],
)
def test_a_slower_car_ahead_in_a_bend_is_caught_up_with_along_its_lane(
    radius: float, angle: float, speed: float, framed: bool
) -> None:
    # In a tight bend its straight line leaves the bend long before the ego gets there: only along
    # the lane do they meet.
    a = assess_in_bend(ew.two_way_curve(radius), 14.0, in_bend(radius, angle, speed), framed)
    assert a.collision_predicted and a.object_id == 7
    closing = 14.0 - speed
    assert a.time_to_collision == pytest.approx(
        (15.0 + radius * math.radians(angle) - 4.5) / closing, abs=0.3
    )


def test_off_the_road_the_prediction_runs_straight_ahead() -> None:
    w = ew.world(ew.straight_road(1), (EGO_X, 20.0, 0.5, 5.0), [])
    path = ego_path(w, 30.0)
    assert path.lanelet_ids == ()
    x, y, h = path.pose(np.array([10.0]))
    assert (x[0], y[0], h[0]) == pytest.approx((EGO_X + 10 * math.cos(0.5), 20.0 + 10 * math.sin(0.5), 0.5))


def test_reversing_predicts_backwards() -> None:
    behind = (7, "car", EGO_X - 8.0, 1.75, 0.0, 0.0)
    a = assess([behind], -3.0)
    assert a.collision_predicted and a.object_id == 7


def test_the_lane_path_starts_at_the_ego_and_keeps_its_offset() -> None:
    w = ew.world(ew.straight_road(2), (EGO_X, 2.25, 0.0, 10.0), [])
    path = ego_path(w, 50.0)
    assert path.d0 == pytest.approx(0.5) and path.lanelet_ids[0] == 1
    x, y, _ = path.pose(np.array([0.0, 40.0]), path.d0)
    assert x.tolist() == pytest.approx([EGO_X, EGO_X + 40.0]) and y.tolist() == pytest.approx([2.25, 2.25])


def test_the_evasive_ramp_is_smooth_and_reaches_its_offset() -> None:
    s = np.linspace(0.0, 30.0, 301)
    lateral, gradient = c.evasive_lateral(s, 0.5, 3.0, 20.0, 0.0)
    assert lateral[0] == pytest.approx(0.5) and lateral[-1] == pytest.approx(3.5)
    assert np.all(np.diff(lateral) >= -1e-12) and gradient[0] == 0.0 and gradient[-1] == 0.0
    # Leaving at an angle: the initial slope is kept.
    _, slope = c.evasive_lateral(np.array([0.0]), 0.0, 3.0, 20.0, 0.1)
    assert slope[0] == pytest.approx(0.1)
    # The length keeps within the lateral acceleration limits.
    short = c.evasive_length(20.0, 3.0, 1.0)
    assert 5.7735 * 3.0 * 20.0**2 / short**2 == pytest.approx(c.EVADE_MAX_LATERAL_ACCELERATION)


def test_the_assessment_is_kept_for_the_tick() -> None:
    w = ew.world(ew.straight_road(2), (EGO_X, 1.75, 0.0, 15.0), [ahead(20.0)])
    assert assess_collision(w) is assess_collision(w)


def _thirty(rng: np.random.Generator, hazard: bool) -> list[ew.Row]:
    rows: list[ew.Row] = []
    for i in range(30):
        lane = int(rng.integers(0, 3))
        x = float(rng.uniform(EGO_X - 80.0, EGO_X + 150.0))
        if abs(x - EGO_X) < 8.0:
            x += 16.0
        oncoming = lane == 2
        rows.append(
            (
                100 + i,
                "car",
                x,
                1.75 + 3.5 * lane,
                math.pi if oncoming else 0.0,
                float(rng.uniform(8.0, 16.0)),
            )
        )
    if hazard:
        rows[0] = ahead(25.0, lane_y=5.25, object_id=100)
    return rows


@pytest.mark.parametrize("hazard", [False, True], ids=["ordinary", "emergency"])
def test_thirty_objects_are_assessed(hazard: bool) -> None:
    rng = np.random.default_rng(3)
    road = ew.straight_road(3)
    worlds = [ew.world(road, (EGO_X, 5.25, 0.0, 20.0), _thirty(rng, hazard), framed=True) for _ in range(20)]
    assess_collision(worlds[0])
    for w in worlds[1:]:
        a = assess_collision(w)
        assert a.collision_predicted or not hazard


def test_off_the_lanes_the_prediction_follows_the_steering() -> None:
    w = ew.world(ew.straight_road(1), (EGO_X, 20.0, 0.0, 3.0), [])
    w = dataclasses.replace(w, ego=EgoState(EGO_X, 20.0, 0.0, 3.0, steering=0.2))
    path = ego_path(w, 10.0)
    curvature = math.tan(0.2) / BMW_320I.wheelbase
    x, y, h = path.pose(np.array([5.0]))
    assert h[0] == pytest.approx(5.0 * curvature)
    assert (x[0], y[0]) == pytest.approx(
        (EGO_X + math.sin(5 * curvature) / curvature, 20.0 + (1 - math.cos(5 * curvature)) / curvature)
    )


def test_a_parking_lot_is_no_lane_to_follow() -> None:
    scenario = load("emergency_in_parking")
    network = RoadNetwork.from_scenario(scenario)
    lot = network.ids_of_type("parking")[0]
    where = network.locate(70.0, 1.75, 0.0)
    assert where.lanelet_id == lot and where.inside
    w = World(
        scenario, network, None, None, 0.0, 0, 0.1, EgoState(70.0, 1.75, 0.0, 2.0), ew.objects([]), where
    )
    assert ego_path(w, 10.0).lanelet_ids == ()


def test_the_simulators_lane_frame_gives_the_same_lane_following_prediction() -> None:
    road = ew.two_way_curve(40.0)
    rows: list[ew.Row] = []
    for i, angle in enumerate((10.0, 25.0, 40.0)):
        th = math.radians(angle)
        rows.append(
            (7 + i, "car", 20.0 + 36.5 * math.sin(th), 40.0 - 36.5 * math.cos(th), th + math.pi, 12.0)
        )
    rows.append((20, "car", 10.0, 0.3, 0.05, 8.0))
    rows.append((21, "pedestrian", 15.0, -3.0, 1.5, 1.0))
    w = ew.world(road, (5.0, 0.0, 0.0, 12.0), rows)
    frame = LaneFrame(road.lanelets)
    framed = dataclasses.replace(w, lanes=frame, object_lanes=frame.locate(w.objects.x, w.objects.y))
    times = np.arange(0.0, 2.0 + 1e-9, 0.1)  # within the lanes (past their ends the two extrapolate apart)
    index = np.arange(len(rows))
    by_map, by_frame = c._predicted(w, index, times, 2.0), c._predicted(framed, index, times, 2.0)
    # The frame's headings are per segment: a small heading offset, a few decimetres of drift in 2 s.
    assert np.abs(by_map.x - by_frame.x).max() < 0.5 and np.abs(by_map.y - by_frame.y).max() < 0.5
    assert by_frame.x[-1].tolist() == pytest.approx((15.0 + np.cos(1.5) * times).tolist())  # the walker
    a, b = assess_collision(w), assess_collision(framed)
    assert a.object_id == b.object_id == 20 and a.time_to_collision == pytest.approx(b.time_to_collision)


@settings(deadline=None)
@example(  # a crawl whose impact speed squared underflowed: damage 0 with an impact speed above 0
    x=0.0,
    y=0.0,
    heading=0.0,
    speed=3.1570358386834605e-267,
    steering=0.0,
    framed=False,
    others=[(0.0, 0.0, 0.0, 0.0)],
)
@given(
    x=st.floats(-20.0, 80.0),
    y=st.floats(-10.0, 60.0),
    heading=st.floats(-math.pi, math.pi),
    speed=st.floats(-5.0, 25.0),
    steering=st.floats(-0.6, 0.6),
    framed=st.booleans(),
    others=st.lists(
        st.tuples(
            st.floats(-20.0, 80.0), st.floats(-10.0, 60.0), st.floats(-math.pi, math.pi), st.floats(0, 15)
        ),
        max_size=5,
    ),
)
def test_anywhere_on_or_off_a_bend_the_assessment_holds_together(
    x: float,
    y: float,
    heading: float,
    speed: float,
    steering: float,
    framed: bool,
    others: list[tuple[float, float, float, float]],
) -> None:
    road = ew.two_way_curve(40.0)
    rows = [(10 + i, "car", ox, oy, oh, ov) for i, (ox, oy, oh, ov) in enumerate(others)]
    w = ew.world(road, (x, y, heading, speed), rows, framed=framed)
    w = dataclasses.replace(w, ego=EgoState(x, y, heading, speed, steering=steering))
    a = assess_collision(w)
    assert math.isnan(a.time_to_collision) is False and a.time_to_collision >= 0.0
    assert not a.imminent or a.collision_predicted
    assert not a.evadable or (speed > 0 and a.evade_side is not None)
    assert a.damage_stop >= 0.0 and (
        a.avoidable_by_braking or a.damage_stop > 0.0 or a.impact_speed_stop == 0.0
    )
    path = ego_path(w, 20.0)
    assert np.all(np.isfinite(path.points)) and np.all(np.diff(path.stations) > 0)


def test_an_evasion_that_first_swings_off_the_road_is_not_drivable() -> None:
    # At the right edge of the right lane, heading right: evading left swings the right side off.
    road = ew.straight_road(2)
    straight = assess_collision(ew.world(road, (EGO_X, 1.0, 0.0, 20.0), [ahead(25.0, lane_y=1.0)]))
    swinging = assess_collision(ew.world(road, (EGO_X, 1.0, -0.3, 20.0), [ahead(25.0, lane_y=1.0)]))
    assert straight.evadable_left
    assert not swinging.evadable and swinging.evade_side is None and swinging.damage_evade == math.inf


_ON_A_LANE = st.tuples(
    st.integers(0, 1),  # which lane
    st.floats(-0.1, 1.1),  # how far along it (past its ends too)
    st.floats(-2.5, 2.5),  # lateral offset
    st.floats(-0.8, 0.8),  # heading off the lane
    st.booleans(),  # against it
    st.floats(-5.0, 25.0),  # speed
)

_FRAMED_ROADS = {
    "bend": lambda: ew.curved_road(40.0),
    "two-way bend": lambda: ew.two_way_curve(15.0),
    "short straight": lambda: ew.straight_road(2, length=60.0),
}


def _on_lanes(
    frame: LaneFrame, placed: list[tuple[int, float, float, float, bool, float]]
) -> list[tuple[float, float, float, float]]:
    """``x, y, heading, speed`` of things placed along the frame's lanes (see `_ON_A_LANE`)."""
    states = []
    for lane, along, lateral, off, against, speed in placed:
        lane %= frame.lane_count
        start, end = float(frame.lane_start[lane]), float(frame.lane_end[lane])
        x, y, h = frame.pose(np.array([start + along * (end - start)]), np.array([lane]), np.array([lateral]))
        states.append((float(x[0]), float(y[0]), float(h[0]) + off + (math.pi if against else 0.0), speed))
    return states


@pytest.mark.slow  # a long campaign: run with -m slow
@settings(deadline=None, max_examples=300)
@given(road=st.sampled_from(sorted(_FRAMED_ROADS)), placed=st.lists(_ON_A_LANE, max_size=6))
def test_lane_frame_predictions_keep_within_the_bound_of_their_straight_line(
    road: str, placed: list[tuple[int, float, float, float, bool, float]]
) -> None:
    # The cruise pre-test relies on it: past a lane's ends, round its bends, at lateral offsets.
    scenario = _FRAMED_ROADS[road]()
    states = _on_lanes(ew.frame_of(scenario), placed)
    rows = [(10 + i, "car", x, y, h, v) for i, (x, y, h, v) in enumerate(states)]
    w = ew.world(scenario, (0.0, 0.0, 0.0, 10.0), rows, framed=True)
    times = np.arange(0.0, 5.0 + 1e-9, 0.1)
    index = np.arange(len(rows))
    exact = c._predicted(w, index, times, 5.0)
    x_straight, y_straight = c._straight_on(w.objects, index, times)
    shift, turn = c._deviation(w, 5.0)
    away = np.hypot(exact.x - x_straight, exact.y - y_straight)
    assert np.all(away <= shift + 1e-9)
    turned = (exact.heading - w.objects.heading[index, None] + math.pi) % (2.0 * math.pi) - math.pi
    assert np.all(np.abs(turned) <= turn + 1e-9)
    # Each object's own bound (what the pre-test uses) holds too, and is never looser (but for its
    # slack against rounding).
    bounds = c._deviations(w, 5.0)
    assert bounds is not None
    shifts, turns = bounds
    assert np.all(away <= shifts[:, None] + 1e-9)
    assert np.all(np.abs(turned) <= turns[:, None] + 1e-9)
    assert np.all(shifts <= shift + 1e-6) and np.all(turns <= turn + 1e-6)


@settings(deadline=None, max_examples=60)
@given(
    road=st.sampled_from(sorted(_FRAMED_ROADS)),
    placed=st.lists(_ON_A_LANE, max_size=8),
    walker=st.booleans(),
    horizon=st.sampled_from([0.0, 3.0, 5.0]),
)
def test_per_object_deviations_in_plain_floats_agree_with_the_arrays(
    road: str, placed: list[tuple[int, float, float, float, bool, float]], walker: bool, horizon: float
) -> None:
    scenario = _FRAMED_ROADS[road]()
    states = _on_lanes(ew.frame_of(scenario), placed)
    rows = [(10 + i, "car", x, y, h, v) for i, (x, y, h, v) in enumerate(states)]
    if walker and rows:
        rows[0] = (10, "pedestrian", *states[0][:3], min(abs(states[0][3]), 2.0))
    w = ew.world(scenario, (0.0, 0.0, 0.0, 10.0), rows, framed=True)
    found, expected = c._deviations(w, horizon), c._deviations_reference(w, horizon)
    assert (found is None) == (expected is None)
    if found is not None and expected is not None:
        for mine, theirs in zip(found, expected, strict=True):
            assert mine.tolist() == theirs.tolist()


@pytest.mark.slow  # a long campaign: run with -m slow
@settings(deadline=None, max_examples=400)
@given(
    road=st.sampled_from(sorted(_FRAMED_ROADS)),
    ego=_ON_A_LANE,
    placed=st.lists(_ON_A_LANE, min_size=1, max_size=6),
    walker=st.booleans(),
)
def test_the_cruise_pre_test_changes_no_assessment(
    road: str,
    ego: tuple[int, float, float, float, bool, float],
    placed: list[tuple[int, float, float, float, bool, float]],
    walker: bool,
) -> None:
    scenario = _FRAMED_ROADS[road]()
    (x, y, h, v), *states = _on_lanes(ew.frame_of(scenario), [ego, *placed])
    rows = [(10 + i, "car", *state) for i, state in enumerate(states)]
    if walker:
        rows[0] = (10, "pedestrian", *states[0][:3], min(abs(states[0][3]), 2.0))
    w = ew.world(scenario, (x, y, h, v), rows, framed=True)
    everyone = dataclasses.replace(w)  # a cache of its own
    with mock.patch.object(c, "_may_touch", lambda world, *_: np.ones(len(world.objects), dtype=bool)):
        assert assess_collision(everyone) == assess_collision(w)


def _agrees(
    world: World, horizon: float, step: float, vehicle: VehicleParameters, braking: Any = c._assess_braking
) -> CollisionAssessment:
    """The reference assessment, after checking that the braking half and its finishing (the fast
    path, ``braking``) give it, and that the per-object pre-test changes it in nothing."""
    found = c._assess(world, horizon, step, vehicle)
    started = braking(world, horizon, step, vehicle)
    assert c._finished(started) == found
    if isinstance(started, c._Braked) and started.calm:  # its evasion may wait: not imminent
        assert not found.imminent
    with mock.patch.object(c, "_may_touch", lambda w, *_: np.ones(len(w.objects), dtype=bool)):
        assert c._assess(world, horizon, step, vehicle) == found
    return found


def test_the_pre_test_and_the_deferred_evasion_change_no_assessment_of_generated_runs() -> None:
    """Every tick of a few generated campaign scenarios (bends, lanes, traffic of every kind),
    assessed with the per-object pre-test and with none, at once and with the evasion deferred."""
    from behaviors.graphs import automated_driving, situation
    from property_tests.strategies import seeded_scenario
    from simulation import simulate

    assessed: list[CollisionAssessment] = []
    real = c._assess_braking

    def both(world: World, horizon: float, step: float, vehicle: VehicleParameters) -> object:
        assessed.append(_agrees(world, horizon, step, vehicle, real))
        return real(world, horizon, step, vehicle)

    with mock.patch.object(c, "_assess_braking", both):
        for seed in (3, 1_000_004, 1_000_011):
            generated = seeded_scenario(seed)
            run = simulate(generated.scenario, automated_driving(), situation, duration=8.0, seed=seed)
            assert run.outcome != "error", run.message
    assert len(assessed) > 200, "every tick is assessed"
    predicted = [a for a in assessed if a.collision_predicted]
    assert predicted and any(not a.imminent for a in predicted), "the runs must defer some evasion"


_DEFERRED_CASES = {
    "far standing car": (2, 1.75, 0.0, 15.0, [ahead(55.0)]),
    "near standing car": (2, 1.75, 0.0, 15.0, [ahead(20.0)]),
    "too close to brake": (2, 1.75, 0.0, 20.0, [ahead(8.0)]),
    "alongside on the left": (2, 1.75, 0.0, 20.0, [ahead(18.0), (8, "car", EGO_X, 5.25, 0.0, 20.0)]),
    "pedestrian": (2, 1.75, 0.0, 12.0, [ahead(14.0, kind="pedestrian")]),
    "reversing": (2, 1.75, math.pi, -4.0, [(7, "car", EGO_X - 12.0, 1.75, 0.0, 0.0)]),
    "slower leader": (2, 1.75, 0.0, 20.0, [(7, "car", FRONT + 30.0, 1.75, 0.0, 12.0)]),
}


@pytest.mark.parametrize("case", sorted(_DEFERRED_CASES))
def test_the_outlook_and_the_deferred_assessment_are_the_reference(case: str) -> None:
    lanes, y, heading, speed, rows = _DEFERRED_CASES[case]

    def make() -> World:
        return ew.world(ew.straight_road(lanes), (EGO_X, y, heading, speed), rows)

    reference = c._assess(make(), c.DEFAULT_HORIZON, c.ASSESSMENT_STEP, BMW_320I)
    w = make()
    ttc, imminent, evadable = c.collision_outlook(w)
    assert (ttc, imminent, evadable) == (
        reference.time_to_collision,
        reference.imminent,
        reference.imminent and reference.evadable,
    )
    assert c.collision_outlook(w) == (ttc, imminent, evadable)  # asked again: the same
    assert c.latest_assessment(w) == reference  # finished when asked for
    assert assess_collision(w) is c.latest_assessment(w)
    fresh = make()
    c.collision_outlook(fresh)
    assert assess_collision(fresh) == reference
    other = assess_collision(make(), 4.0)  # other parameters are their own assessment
    assert other == c._assess(make(), 4.0, c.ASSESSMENT_STEP, BMW_320I)


def test_a_world_without_an_outlook_has_no_latest_assessment() -> None:
    assert c.latest_assessment(ew.world(ew.straight_road(2), (EGO_X, 1.75, 0.0, 15.0), [ahead(20.0)])) is None
