"""Small hand-made parking lots for the planner tests, and checks every planned path must pass."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from behaviors.planning import Pose
from behaviors.planning.occupancy import box_polygons
from behaviors.planning.path import ParkingPath
from scenario_library.commands import DrivingCommand
from scenario_library.commonroad.model import (
    Interval,
    Lanelet,
    Obstacle,
    Rectangle,
    Scenario,
    State,
)
from scenario_library.library import load
from scenario_library.network import RoadNetwork
from scenario_library.routing import Route, plan_route, route_for_problem
from scenario_library.vehicle import BMW_320I, state_from_center
from scenario_library.world import World
from simulation.simulator import Simulator
from tests import worlds

EGO_LENGTH, EGO_WIDTH = BMW_320I.length, BMW_320I.width
OFFSET = 0.5 * BMW_320I.wheelbase
RADIUS = 5.0
PARKED_LENGTH, PARKED_WIDTH = 4.5, 1.8


def lanelet(lanelet_id: int, x0: float, y0: float, x1: float, y1: float, types: tuple[str, ...]) -> Lanelet:
    """A rectangular lanelet running along +x from ``x0`` to ``x1`` between ``y0`` (right) and ``y1``."""
    return worlds.rectangle_lanelet(lanelet_id, x0, y0, x1, y1, types).lanelets[lanelet_id]


def parked(obstacle_id: int, pose: Pose) -> Obstacle:
    return worlds.obstacle(
        obstacle_id,
        "static",
        "parkedVehicle",
        pose.x,
        pose.y,
        pose.heading,
        0.0,
        Rectangle(length=PARKED_LENGTH, width=PARKED_WIDTH),
    )


def scenario(
    lanelets: list[Lanelet], cars: list[Pose], start: Pose, goal: Pose, tolerance: float = math.radians(10)
) -> Scenario:
    """A scenario with the given map, parked cars, and a planning problem from ``start`` to a spot."""
    target = State(
        time_step=Interval(0, 2000),
        position=Rectangle(5.0, 3.0, np.array([goal.x, goal.y]), goal.heading),
        orientation=Interval(goal.heading - tolerance, goal.heading + tolerance),
    )
    return worlds.scenario(
        worlds.Map({ll.lanelet_id: ll for ll in lanelets}),
        [parked(900 + i, c) for i, c in enumerate(cars)],
        ego=(start.x, start.y, 0.0, start.heading),
        goal=target,
        benchmark_id="ZAM_PlannerTest-1_1_T-1",
    )


@dataclass(frozen=True, slots=True)
class Lot:
    """A scenario with the start and goal pose of its problem."""

    scenario: Scenario
    start: Pose
    goal: Pose


def perpendicular_lot(backwards: bool) -> Lot:
    """A 40 m x 28 m lot with an 8 m aisle along y = 10 and 3 m spots on both sides; the goal spot
    (x = 16, north row) between parked cars, nose in or (``backwards``) facing the aisle."""
    lot = lanelet(1, 0.0, 0.0, 40.0, 28.0, ("parking",))
    north = [Pose(10.0 + 3.0 * k, 16.5, math.pi / 2) for k in range(6)]
    south = [Pose(10.0 + 3.0 * k, 3.5, -math.pi / 2) for k in range(6)]
    goal = Pose(16.0, 16.5, -math.pi / 2 if backwards else math.pi / 2)
    cars = [p for p in north if abs(p.x - goal.x) > 0.1] + south
    start = Pose(3.0, 10.0, 0.0)
    return Lot(scenario([lot], cars, start, goal), start, goal)


def parallel_lot(gap: float = 8.5) -> Lot:
    """A 7 m wide strip along x with a curb at y = 0: parallel-parked cars leave a gap of ``gap``
    metres, the goal is the middle of the gap by the curb, heading along the strip."""
    strip = lanelet(1, 0.0, 0.0, 45.0, 7.0, ("parking",))
    behind = Pose(10.0, 1.2, 0.0)
    ahead = Pose(10.0 + PARKED_LENGTH + gap, 1.2, 0.0)
    goal = Pose(0.5 * (behind.x + ahead.x), 1.25, 0.0)
    start = Pose(3.0, 5.0, 0.0)
    return Lot(scenario([strip], [behind, ahead], start, goal), start, goal)


def garage_lot() -> tuple[Lot, Route]:
    """A lot with the ego nose-in in a spot between parked cars and a road leaving the lot's west
    edge westwards; the route is that road."""
    lot = lanelet(1, 0.0, 0.0, 30.0, 24.0, ("parking",))
    road = Lanelet(
        2,
        np.array([[0.0, 8.25], [-60.0, 8.25]]),
        np.array([[0.0, 11.75], [-60.0, 11.75]]),
        lanelet_types=("urban",),
    )
    spots = [Pose(9.0 + 3.0 * k, 16.5, math.pi / 2) for k in range(5)]
    start = spots[2]
    cars = [p for p in spots if p is not start]
    goal = Pose(-3.0, 10.0, math.pi)
    sc = scenario([lot, road], cars, start, goal)
    return Lot(sc, start, goal), plan_route(network_of(sc), [2], [2])


network_of = worlds.network_of


def world(sc: Scenario, ego: Pose, velocity: float = 0.0, route: Route | None = None) -> World:
    """The environment model with the ego at ``ego`` (box centre), as the closed loop builds it."""
    return worlds.world(sc, (ego.x, ego.y, ego.heading, velocity), route=route)


def observed(sim: Simulator, route: Route | None) -> World:
    """The environment model of the simulator's current step, as the closed loop builds it."""
    return worlds.world(sim.scenario, simulator=sim, route=route)


