"""URBAN_DRIVING's cost computed end to end at the paper's point E: corridors of the paper's lengths
on a road like Fig. 6, v_hat and J from the estimator, and the paper's decision."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behaviors import parameters as p
from behaviors.change_lane import ChangeLane
from behaviors.costs import maneuver_cost, urban_inputs
from behaviors.follow_ego_lane import FollowEgoLane
from behaviors.planning import Pose
from scenario_library.commonroad.model import Interval, LaneletSet, Location, PlanningProblem, Scenario, State
from scenario_library.library.authoring import LANE_WIDTH, MapBuilder, RoadPath, kmh
from scenario_library.library.authoring import Pose as MapPose
from tests.behaviors.planning.lots import world

FOLLOW_LENGTH = 74.0
"""The paper's FollowEgoLane corridor at point E (m): to the last point where the change is possible."""
CHANGE_LENGTH = 243.0
"""...and its ChangeLaneRight corridor (m): through the right turn to the route's end."""


def fig_6() -> tuple[Scenario, Pose]:
    """Two lanes at 50 km/h; the ego in the left lane 74 m before a junction where only the right lane
    turns right (the left one goes straight on, off the route); after the turn the route runs on
    to end 243 m (along the right lane) from the ego."""
    b = MapBuilder()
    ego_s = 20.0
    approach = b.section(
        RoadPath(MapPose(0.0, 0.0, 0.0)).straight(ego_s + FOLLOW_LENGTH, step=2.0), [0, 1], speed=kmh(50)
    )
    straight = b.section(RoadPath(approach.end).straight(40.0), [1], sign=b.sign_of(approach[1]))
    b.link(approach, straight, {1: 1})
    turn = b.section(RoadPath(approach.end).turn(20.0, -90.0), [0], sign=b.sign_of(approach[0]))
    b.connect(approach[0], turn[0])
    turned = float(np.hypot(*np.diff(turn.path.points(0.5 * LANE_WIDTH), axis=0).T).sum())
    rest = b.section(
        RoadPath(turn.end).straight(CHANGE_LENGTH - FOLLOW_LENGTH - turned, step=2.0),
        [0],
        sign=b.sign_of(approach[0]),
    )
    b.connect(turn[0], rest[0])
    lanelets, signs, intersections = b.freeze()
    ego = approach.pose(1, ego_s)
    initial = State(
        time_step=0,
        position=np.array([ego.x, ego.y]),
        orientation=ego.heading,
        velocity=kmh(30),
        yaw_rate=0.0,
        slip_angle=0.0,
    )
    goal = State(time_step=Interval(1, 1000), position=LaneletSet((rest[0],)), velocity=Interval(0.0, 0.1))
    scenario = Scenario(
        time_step=0.1,
        benchmark_id="ZAM_PointE-1_1_T-1",
        lanelets=lanelets,
        traffic_signs=signs,
        intersections=intersections,
        planning_problems={1: PlanningProblem(1, initial, (goal,))},
        location=Location(),
    )
    return scenario, Pose(ego.x, ego.y, ego.heading)


def test_point_e_end_to_end() -> None:
    scenario, ego = fig_6()
    at_e = world(scenario, ego, velocity=kmh(30))
    follow = FollowEgoLane().command(at_e)
    change = ChangeLane("right").command(at_e)
    assert follow.length == pytest.approx(FOLLOW_LENGTH, abs=2.0)
    assert change.length == pytest.approx(CHANGE_LENGTH, abs=3.0)
    f, c = urban_inputs(follow, at_e), urban_inputs(change, at_e)
    assert f is not None and c is not None
    assert (f.lane_changes_needed, f.lane_change) == (1, False)
    assert (c.lane_changes_needed, c.lane_change) == (0, True)
    j_follow = maneuver_cost(f.v_hat, f.lane_changes_needed, f.lane_change)
    j_change = maneuver_cost(c.v_hat, c.lane_changes_needed, c.lane_change)
    # The paper's figures (25.0 and 33.4 km/h, J -15.0 and -28.4 km/h) from its estimator; ours, from
    # the corridors' speed limits, curvature and the stop at each end, must give its decision.
    assert f.v_hat < c.v_hat
    assert j_change < j_follow - p.URBAN_HYSTERESIS  # ChangeLaneRight wins, beyond the hysteresis
    assert 15.0 < f.v_hat / p.KMH < 40.0 and 20.0 < c.v_hat / p.KMH < 50.0
    assert math.isfinite(j_follow) and math.isfinite(j_change)
