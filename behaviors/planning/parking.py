"""Paths into a parking spot (ParkNearGoal) and out of a garage (LeaveGarage), planned once.

The command is asked for every tick, a plan takes a good part of a tick's budget, and the
environment is assumed static: so a path is planned once per goal and kept; each tick hands out
the rest of the current leg. A new plan is made only when the ego strays more than
``replan_deviation`` from its leg, when the goal or the parked vehicles change, or for a short
correction when the ego came to rest off the goal.

The lot's condition helpers (`free_space`, `parking_distance`, ...) are re-exported here so that
the behaviors find everything about parking in one module.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import shapely

from behaviors.planning.errors import NoGoalError, NoPathError
from behaviors.planning.hybrid_astar import SearchParameters, search
from behaviors.planning.lot import (
    STATIC_KIND,
    drivable_area,
    exit_goal,
    parking_goal,
    static_obstacles,
)
from behaviors.planning.occupancy import Footprint, OccupancyGrid, box_polygons
from behaviors.planning.path import ParkingPath, SpeedProfile
from behaviors.planning.pose import Pose, wrap_angle
from behaviors.planning.yielding import yield_to_road_users
from scenario_library.commands import TrajectoryCommand
from scenario_library.vehicle import BMW_320I
from scenario_library.world import World

__all__ = [
    "DEFAULT_PARAMETERS",
    "EXIT_VARIANT",
    "PARK_VARIANT",
    "PlannerParameters",
    "clear_plans",
    "garage_exit_plan",
    "parking_plan",
    "plan_garage_exit",
    "plan_parking",
    "plan_path",
]

PARK_VARIANT = "park"
EXIT_VARIANT = "leave_garage"


@dataclass(frozen=True, slots=True)
class PlannerParameters:
    """Vehicle geometry, clearances and tolerances of the parking planner (SI units).

    ``margins`` are the clearances to parked vehicles tried in turn; ``window_margin`` pads the
    planning area around start and goal; ``leg_done_distance`` is how close to a leg's end the
    ego must come to rest before the next leg is handed out; a path that ends more than
    ``correction_distance`` / ``correction_heading`` off the goal gets up to ``max_corrections``
    correction maneuvers; within ``at_goal_distance`` / ``at_goal_heading`` the ego just holds.
    """

    wheelbase: float = BMW_320I.wheelbase
    search: SearchParameters = field(default_factory=SearchParameters)
    speeds: SpeedProfile = field(default_factory=SpeedProfile)
    resolution: float = 0.15
    margins: tuple[float, ...] = (0.25, 0.1)
    window_margin: float = 14.0
    max_distance: float = 120.0
    time_budget: float | None = None
    replan_deviation: float = 1.0
    leg_done_distance: float = 0.4
    standstill_speed: float = 0.1
    at_goal_distance: float = 0.05
    at_goal_heading: float = 0.02
    correction_distance: float = 0.2
    correction_heading: float = 0.06
    max_corrections: int = 2


DEFAULT_PARAMETERS = PlannerParameters()

_CACHE_SIZE = 16


@dataclass(frozen=True, slots=True, eq=False)
class _Plan:
    path: ParkingPath
    leg: int
    network: object
    corrections: int = 0


_plans: OrderedDict[tuple[object, ...], _Plan] = OrderedDict()
_failures: OrderedDict[tuple[object, ...], tuple[object, Pose, NoPathError]] = OrderedDict()
"""Plans that failed, by key: the network, the start and the error. A start within
``replan_deviation`` of a failed one fails alike, without spending another planning budget."""


def clear_plans() -> None:
    """Forget every kept path and failure (the next command plans afresh)."""
    _plans.clear()
    _failures.clear()


def _remember(table: OrderedDict[tuple[object, ...], Any], key: tuple[object, ...], value: Any) -> None:
    table[key] = value
    table.move_to_end(key)
    while len(table) > _CACHE_SIZE:
        table.popitem(last=False)


def plan_path(
    world: World,
    start: Pose,
    goal: Pose,
    variant: str = PARK_VARIANT,
    parameters: PlannerParameters = DEFAULT_PARAMETERS,
    initial_direction: int = 0,
) -> ParkingPath:
    """A collision-free, feasible path of box-centre poses from ``start`` to ``goal``.

    Obstacles are the world's static objects, kept ``margins[0]`` away (the smaller margins are
    tried if that fails, e.g. when starting close to a parked car); the vehicle stays inside the
    parking lots and lanelets around start and goal. The search is bounded by its expansions
    (``search.max_expansions``), so a plan is the same on every machine and under any load; a
    ``time_budget`` (seconds, shared by all tries) adds a wall-clock limit for real-time use.

    Raises
    ------
    NoPathError
        If no margin admits a path or the poses lie more than ``max_distance`` apart (the lot's
        planner is no route planner); names start and goal.
    """
    if start.distance_to(goal) > parameters.max_distance:
        raise NoPathError(start, goal, f"farther apart than the planner's {parameters.max_distance:.0f} m")
    ego = world.ego
    offset = 0.5 * parameters.wheelbase
    rear_start = start.ahead(-offset)
    rear_goal = goal.ahead(-offset)
    pad = parameters.window_margin
    bounds = (
        min(start.x, goal.x) - pad,
        min(start.y, goal.y) - pad,
        max(start.x, goal.x) + pad,
        max(start.y, goal.y) + pad,
    )
    window = shapely.box(*bounds)
    ends = box_polygons(
        [start.x, goal.x], [start.y, goal.y], [start.heading, goal.heading], ego.length, ego.width
    )
    drivable = shapely.union_all([drivable_area(world, window, (start, goal)), *ends]).intersection(window)
    obstacles = static_obstacles(world)
    footprint = Footprint.of(ego.length, ego.width, offset, parameters.resolution)
    failure: NoPathError | None = None
    deadline = math.inf if parameters.time_budget is None else time.perf_counter() + parameters.time_budget
    for margin in parameters.margins:
        grid = OccupancyGrid.build(drivable, obstacles, bounds, parameters.resolution, margin)
        try:
            samples = search(
                rear_start, rear_goal, grid, footprint, parameters.search, initial_direction, deadline
            )
        except NoPathError as error:
            failure = error
            continue
        return ParkingPath.from_samples(samples, offset, parameters.speeds, goal, variant)
    assert failure is not None
    raise NoPathError(start, goal, failure.detail)


def _signature(world: World) -> bytes:
    o = world.objects
    mask = np.array([kind == STATIC_KIND for kind in o.kinds], dtype=bool)
    rows = np.column_stack([o.x, o.y, o.heading, o.length, o.width])[mask] if len(o) else np.zeros((0, 5))
    return np.round(rows, 2).tobytes()


def _key(world: World, variant: str, goal: Pose) -> tuple[object, ...]:
    return (
        variant,
        id(world.network),
        round(goal.x, 2),
        round(goal.y, 2),
        round(goal.heading, 3),
        _signature(world),
    )


def _leg_done(plan: _Plan, world: World, p: PlannerParameters) -> bool:
    leg = plan.path.legs[plan.leg]
    ego = world.ego
    if abs(ego.velocity) > p.standstill_speed:
        return False
    _, station, _ = leg.locate(ego.x, ego.y)
    near_end = math.hypot(leg.end.x - ego.x, leg.end.y - ego.y) <= p.leg_done_distance
    return near_end or station >= leg.length - p.leg_done_distance


def _needs_correction(plan: _Plan, world: World, goal: Pose, p: PlannerParameters) -> bool:
    """Whether the ego came to rest at the path's end but missed the goal by more than tolerated.

    The tracking controller cuts corners; a short correction maneuver from where it stopped
    (parking in several moves, as drivers do) settles what a single pass leaves.
    """
    if plan.leg < len(plan.path.legs) - 1 or plan.corrections >= p.max_corrections:
        return False
    if not _leg_done(plan, world, p):
        return False
    ego = world.ego
    off = math.hypot(goal.x - ego.x, goal.y - ego.y) > p.correction_distance
    return off or abs(wrap_angle(goal.heading - ego.heading)) > p.correction_heading


def _current(world: World, goal: Pose, variant: str, p: PlannerParameters) -> _Plan:
    """The kept plan towards ``goal`` advanced to the ego's leg, or a fresh one."""
    key = _key(world, variant, goal)
    plan = _plans.get(key)
    corrections = 0
    deviation = math.inf
    if plan is not None and plan.network is not world.network:
        plan = None
    if plan is not None:
        while plan.leg < len(plan.path.legs) - 1 and _leg_done(plan, world, p):
            plan = replace(plan, leg=plan.leg + 1)
        _, _, deviation = plan.path.legs[plan.leg].locate(world.ego.x, world.ego.y)
        correct = _needs_correction(plan, world, goal, p)
        if deviation <= p.replan_deviation and not correct:
            _remember(_plans, key, plan)
            return plan
        corrections = plan.corrections + (1 if correct else 0)
    ego = world.ego
    start = Pose(ego.x, ego.y, ego.heading)
    failed = _failures.get(key)
    if (
        failed is not None
        and failed[0] is world.network
        and failed[1].distance_to(start) <= p.replan_deviation
    ):
        raise failed[2]
    moving = 0 if abs(ego.velocity) < p.standstill_speed else (1 if ego.velocity > 0 else -1)
    try:
        path = plan_path(world, start, goal, variant, p, moving)
    except NoPathError as error:
        if plan is None or deviation > p.replan_deviation:
            _remember(_failures, key, (world.network, start, error))
            raise
        # No correction fits: stay where the first pass ended.
        plan = replace(plan, corrections=p.max_corrections)
        _remember(_plans, key, plan)
        return plan
    _failures.pop(key, None)
    plan = _Plan(path, 0, world.network, corrections)
    _remember(_plans, key, plan)
    return plan


