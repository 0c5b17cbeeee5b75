"""Hand-made roads and environment models for the collision and last-resort maneuver tests."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commonroad.model import (
    Interval,
    Lanelet,
    LaneletSet,
    Obstacle,
    PlanningProblem,
    Rectangle,
    Scenario,
    State,
)
from scenario_library.geometry import arc, offset
from scenario_library.lane_frame import LaneFrame
from scenario_library.network import RoadNetwork
from scenario_library.world import EgoState, Objects, World

LANE_WIDTH = 3.5

#: ``(object_id, obstacle_type, x, y, heading, velocity)``; boxes 4.5 x 1.8 (pedestrians 0.6 x 0.6).
Row = tuple[int, str, float, float, float, float]


def _lane(k: int, count: int, left: np.ndarray, right: np.ndarray, kind: str) -> Lanelet:
    return Lanelet(
        k + 1,
        left,
        right,
        adjacent_left=k + 2 if k < count - 1 else None,
        adjacent_left_same_direction=True if k < count - 1 else None,
        adjacent_right=k if k > 0 else None,
        adjacent_right_same_direction=True if k > 0 else None,
        lanelet_types=(kind,),
        speed_limit=50.0 / 3.6,
    )


@functools.cache
def straight_road(lanes: int = 2, length: float = 400.0, sidewalk: bool = False) -> Scenario:
    """``lanes`` parallel lanes along +x, lane ``k`` (id ``k + 1``) centred at ``1.75 + 3.5 k``.

    With ``sidewalk`` a sidewalk lanelet (id 99) runs right of lane 1, from y = -2.5 to 0.
    """
    xs = np.linspace(0.0, length, int(length / 10.0) + 1)
    lanelets = {
        k + 1: _lane(
            k,
            lanes,
            np.column_stack([xs, np.full_like(xs, LANE_WIDTH * (k + 1))]),
            np.column_stack([xs, np.full_like(xs, LANE_WIDTH * k)]),
            "urban",
        )
        for k in range(lanes)
    }
    if sidewalk:
        lanelets[99] = Lanelet(
            99,
            np.column_stack([xs, np.zeros_like(xs)]),
            np.column_stack([xs, np.full_like(xs, -2.5)]),
            lanelet_types=("sidewalk",),
        )
    return _scenario(lanelets)


@functools.cache
def curved_road(radius: float = 40.0) -> Scenario:
    """One lane turning left: 20 m straight along +x from the origin, then a quarter circle."""
    straight = np.column_stack([np.linspace(0.0, 20.0, 5), np.zeros(5)])
    bend = arc(straight[-1], 0.0, radius, math.pi / 2, step=1.0)
    centre = np.vstack([straight, bend[1:]])
    lanelet = Lanelet(
        1, offset(centre, 0.5 * LANE_WIDTH), offset(centre, -0.5 * LANE_WIDTH), lanelet_types=("urban",)
    )
    return _scenario({1: lanelet})


@functools.cache
def two_way_curve(radius: float = 40.0) -> Scenario:
    """`curved_road` with an oncoming lane (id 2) on its left, running the other way."""
    straight = np.column_stack([np.linspace(0.0, 20.0, 5), np.zeros(5)])
    centre = np.vstack([straight, arc(straight[-1], 0.0, radius, math.pi / 2, step=1.0)[1:]])
    back = offset(centre, LANE_WIDTH)[::-1]
    half = 0.5 * LANE_WIDTH
    ours = Lanelet(
        1,
        offset(centre, half),
        offset(centre, -half),
        adjacent_left=2,
        adjacent_left_same_direction=False,
        lanelet_types=("urban",),
    )
    theirs = Lanelet(
        2,
        offset(back, half),
        offset(back, -half),
        adjacent_left=1,
        adjacent_left_same_direction=False,
        lanelet_types=("urban",),
    )
    return _scenario({1: ours, 2: theirs})


def _scenario(lanelets: dict[int, Lanelet]) -> Scenario:
    goal = State(Interval(99999, 100000), position=LaneletSet(tuple(lanelets)))
    problem = PlanningProblem(
        1, State(0, position=np.array([10.0, 1.75]), orientation=0.0, velocity=0.0), (goal,)
    )
    return Scenario(0.1, "ZAM_Emergency-1_1_T-1", lanelets=lanelets, planning_problems={1: problem})


_NETWORKS: dict[int, tuple[Scenario, RoadNetwork]] = {}


def network_of(scenario: Scenario) -> RoadNetwork:
    """The scenario's road network, built once per scenario object."""
    known = _NETWORKS.get(id(scenario))
    if known is None or known[0] is not scenario:
        known = (scenario, RoadNetwork.from_scenario(scenario))
        _NETWORKS[id(scenario)] = known
    return known[1]


