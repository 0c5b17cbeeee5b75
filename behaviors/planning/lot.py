"""The parking lot as the planners and the parking behaviors' conditions see it.

Parking lots are lanelets of type ``parking`` (not linked to the road); the goal spot is the
planning problem's goal shape with its orientation interval; parked cars are the static objects.
The condition helpers are cheap and vectorised because they run every tick.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from behaviors.planning.occupancy import box_polygons
from behaviors.planning.pose import Pose, wrap_angle
from scenario_library.commonroad.model import (
    Circle,
    Interval,
    PlanningProblem,
    Polygon,
    Rectangle,
    ShapeGroup,
    State,
)
from scenario_library.network import RoadNetwork
from scenario_library.world import World

__all__ = [
    "EXIT_CLEARANCE",
    "PARKING_TYPE",
    "STATIC_KIND",
    "drivable_area",
    "exit_goal",
    "free_space",
    "goal_of_problem",
    "in_parking_area",
    "parking_distance",
    "parking_goal",
    "parking_lot",
    "parking_reached",
    "static_obstacles",
]

PARKING_TYPE = "parking"
"""Lanelet type of parking lots and garages."""

STATIC_KIND = "static"
"""`Objects.kinds` entry of obstacles that never move (parked vehicles)."""

EXIT_CLEARANCE = 0.5
"""How far (m) the ego's rear stays ahead of the start of the lanelet it leaves the garage onto."""

_lots: dict[int, tuple[RoadNetwork, BaseGeometry | None]] = {}


def parking_lot(world: World) -> BaseGeometry | None:
    """Union of the lanelets of type ``parking`` (``None`` if the map has none); cached per map."""
    network = world.network
    cached = _lots.get(id(network))
    if cached is not None and cached[0] is network:
        return cached[1]
    ids = network.ids_of_type(PARKING_TYPE)
    lot = shapely.union_all([network.polygon(i) for i in ids]) if ids else None
    if lot is not None:
        shapely.prepare(lot)
    if len(_lots) > 32:
        _lots.clear()
    _lots[id(network)] = (network, lot)
    return lot


def _heading(state: State, shape: object) -> float | None:
    if isinstance(shape, ShapeGroup) and shape.shapes:
        return _heading(state, shape.shapes[0])
    orientation = state.orientation
    if isinstance(orientation, Interval):
        return orientation.midpoint
    if isinstance(orientation, int | float):
        return float(orientation)
    if isinstance(shape, Rectangle):
        return shape.orientation
    return None


def _centre(shape: object) -> tuple[float, float] | None:
    if isinstance(shape, Rectangle | Circle):
        return float(shape.center[0]), float(shape.center[1])
    if isinstance(shape, ShapeGroup):
        return _centre(shape.shapes[0]) if shape.shapes else None
    if isinstance(shape, Polygon):
        c = shape.geometry().centroid
        return float(c.x), float(c.y)
    return None


def goal_of_problem(problem: PlanningProblem | None) -> Pose | None:
    """The first goal state with a shaped position and a heading, as a pose.

    Position: the shape's centre (of a group's first shape: one spot, not the middle between
    several); heading: the orientation interval's middle (else the exact orientation, else a
    rectangle's own orientation). Lanelet goals give no spot: ``None``.
    """
    if problem is None:
        return None
    for state in problem.goal_states:
        centre = _centre(state.position)
        heading = _heading(state, state.position)
        if centre is not None and heading is not None:
            return Pose(centre[0], centre[1], wrap_angle(heading))
    return None


@dataclass(slots=True)
class _GoalSlot:
    """This module's per-tick slot of a world: the goal pose, once it has been looked up."""

    known: bool = False
    pose: Pose | None = None


def parking_goal(world: World) -> Pose | None:
    """The goal parking pose (box centre and heading) of the world's planning problem (kept for the
    tick in the world's slot: the situation asks several times)."""
    slot = world.slot(_GoalSlot)
    if slot.known:
        return slot.pose
    pose = _goal_of(world.problem)
    slot.known, slot.pose = True, pose
    return pose


_LAST_GOAL: list[tuple[PlanningProblem | None, Pose | None]] = []
"""The last problem looked up with its goal pose: a run asks about one (frozen) problem every tick."""


def _goal_of(problem: PlanningProblem | None) -> Pose | None:
    """`goal_of_problem`, kept for the last problem asked about (recognised by identity: the entry
    holds the problem, so its id cannot be reused while it is kept)."""
    if _LAST_GOAL and _LAST_GOAL[0][0] is problem:
        return _LAST_GOAL[0][1]
    pose = goal_of_problem(problem)
    _LAST_GOAL[:] = [(problem, pose)]
    return pose