def entrance(name: str) -> tuple[Scenario, Pose]:
    """A built-in scenario and a pose 3 m before the end of its route, where the lot begins."""
    sc = load(name)
    network = RoadNetwork.from_scenario(sc)
    route = route_for_problem(network, next(iter(sc.planning_problems.values())))
    line = network.center(route.end)
    heading = math.atan2(line[-1, 1] - line[-2, 1], line[-1, 0] - line[-2, 0])
    return sc, Pose(float(line[-1, 0]), float(line[-1, 1]), heading).ahead(-3.0)


# --- checks -------------------------------------------------------------------------------


def rear_axle(path: ParkingPath) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rear-axle positions and headings of all legs, joined."""
    pos = np.concatenate([leg.positions for leg in path.legs])
    head = np.concatenate([leg.headings for leg in path.legs])
    x = pos[:, 0] - OFFSET * np.cos(head)
    y = pos[:, 1] - OFFSET * np.sin(head)
    return x, y, head


def max_curvature(path: ParkingPath) -> float:
    """The largest curvature of the rear axle's path between consecutive poses of any leg."""
    worst = 0.0
    for leg in path.legs:
        h = np.unwrap(leg.headings)
        x = leg.positions[:, 0] - OFFSET * np.cos(h)
        y = leg.positions[:, 1] - OFFSET * np.sin(h)
        ds = np.hypot(np.diff(x), np.diff(y))
        dh = np.abs(np.diff(h))
        # exact on arcs: a chord c spanning a turn t has curvature 2 sin(t / 2) / c
        worst = max(worst, float(np.max(2.0 * np.sin(0.5 * dh) / np.maximum(ds, 1e-9))))
    return worst


def swept(path: ParkingPath) -> np.ndarray:
    """The ego's boxes at every pose of the path."""
    pos = np.concatenate([leg.positions for leg in path.legs])
    head = np.concatenate([leg.headings for leg in path.legs])
    return box_polygons(pos[:, 0], pos[:, 1], head, EGO_LENGTH, EGO_WIDTH)


def obstacle_boxes(sc: Scenario) -> BaseGeometry:
    boxes = []
    for o in sc.obstacles.values():
        if o.kind != "static" or o.initial_state is None:
            continue
        assert isinstance(o.shape, Rectangle)
        pos = o.initial_state.position
        assert isinstance(pos, np.ndarray)
        boxes.append(
            box_polygons(pos[0], pos[1], float(o.initial_state.orientation), o.shape.length, o.shape.width)[0]  # type: ignore[arg-type]
        )
    return shapely.union_all(boxes) if boxes else shapely.GeometryCollection()


def collides(path: ParkingPath, sc: Scenario) -> bool:
    return bool(np.any(shapely.intersects(swept(path), obstacle_boxes(sc))))


def inside(path: ParkingPath, area: BaseGeometry) -> bool:
    return bool(np.all(shapely.within(swept(path), area.buffer(1e-6))))


@dataclass(frozen=True, slots=True)
class Drive:
    """The outcome of a closed-loop run."""

    final: Pose
    velocity: float
    collision: tuple[int, ...]
    reversed: bool
    ticks: int


def drive(
    sc: Scenario,
    start: Pose,
    command: Callable[[World], DrivingCommand],
    seconds: float,
    route: Route | None = None,
) -> Drive:
    """Run the simulator from ``start`` at rest with ``command(world)`` every tick."""
    network = network_of(sc)
    sim = Simulator(
        sc, ego=state_from_center(start.x, start.y, start.heading, 0.0, BMW_320I), network=network
    )
    reversed_ = False
    collision: tuple[int, ...] = ()
    ticks = 0
    standing = 0.0
    for ticks in range(1, int(seconds / sim.dt) + 1):
        w = observed(sim, route)
        if sim.observe().collision:
            collision = sim.observe().collision
            break
        sim.execute(command(w))
        reversed_ = reversed_ or sim.ego.velocity < -0.05
        standing = standing + sim.dt if abs(sim.ego.velocity) < 0.01 else 0.0
        if standing > 2.0 and ticks > 50:
            break
    ego = sim.observe().ego
    return Drive(Pose(ego.x, ego.y, ego.heading), ego.velocity, collision, reversed_, ticks)