def _size(obstacle_type: str) -> tuple[float, float]:
    return (0.6, 0.6) if obstacle_type == "pedestrian" else (4.5, 1.8)


def objects(rows: Sequence[Row]) -> Objects:
    """Objects from rows; kind ``static`` when standing, ``agent`` when moving."""
    if not rows:
        return Objects.empty()
    sizes = [_size(r[1]) for r in rows]
    return Objects(
        ids=np.array([r[0] for r in rows], dtype=np.int64),
        kinds=tuple("static" if r[5] == 0 else "agent" for r in rows),
        obstacle_types=tuple(r[1] for r in rows),
        x=np.array([r[2] for r in rows], dtype=float),
        y=np.array([r[3] for r in rows], dtype=float),
        heading=np.array([r[4] for r in rows], dtype=float),
        velocity=np.array([r[5] for r in rows], dtype=float),
        length=np.array([s[0] for s in sizes]),
        width=np.array([s[1] for s in sizes]),
    )


_FRAMES: dict[int, tuple[Scenario, LaneFrame]] = {}


def frame_of(scenario: Scenario) -> LaneFrame:
    """The scenario's lanes on one station axis, as the simulator lays them out, built once."""
    known = _FRAMES.get(id(scenario))
    if known is None or known[0] is not scenario:
        known = (scenario, LaneFrame(scenario.lanelets))
        _FRAMES[id(scenario)] = known
    return known[1]


def world(
    scenario: Scenario,
    ego: tuple[float, float, float, float],
    rows: Sequence[Row] = (),
    *,
    framed: bool = False,
) -> World:
    """The environment model with the ego at ``(x, y, heading, velocity)`` and the given objects.

    ``framed`` adds the lane frame with the objects placed on it, as the simulator's worlds have.
    """
    network = network_of(scenario)
    x, y, heading, velocity = ego
    placed = objects(rows)
    lanes = frame_of(scenario) if framed else None
    return World(
        scenario=scenario,
        network=network,
        route=None,
        problem=None,
        time=0.0,
        step=0,
        dt=0.1,
        ego=EgoState(x, y, heading, velocity),
        objects=placed,
        lane_position=network.locate(x, y, heading),
        lanes=lanes,
        object_lanes=None if lanes is None else lanes.locate(placed.x, placed.y),
    )


def road_area(scenario: Scenario, exclude: Sequence[str] = ("sidewalk",)) -> BaseGeometry:
    """The union of the scenario's lanelets a car may drive on."""
    network = network_of(scenario)
    polygons = [network.polygon(lid) for lid in network.ids if not set(network.types(lid)) & set(exclude)]
    return shapely.union_all(polygons)


def obstacle_scenario(
    rows: Sequence[Row],
    *,
    lanes: int = 2,
    ego: tuple[float, float, float] = (10.0, 1.75, 15.0),
) -> Scenario:
    """A straight road with standing obstacles and an ego start state, for closed-loop runs."""
    base = straight_road(lanes)
    table = {
        oid: Obstacle(
            oid,
            "static",
            kind,
            Rectangle(*_size(kind)),
            State(0, position=np.array([x, y]), orientation=heading, velocity=0.0),
        )
        for oid, kind, x, y, heading, _ in rows
    }
    goal = State(Interval(99999, 100000), position=LaneletSet(tuple(base.lanelets)))
    start = State(0, position=np.array(ego[:2]), orientation=0.0, velocity=ego[2])
    return Scenario(
        0.1,
        "ZAM_Emergency-1_1_T-1",
        lanelets=base.lanelets,
        obstacles=table,
        planning_problems={1: PlanningProblem(1, start, (goal,))},
    )