def _hold(world: World, goal: Pose, variant: str) -> TrajectoryCommand:
    """Stand still where the ego is (it has arrived)."""
    ego = world.ego
    return ParkingPath.standing(Pose(ego.x, ego.y, ego.heading), goal, variant).command(0, ego.x, ego.y)


def _arrived(world: World, goal: Pose, p: PlannerParameters) -> bool:
    ego = world.ego
    return (
        math.hypot(goal.x - ego.x, goal.y - ego.y) <= p.at_goal_distance
        and abs(wrap_angle(goal.heading - ego.heading)) <= p.at_goal_heading
    )


def _drive(world: World, goal: Pose, variant: str, p: PlannerParameters) -> TrajectoryCommand:
    if _arrived(world, goal, p):
        return _hold(world, goal, variant)
    plan = _current(world, goal, variant, p)
    return yield_to_road_users(world, plan.path.command(plan.leg, world.ego.x, world.ego.y))


def parking_plan(
    world: World, goal: Pose | None = None, parameters: PlannerParameters = DEFAULT_PARAMETERS
) -> ParkingPath:
    """The whole kept path into the goal spot (planned now if there is none)."""
    target = _parking_target(world, goal)
    return _current(world, target, PARK_VARIANT, parameters).path


def garage_exit_plan(world: World, parameters: PlannerParameters = DEFAULT_PARAMETERS) -> ParkingPath:
    """The whole kept path out of the garage (planned now if there is none)."""
    return _current(world, _exit_target(world), EXIT_VARIANT, parameters).path


