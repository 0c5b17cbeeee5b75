"""Hand-made roads and environment models for the collision and last-resort maneuver tests."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commonroad.model import (
    Rectangle,
    Scenario,
)
from scenario_library.lane_frame import LaneFrame
from scenario_library.world import Objects, World
from tests import worlds

LANE_WIDTH = 3.5

#: ``(object_id, obstacle_type, x, y, heading, velocity)``; boxes 4.5 x 1.8 (pedestrians 0.6 x 0.6).
Row = tuple[int, str, float, float, float, float]


@functools.cache
def straight_road(lanes: int = 2, length: float = 400.0, sidewalk: bool = False) -> Scenario:
    """``lanes`` parallel lanes along +x, lane ``k`` (id ``k + 1``) centred at ``1.75 + 3.5 k``.

    With ``sidewalk`` a sidewalk lanelet (id 99) runs right of lane 1, from y = -2.5 to 0.
    """
    return _scenario(worlds.road(lanes, length, step=10.0, speed=50.0 / 3.6, sidewalk=sidewalk))


@functools.cache
def curved_road(radius: float = 40.0) -> Scenario:
    """One lane turning left: 20 m straight along +x from the origin, then a quarter circle."""
    return _scenario(worlds.road(1, 20.0, step=5.0, turn=(radius, 90.0)))


@functools.cache
def two_way_curve(radius: float = 40.0) -> Scenario:
    """`curved_road` with an oncoming lane (id 2) on its left, running the other way."""
    return _scenario(worlds.road(1, 20.0, step=5.0, turn=(radius, 90.0), oncoming=True))


def _scenario(
    road: worlds.Map, rows: Sequence[Row] = (), ego: tuple[float, float, float] = (10.0, 1.75, 0.0)
) -> Scenario:
    obstacles = [
        worlds.obstacle(
            oid,
            "static" if v == 0 else "dynamic",
            kind,
            x,
            y,
            heading,
            v,
            Rectangle(*_size(kind)),
            recorded=0 if v == 0 else 2,
        )
        for oid, kind, x, y, heading, v in rows
    ]
    return worlds.scenario(road, obstacles, ego=ego, benchmark_id="ZAM_Emergency-1_1_T-1")


def _map_of(scenario: Scenario) -> worlds.Map:
    return worlds.Map(dict(scenario.lanelets), dict(scenario.traffic_signs), dict(scenario.intersections))


network_of = worlds.network_of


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
        frame = worlds.world(scenario).lanes
        assert frame is not None
        known = (scenario, frame)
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

    The world is the closed loop's of the first step: standing objects are static obstacles, moving
    ones replay a constant-velocity recording. Without ``framed`` it has no lane frame, so the
    map-based paths of the prediction run.
    """
    placed = _scenario(_map_of(scenario), rows)
    w = worlds.world(placed, ego, network=network_of(scenario))
    return w if framed else dataclasses.replace(w, lanes=None, object_lanes=None)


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
    return _scenario(_map_of(straight_road(lanes)), [(*r[:5], 0.0) for r in rows], ego=ego)
