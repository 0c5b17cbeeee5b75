"""The one builder of test worlds: roads drawn with `MapBuilder`, scenarios, worlds as the runtime has them.

Roads run along +x from the origin (lane ``k`` between ``y = 3.5 k`` and ``3.5 (k + 1)``, lanelet id
``k + 1``), straight or turning left after a straight piece; a road can carry an exit lane, an on-ramp,
a sidewalk, an oncoming lane, a crossroads or a parking lot beside it. `scenario` adds obstacles and
the ego's planning problem and returns the project's CommonRoad model; `world` places the ego in it
and returns the environment model through the simulator and the closed loop's own code path.
The property-test strategies draw their scenarios with the same functions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import cast

import numpy as np

from scenario_library.commonroad.model import (
    PLACEHOLDER_DATE,
    Circle,
    Intersection,
    Interval,
    Lanelet,
    LaneletSet,
    Obstacle,
    ObstacleKind,
    PlanningProblem,
    Rectangle,
    Scenario,
    Shape,
    State,
    TrafficSign,
)
from scenario_library.library.authoring import LANE_WIDTH, MapBuilder, Pose, RoadPath
from scenario_library.network import RoadNetwork
from scenario_library.routing import Route, route_for_problem
from scenario_library.vehicle import BMW_320I, VehicleState, state_from_center
from scenario_library.world import World
from simulation.closed_loop import _world as runtime_world
from simulation.simulator import SimulationConfig, Simulator

__all__ = [
    "FAR_GOAL",
    "LANE_WIDTH",
    "Map",
    "ObstacleRow",
    "crossroads",
    "exit_lane_road",
    "lane_piece",
    "network_of",
    "obstacle",
    "on_ramp_road",
    "parking_lot",
    "rectangle_lanelet",
    "road",
    "scenario",
    "world",
]

FAR_GOAL = Interval(99999, 100000)
"""Goal time steps reachable only long after any test run ends (so a route exists, no run ends at goal)."""

ObstacleRow = tuple[int, str, str, float, float, float, float]
"""``(obstacle_id, kind, obstacle_type, x, y, heading, velocity)``; kind ``static`` or ``dynamic``."""


@dataclass(frozen=True, slots=True)
class Map:
    """The frozen road network of a test scenario: lanelets, traffic signs and intersections by id."""

    lanelets: dict[int, Lanelet]
    signs: dict[int, TrafficSign] = field(default_factory=dict)
    intersections: dict[int, Intersection] = field(default_factory=dict)

    def __or__(self, other: Map) -> Map:
        """Both maps in one (their ids must not overlap)."""
        clash = (set(self.lanelets) | set(self.signs)) & (set(other.lanelets) | set(other.signs))
        if clash:
            raise ValueError(f"maps share the ids {sorted(clash)}")
        return Map(
            {**self.lanelets, **other.lanelets},
            {**self.signs, **other.signs},
            {**self.intersections, **other.intersections},
        )


def _freeze(builder: MapBuilder) -> Map:
    lanelets, signs, intersections = builder.freeze()
    return Map(lanelets, signs, intersections)


def road(
    lanes: int = 2,
    length: float = 400.0,
    *,
    step: float = 10.0,
    speed: float | None = None,
    types: tuple[str, ...] = ("urban",),
    turn: tuple[float, float] | None = None,
    turn_step: float = 1.0,
    sidewalk: bool = False,
    oncoming: bool = False,
) -> Map:
    """``lanes`` (1-4) same-direction lanes along +x from ``x = 0``, lane ``k`` with id ``k + 1``.

    ``turn = (radius, degrees)`` ends the road in an arc of ``radius`` metres on the rightmost
    lane's centre line (``degrees > 0`` turns left) after ``length`` metres; the rightmost lane's
    centre line then starts at the origin. ``speed`` (m/s) is every lane's limit (a virtual sign);
    ``sidewalk`` adds lanelet 99 right of lane 1 (``y`` from -2.5 to 0); ``oncoming`` adds, left of the
    leftmost lane, a lane of the other direction with the next id.
    """
    if not 1 <= lanes <= 4:
        raise ValueError(f"lanes: a test road has 1 to 4 lanes, got {lanes}")
    builder = MapBuilder(first_id=1)
    start = Pose(0.0, 0.0, 0.0) if turn is None else Pose(0.0, -0.5 * LANE_WIDTH, 0.0)
    path = RoadPath(start).straight(length, step=step)
    if turn is not None:
        radius, degrees = turn
        reference = radius + 0.5 * LANE_WIDTH if degrees > 0 else radius - 0.5 * LANE_WIDTH
        path.turn(reference, degrees, step=turn_step * reference / radius)
    section = builder.section(path, range(lanes), types)
    ids = [section[k] for k in range(lanes)]
    if oncoming:
        other = builder.oncoming(path, lanes)
        builder.opposite(other, section[lanes - 1])
        ids.append(other)
    if speed is not None:
        builder.limit(ids, speed)
    if sidewalk:
        builder.lanelet(path.points(0.0), path.points(-2.5), ("sidewalk",), lanelet_id=99)
    return _freeze(builder)


def exit_lane_road(step: float | None = None) -> Map:
    """Two lanes for 100 m, then three for 60 m where a left exit lane (5) opens; 5 goes on as 6.

    Ids: 1, 2 (the first 100 m), 3, 4, 5 (the three lanes), 6 (the exit lane's continuation to
    x = 200). From the right lane two lane changes reach the exit lane: the paper's double change.
    Each lanelet has three points unless ``step`` says otherwise.
    """
    builder = MapBuilder(first_id=1)
    first = builder.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(100.0, step=step or 50.0), [0, 1])
    wide = builder.section(RoadPath(first.end).straight(60.0, step=step or 30.0), [0, 1, 2])
    builder.link(first, wide, {0: 0, 1: 1})
    on = builder.section(RoadPath(wide.end).straight(40.0, step=step or 20.0), [2])
    builder.link(wide, on, {2: 2})
    return _freeze(builder)


def on_ramp_road(length: float = 300.0, speed: float | None = None) -> Map:
    """A two-lane highway with an on-ramp that joins it as an acceleration lane from ``x = 100`` to 200.

    The carriageway's lanes are ids 1, 2 before the ramp joins, 5, 6 beside the acceleration lane
    (4, an ``accessRamp`` lanelet right of lane 5) and 7, 8 after it, each pair linked on; the ramp
    (3, ``accessRamp``) runs parallel right of lane 1 without being its neighbour and leads into 4.
    """
    if length <= 200.0:
        raise ValueError(f"length: the on-ramp needs more than 200 m of highway, got {length}")
    builder = MapBuilder(first_id=1)
    main = ("highway", "mainCarriageWay")
    ramp_types = ("highway", "accessRamp")
    origin = Pose(0.0, -LANE_WIDTH, 0.0)
    before = builder.section(RoadPath(origin).straight(100.0, step=10.0), [1, 2], main)
    ramp = builder.section(RoadPath(origin).straight(100.0, step=10.0), [0], ramp_types)
    merge = builder.section(
        RoadPath(before.end).straight(100.0, step=10.0), [0, 1, 2], main, lane_types={0: ramp_types}
    )
    after = builder.section(RoadPath(merge.end).straight(length - 200.0, step=10.0), [1, 2], main)
    builder.link(before, merge, {1: 1, 2: 2})
    builder.link(ramp, merge, {0: 0})
    builder.link(merge, after, {1: 1, 2: 2})
    if speed is not None:
        builder.limit(
            [*before.lanes.values(), *ramp.lanes.values(), *merge.lanes.values(), *after.lanes.values()],
            speed,
        )
    return _freeze(builder)


def crossroads(arm: float = 60.0, box: float = 2 * LANE_WIDTH) -> Map:
    """Four one-lane arms (incoming, through the box, outgoing) meeting at the origin's east.

    The west arm comes in along +x from ``x = -arm - box / 2``; each arm has an incoming lanelet, a
    lanelet straight across the box and an outgoing one; the intersection lists the straight ways.
    """
    builder = MapBuilder(first_id=1)
    incomings = []
    for quarter in range(4):
        heading = quarter * math.pi / 2
        start = Pose(0.0, 0.0, heading).ahead(-(arm + box / 2), -0.5 * LANE_WIDTH)
        incoming = builder.section(RoadPath(start).straight(arm, step=10.0), [0])
        inside = builder.section(
            RoadPath(incoming.end).straight(box, step=box), [0], ("urban", "intersection")
        )
        outgoing = builder.section(RoadPath(inside.end).straight(arm, step=10.0), [0])
        builder.link(incoming, inside, {0: 0})
        builder.link(inside, outgoing, {0: 0})
        incomings.append({"incoming": [incoming[0]], "straight": [inside[0]]})
    builder.intersection(incomings)
    return _freeze(builder)


def rectangle_lanelet(
    lanelet_id: int, x0: float, y0: float, x1: float, y1: float, types: tuple[str, ...] = ("parking",)
) -> Map:
    """One lanelet covering the rectangle ``[x0, x1] x [y0, y1]``, running along +x (a lot, a strip)."""
    builder = MapBuilder(first_id=lanelet_id)
    edge = RoadPath(Pose(x0, y0, 0.0)).straight(x1 - x0, step=x1 - x0)
    builder.lanelet(edge.points(y1 - y0), edge.points(0.0), types)
    return _freeze(builder)


def lane_piece(lanelet_id: int, x0: float, x1: float, lane: int = 0, points: int = 3) -> Lanelet:
    """One straight lanelet along +x from ``x0`` to ``x1`` in lane ``lane``, with ``points`` points."""
    builder = MapBuilder(first_id=lanelet_id)
    path = RoadPath(Pose(x0, lane * LANE_WIDTH, 0.0)).straight(x1 - x0, step=(x1 - x0) / (points - 1))
    builder.section(path, [0])
    return _freeze(builder).lanelets[lanelet_id]


def parking_lot(x0: float, y0: float, x1: float, y1: float, lanelet_id: int = 1) -> Map:
    """A parking lot: a ``parking`` lanelet over the rectangle, not linked to any road."""
    return rectangle_lanelet(lanelet_id, x0, y0, x1, y1, ("parking",))


def obstacle(
    obstacle_id: int,
    kind: str,
    obstacle_type: str,
    x: float,
    y: float,
    heading: float,
    velocity: float,
    shape: Shape | None = None,
    *,
    recorded: int | None = None,
    dt: float = 0.1,
) -> Obstacle:
    """An obstacle at time step 0: boxes 4.5 x 1.8 m, pedestrians circles of 0.4 m.

    ``recorded`` trajectory states follow at constant velocity along ``heading`` (every ``dt``
    seconds); a dynamic obstacle has one by default, as the schema asks, which the simulator's
    ``auto`` traffic drives by IDM; two or more make it replay the object as given.
    """
    if recorded is None:
        recorded = 0 if kind == "static" else 1
    if shape is None:
        shape = Circle(0.4) if obstacle_type == "pedestrian" else Rectangle(4.5, 1.8)
    if kind not in ("static", "dynamic"):
        raise ValueError(f"obstacle {obstacle_id}: kind must be static or dynamic, got {kind!r}")
    initial = State(0, position=np.array([x, y]), orientation=heading, velocity=velocity)
    direction = np.array([math.cos(heading), math.sin(heading)])
    trajectory = tuple(
        State(
            step,
            position=np.array([x, y]) + direction * velocity * dt * step,
            orientation=heading,
            velocity=velocity,
        )
        for step in range(1, recorded + 1)
    )
    return Obstacle(
        obstacle_id, cast(ObstacleKind, kind), obstacle_type, shape, initial, trajectory=trajectory
    )


def scenario(
    road_map: Map,
    obstacles: Sequence[ObstacleRow | Obstacle] = (),
    *,
    ego: tuple[float, float, float] | tuple[float, float, float, float] = (20.0, 1.75, 0.0),
    goal: State | None = None,
    benchmark_id: str = "ZAM_Test-1_1_T-1",
) -> Scenario:
    """The map with obstacles and a planning problem from ``ego = (x, y, velocity[, heading])``.

    Without ``goal`` the goal is every lanelet of the map, at `FAR_GOAL`. The problem takes the next
    free id, so the scenario is valid CommonRoad and reads back as written.
    """
    table: dict[int, Obstacle] = {}
    for row in obstacles:
        made = row if isinstance(row, Obstacle) else obstacle(*row)
        table[made.obstacle_id] = made
    if goal is None:
        goal = State(FAR_GOAL, position=LaneletSet(tuple(road_map.lanelets)))
    heading = ego[3] if len(ego) == 4 else 0.0
    start = State(
        0,
        position=np.array(ego[:2], dtype=float),
        orientation=heading,
        velocity=ego[2],
        yaw_rate=0.0,
        slip_angle=0.0,
    )
    used = [*road_map.lanelets, *road_map.signs, *table]
    for intersection in road_map.intersections.values():
        used += [intersection.intersection_id, *(i.incoming_id for i in intersection.incomings)]
    problem_id = max(used, default=0) + 1
    return Scenario(
        0.1,
        benchmark_id,
        lanelets=road_map.lanelets,
        traffic_signs=road_map.signs,
        intersections=road_map.intersections,
        obstacles=table,
        planning_problems={problem_id: PlanningProblem(problem_id, start, (goal,))},
        date=PLACEHOLDER_DATE,
    )


_NETWORKS: dict[int, tuple[Scenario, RoadNetwork]] = {}


def network_of(sc: Scenario) -> RoadNetwork:
    """One road network per scenario object, as a simulation run keeps it (plans are kept per network)."""
    known = _NETWORKS.get(id(sc))
    if known is None or known[0] is not sc:
        known = (sc, RoadNetwork.from_scenario(sc))
        _NETWORKS[id(sc)] = known
    return known[1]


def _route(sim: Simulator, network: RoadNetwork) -> Route | None:
    problem = sim.problem
    if problem is None:
        return None
    try:
        return route_for_problem(network, problem)
    except ValueError:
        return None


def world(
    sc: Scenario,
    ego: VehicleState | tuple[float, float, float, float] | None = None,
    *,
    route: Route | None = None,
    simulator: Simulator | None = None,
    config: SimulationConfig | None = None,
    network: RoadNetwork | None = None,
) -> World:
    """The environment model of the scenario's first step, built by the simulator and the closed loop.

    ``ego`` is a vehicle state or the box centre ``(x, y, heading, velocity)``; without it the
    planning problem's initial state places the ego. ``route`` defaults to the problem's route.
    A running ``simulator`` gives the world of its current step instead; ``network`` reuses the
    road network of a scenario with the same lanelets.
    """
    if simulator is not None:
        network = simulator.network
    elif network is None:
        network = network_of(sc)
    if simulator is None:
        state = state_from_center(*ego, BMW_320I) if isinstance(ego, tuple) else ego
        simulator = Simulator(sc, ego=state, network=network, config=config or SimulationConfig())
    return runtime_world(simulator, simulator.scenario, network, route or _route(simulator, network))
