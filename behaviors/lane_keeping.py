"""A minimal arbitration graph for runs and benchmarks: follow the lane, else stop safely.

``FollowLane`` is invocable while the ego is on its route and drives a corridor along it in ACC
behind the closest object ahead; ``SafeStop`` (always invocable, the fallback) brakes to a standstill
in the current lane, or straight ahead off the road. The paper's full behaviors live in
``behaviors``; this graph exists so that the simulator can be run and measured on its own.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from arbitration import Behavior, Domain, PriorityArbitrator, Situation, boolean, real
from scenario_library.commands import (
    CorridorCommand,
    DrivingCommand,
    ManeuverVariant,
    PredictedObject,
    TrajectoryCommand,
    corridor_command,
)
from scenario_library.corridor import CorridorError, follow_lane_corridor
from scenario_library.world import World

__all__ = [
    "DOMAIN",
    "EGO_VELOCITY",
    "ON_LANE",
    "ON_ROUTE",
    "FollowLane",
    "SafeStop",
    "lane_keeping_graph",
    "situation",
]

EGO_VELOCITY = real("ego.velocity", unit="m/s", low=-20.0, high=60.0)
ON_ROUTE = boolean("route.on_route", description="the ego's lanelet belongs to the route")
ON_LANE = boolean("ego.on_lane", description="the ego's centre lies in some lanelet")
DOMAIN = Domain([EGO_VELOCITY, ON_ROUTE, ON_LANE])
"""The situations the graph is built for; each tick is checked against it."""

_REBUILD_DISTANCE = 60.0
"""A cached corridor is rebuilt once the ego has moved this far (or changed lanelet)."""


def situation(world: World) -> Situation:
    """The situation variables the lane-keeping graph reads."""
    return Situation(
        {
            "ego.velocity": world.ego.velocity,
            "route.on_route": world.on_route,
            "ego.on_lane": world.ego_lanelet is not None,
        }
    )


def _acc_leader(world: World, area: BaseGeometry) -> tuple[PredictedObject, ...]:
    """The closest object ahead inside the corridor, flagged for ACC."""
    objects = world.objects
    if len(objects) == 0:
        return ()
    inside = objects.inside(area)
    dx = objects.x - world.ego.x
    dy = objects.y - world.ego.y
    ahead = dx * math.cos(world.ego.heading) + dy * math.sin(world.ego.heading)
    candidates = np.nonzero(inside & (ahead > 0))[0]
    if len(candidates) == 0:
        return ()
    nearest = int(candidates[np.argmin(ahead[candidates])])
    return (objects.predicted(nearest, role="leading", acc=True),)


class _CorridorCache:
    """Keeps the last corridor while the ego stays on the same lanelet and near where it was built."""

    def __init__(self) -> None:
        self._key: tuple[int, ...] | None = None
        self._where: tuple[float, float] = (math.inf, math.inf)
        self._command: CorridorCommand | None = None
        self.area: BaseGeometry | None = None

    def get(self, world: World) -> tuple[CorridorCommand, BaseGeometry]:
        where = world.lane_position
        if where is None:
            raise CorridorError("the ego is not on any lanelet")
        key = (where.lanelet_id, id(world.route))
        moved = math.hypot(world.ego.x - self._where[0], world.ego.y - self._where[1])
        if self._command is None or key != self._key or moved > _REBUILD_DISTANCE:
            corridor = follow_lane_corridor(world.network, where, world.route)
            variant = ManeuverVariant("follow_lane", target_lanelets=corridor.lanelet_ids)
            self._command = corridor_command(corridor, variant=variant)
            self.area = self._command.polygon()
            shapely.prepare(self.area)
            self._key = key
            self._where = (world.ego.x, world.ego.y)
        assert self.area is not None
        return self._command, self.area


class FollowLane(Behavior):
    """Follow the route's lane in ACC; the corridor ends where the route requires a lane change."""

    def __init__(self) -> None:
        super().__init__("FollowLane", invocation=ON_ROUTE, commitment=ON_ROUTE)
        self._cache = _CorridorCache()

    def command(self, context: World) -> DrivingCommand:
        base, area = self._cache.get(context)
        return base.derive(objects=_acc_leader(context, area))


class SafeStop(Behavior):
    """Brake to a standstill: in the current lane if there is one, else straight ahead."""

    def __init__(self) -> None:
        super().__init__("SafeStop", invocation=True)

    def command(self, context: World) -> DrivingCommand:
        ego = context.ego
        distance = max(ego.velocity**2 / (2.0 * 3.0), 0.0) + 2.0
        where = context.lane_position
        if where is not None and where.inside and ego.velocity >= 0:
            try:
                corridor = follow_lane_corridor(context.network, where, None, horizon=distance + 1.0)
                base = corridor_command(corridor)
                return CorridorCommand.of(
                    base.left_bound,
                    base.right_bound,
                    base.reference,
                    np.zeros(len(base.reference)),
                    variant=ManeuverVariant("stop"),
                    lanelet_ids=base.lanelet_ids,
                )
            except (CorridorError, ValueError):
                pass
        direction = 1.0 if ego.velocity >= 0 else -1.0
        s = np.linspace(0.0, distance, 6)
        c, sn = math.cos(ego.heading), math.sin(ego.heading)
        positions = np.column_stack([ego.x + direction * c * s, ego.y + direction * sn * s])
        return TrajectoryCommand.of(
            positions,
            np.full(len(s), ego.heading),
            np.zeros(len(s)),
            variant=ManeuverVariant("stop"),
            max_deceleration=3.0,
        )


def lane_keeping_graph() -> PriorityArbitrator:
    """A fresh ``LANE_KEEPING`` root: ``FollowLane`` before the ``SafeStop`` fallback."""
    root = PriorityArbitrator("LANE_KEEPING", domain=DOMAIN)
    root.add(FollowLane())
    root.add(SafeStop(), fallback=True)
    return root
