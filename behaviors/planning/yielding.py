"""Yielding in a lot: a parking or garage-exit command stops short of where a road user will be
in its way.

The planner's path keeps clear of the static obstacles (`lot.static_obstacles`, the parked cars);
the other road users are left to this step, every tick. A walker crossing the aisle or a car
driving along it, predicted at constant velocity over the world's prediction horizon, sweeps an
area (one standing, its own); the ego waits before the first point of its path inside that area
(its front `YIELD_MARGIN` short of it), as a driver in a lot gives way to pedestrians. A conflict
the ego already overlaps is left to be cleared: stopping there would stand in the road user's way,
and a collision that is imminent is the emergency branch's.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from behaviors.planning.lot import STATIC_KIND
from scenario_library.commands import TrajectoryCommand
from scenario_library.world import World

__all__ = ["YIELD_MARGIN", "yield_to_road_users"]

YIELD_MARGIN = 1.0
"""Room (m) left between the ego's front and a moving road user's swept area, and around the
ego's sides."""


def yield_to_road_users(world: World, command: TrajectoryCommand) -> TrajectoryCommand:
    """``command``, ending `YIELD_MARGIN` before its first point a road user that is not static
    sweeps over the prediction horizon, if that lies ahead of the ego's front; else unchanged."""
    objects = world.objects
    ego = world.ego
    predicted = objects.predict()
    reach = 0.5 * np.hypot(objects.length, objects.width) + 0.5 * ego.width + YIELD_MARGIN
    low, high = command.positions.min(axis=0), command.positions.max(axis=0)
    # Only a road user whose swept box meets the path's box can sweep the path (most are on the road).
    near = (predicted.min(axis=1) - reach[:, None] <= high).all(axis=1) & (
        predicted.max(axis=1) + reach[:, None] >= low
    ).all(axis=1)
    moving = [k for k in np.flatnonzero(near).tolist() if objects.kinds[k] != STATIC_KIND]
    if not moving:
        return command
    path = shapely.LineString(command.positions)
    stations = command.stations
    here = path.project(shapely.Point(ego.x, ego.y))
    front = here + 0.5 * ego.length
    first = math.inf
    for k in moving:
        path_of = shapely.MultiPoint(predicted[k]).convex_hull  # a segment, or a point if standing
        swept = path_of.buffer(float(reach[k]))
        crossing = path.intersection(swept)
        if crossing.is_empty:
            continue
        entered = min(path.project(shapely.Point(xy)) for xy in shapely.get_coordinates(crossing))
        if entered > front:
            first = min(first, entered)
    stop = first - 0.5 * ego.length - YIELD_MARGIN
    if not math.isfinite(first) or stop >= float(stations[-1]):
        return command
    return _ending_at(command, max(stop, here))


def _ending_at(command: TrajectoryCommand, station: float) -> TrajectoryCommand:
    """``command`` cut at ``station`` along its path, coming to rest there (held where it starts
    if nothing of it is left)."""
    stations = command.stations
    headings = np.unwrap(command.headings)
    kept = stations < station - 1e-3
    end = [float(np.interp(station, stations, command.positions[:, i])) for i in (0, 1)]
    positions = np.vstack([command.positions[kept], [end]])
    turned = np.append(headings[kept], float(np.interp(station, stations, headings)))
    velocities = np.append(command.velocities[kept], 0.0)
    if len(positions) < 2:
        heading = float(turned[0])
        ahead = positions[0] + 1e-2 * np.array([math.cos(heading), math.sin(heading)])
        positions, turned, velocities = np.vstack([positions, [ahead]]), np.repeat(heading, 2), np.zeros(2)
    return TrajectoryCommand.of(
        positions, turned, velocities, command.variant, command.objects, command.max_deceleration
    )
