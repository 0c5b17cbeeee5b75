"""The paper route is drivable end to end by a simple controller on the library's own corridors.

A kinematic single-track model with pure-pursuit steering follows the reference line of the
``FollowEgoLane`` corridor, or of the ``ChangeLane`` corridor whenever the route has a lane change
due before the ego lane's corridor ends. It must reach the end of the route, stop there, and keep
its whole shape on drivable lanelets all the way.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import shapely

from scenario_library.corridor import Corridor, follow_lane_corridor, lane_change_corridor
from scenario_library.geometry import interpolate, project
from scenario_library.library import load
from scenario_library.network import RoadNetwork
from scenario_library.routing import Route, route_for_problem

DT = 0.1
WHEELBASE, LENGTH, WIDTH = 2.579, 4.508, 1.61
MAX_STEER, ACCEL, BRAKE = 0.6, 2.0, 3.0


def _corridor(net: RoadNetwork, route: Route, x: float, y: float, heading: float) -> Corridor:
    """``ChangeLane``'s corridor if a change toward the route is due in the ego lane, else the lane's."""
    where = net.locate(x, y, heading)
    follow = follow_lane_corridor(net, where, route)
    status = route.status(where.lanelet_id)
    if status.direction is None or not route.lane_changes_due(where.lanelet_id, where.s, follow.length):
        return follow
    target = net.neighbour(where.lanelet_id, status.direction)
    if target is None or target not in route or route.lane_changes_needed(target) >= status.lane_changes:
        return follow  # the change is due further on, beyond this lane's next turn
    return lane_change_corridor(net, where, status.direction, route, d_max_lane_change=40.0)


def test_paper_route_is_drivable_end_to_end() -> None:
    scenario = load("paper_route")
    net = RoadNetwork.from_scenario(scenario)
    problem = next(iter(scenario.planning_problems.values()))
    route = route_for_problem(net, problem)
    start = problem.initial_state
    assert start.point is not None and isinstance(start.orientation, float)
    x, y = float(start.point[0]), float(start.point[1])
    heading, v = start.orientation, float(start.velocity or 0.0)  # type: ignore[arg-type]
    drivable = shapely.union_all([net.polygon(lid) for lid in net.ids if net.is_drivable(lid)])
    drivable = drivable.union(shapely.union_all([net.polygon(lid) for lid in net.ids_of_type("parking")]))
    corridor, visited = None, []
    for step in range(3000):
        if step % 5 == 0:
            corridor = _corridor(net, route, x, y, heading)
        assert corridor is not None
        here = float(project(corridor.reference, [[x, y]]).s[0])
        lookahead = max(6.0, 0.9 * v)
        target = interpolate(corridor.reference, here + lookahead)
        alpha = math.atan2(target[1] - y, target[0] - x) - heading
        steer = float(np.clip(math.atan2(2 * WHEELBASE * math.sin(alpha), lookahead), -MAX_STEER, MAX_STEER))
        remaining = corridor.length - here
        wanted = min(float(corridor.speed_at(here)), math.sqrt(max(0.0, 2 * 1.5 * (remaining - 4.0))))
        v = float(np.clip(wanted, v - BRAKE * DT, v + ACCEL * DT))
        x += v * math.cos(heading) * DT
        y += v * math.sin(heading) * DT
        heading += v / WHEELBASE * math.tan(steer) * DT
        body = shapely.affinity.rotate(
            shapely.box(x - LENGTH / 2 + 1.3, y - WIDTH / 2, x + LENGTH / 2 + 1.3, y + WIDTH / 2),
            heading,
            origin=(x, y),
            use_radians=True,
        )
        assert drivable.covers(body) or drivable.intersection(body).area > body.area - 0.05, (
            f"left the road at t={step * DT:.1f} s, ({x:.1f}, {y:.1f})"
        )
        visited.append(net.locate(x, y, heading).lanelet_id)
        if v < 0.05 and step > 50 and visited[-1] == route.end:
            break
    assert visited[-1] == route.end, f"stopped on lanelet {visited[-1]}, not at the route's end {route.end}"
    path = list(dict.fromkeys(visited))
    assert set(path) <= set(route.lanes), "the ego left the route's corridor"
    sideways = [(a, b) for a, b in itertools.pairwise(path) if b in (net.left(a), net.right(a))]
    assert len(sideways) == route.lane_change_count