def _parking_target(world: World, goal: Pose | None) -> Pose:
    target = goal if goal is not None else parking_goal(world)
    if target is None:
        raise NoGoalError("the planning problem has no goal spot (a shaped position with a heading)")
    return target


def _exit_target(world: World) -> Pose:
    target = exit_goal(world)
    if target is None:
        raise NoGoalError("the world has no route with a drivable lanelet to leave the garage onto")
    return target


def plan_parking(
    world: World, goal: Pose | None = None, parameters: PlannerParameters = DEFAULT_PARAMETERS
) -> TrajectoryCommand:
    """ParkNearGoal's command: the rest of the current leg of a path into the goal spot.

    ``goal`` defaults to the planning problem's goal (`parking_goal`). Forward and backward legs
    alternate at standstill; at the goal the command holds the ego.

    Raises
    ------
    NoGoalError
        If there is no goal spot.
    NoPathError
        If no collision-free path exists; names start and goal.
    """
    return _drive(world, _parking_target(world, goal), PARK_VARIANT, parameters)


def plan_garage_exit(world: World, parameters: PlannerParameters = DEFAULT_PARAMETERS) -> TrajectoryCommand:
    """LeaveGarage's command: the rest of the current leg of a path onto the route's first lane.

    Raises
    ------
    NoGoalError
        If the world has no route with a drivable lanelet.
    NoPathError
        If no collision-free path exists; names start and goal.
    """
    return _drive(world, _exit_target(world), EXIT_VARIANT, parameters)