def in_parking_area(world: World) -> bool:
    """Whether the ego's centre lies in a parking lot."""
    lot = parking_lot(world)
    return lot is not None and bool(shapely.contains_xy(lot, world.ego.x, world.ego.y))


def free_space(world: World, radius: float) -> bool:
    """Whether no moving-kind object (anything but static obstacles) has its centre within
    ``radius`` (m) of the ego's centre."""
    objects = world.objects
    if len(objects) == 0:
        return True
    near = np.flatnonzero(np.hypot(objects.x - world.ego.x, objects.y - world.ego.y) < radius)
    return all(objects.kinds[i] == STATIC_KIND for i in near.tolist())


def parking_distance(world: World) -> float:
    """Distance (m) from the ego's centre to the goal spot's centre; ``inf`` without a spot."""
    goal = parking_goal(world)
    if goal is None:
        return math.inf
    return math.hypot(goal.x - world.ego.x, goal.y - world.ego.y)


def parking_reached(world: World, r_min: float, heading_tolerance: float) -> bool:
    """Whether the ego is within ``r_min`` (m) and ``heading_tolerance`` (rad) of the goal pose."""
    goal = parking_goal(world)
    if goal is None:
        return False
    near = math.hypot(goal.x - world.ego.x, goal.y - world.ego.y) <= r_min
    return near and abs(wrap_angle(world.ego.heading - goal.heading)) <= heading_tolerance


def static_obstacles(world: World) -> BaseGeometry:
    """Union of the oriented boxes of the static objects (the parked vehicles)."""
    o = world.objects
    mask = np.array([kind == STATIC_KIND for kind in o.kinds], dtype=bool)
    if not mask.any():
        return shapely.GeometryCollection()
    boxes = [
        box_polygons(o.x[i], o.y[i], o.heading[i], float(o.length[i]), float(o.width[i]))[0]
        for i in np.nonzero(mask)[0]
    ]
    return shapely.union_all(boxes)


_CRACK = 1e-3
"""The widest gap (m) between drivable parts that `drivable_area` closes: far below a cell."""


def drivable_area(world: World, window: BaseGeometry, anchors: Sequence[Pose] = ()) -> BaseGeometry:
    """Where the ego may drive in ``window``: the parking lots, the route's lanelets and the
    drivable lanelets under the ego and the ``anchors`` (start and goal), so that a maneuver
    in the lot never cuts across an unrelated road or a sidewalk."""
    network = world.network
    ego = world.ego
    points = [(ego.x, ego.y), *((a.x, a.y) for a in anchors)]
    under = {lid for x, y in points for lid in network.lanelets_at(x, y)}
    route = world.route
    parts = [
        network.polygon(lid)
        for lid in network.lanelets_intersecting(window)
        if network.is_drivable(lid) and ((route is not None and lid in route) or lid in under)
    ]
    lot = parking_lot(world)
    if lot is not None:
        parts.append(lot)
    if not parts:
        return shapely.GeometryCollection()
    # Lanelets that meet at an angle leave a rounding crack between them; a morphological closing
    # by _CRACK (mitred, so corners stay put) removes it before the planner's raster would widen it.
    area = shapely.union_all(parts)
    return area.buffer(_CRACK, join_style="mitre").buffer(-_CRACK, join_style="mitre")


def exit_goal(world: World) -> Pose | None:
    """Where leaving the garage ends: on the centre line of the route's first drivable lanelet
    (not a parking one), the ego's rear `EXIT_CLEARANCE` past its start, heading along it."""
    route = world.route
    if route is None:
        return None
    network = world.network
    for lanelet_id in route.lanelet_ids:
        if not network.is_drivable(lanelet_id) or PARKING_TYPE in network.types(lanelet_id):
            continue
        line = network.center(lanelet_id)
        steps = np.hypot(*np.diff(line, axis=0).T)
        stations = np.concatenate([[0.0], np.cumsum(steps)])
        s = min(0.5 * world.ego.length + EXIT_CLEARANCE, 0.5 * float(stations[-1]))
        x = float(np.interp(s, stations, line[:, 0]))
        y = float(np.interp(s, stations, line[:, 1]))
        k = min(int(np.searchsorted(stations, s, side="right")) - 1, len(line) - 2)
        heading = math.atan2(line[k + 1, 1] - line[k, 1], line[k + 1, 0] - line[k, 0])
        return Pose(x, y, heading)
    return None
