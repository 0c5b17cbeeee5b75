"""CrossIntersection (paper III-C/D): clear intersections, yielding where a sign, a light or the rule of
the right says so, and to pedestrians crossing its way."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.maneuvers import (
    CorridorBehavior,
    holds,
    lane_follow_open_end,
    objects_in,
    occupied_limit,
    situation_of,
)
from behaviors.situation import (
    DISTANCE_LEFT,
    INTERSECTION_AHEAD,
    INTERSECTION_CONFLICT,
    INTERSECTION_CONFLICT_RIGHT,
    INTERSECTION_DISTANCE,
    INTERSECTION_INSIDE,
    INTERSECTION_PEDESTRIAN,
    INTERSECTION_RED_LIGHT,
    INTERSECTION_RIGHT_BEFORE_LEFT,
    INTERSECTION_YIELD,
    ON_HIGHWAY,
    ON_ROUTE,
)
from scenario_library.commands import CorridorCommand, VirtualStop
from scenario_library.corridor import Corridor
from scenario_library.geometry import project
from scenario_library.world import World

__all__ = [
    "STOP_MARGIN",
    "CrossIntersection",
]

STOP_MARGIN = 1.0
"""The virtual stop lies this far (m) before the intersection's first lanelet."""


_OUTSIDE = ~INTERSECTION_INSIDE
_YIELD_TO_CONFLICT = INTERSECTION_YIELD & INTERSECTION_CONFLICT
_CONFLICT_FROM_THE_RIGHT = INTERSECTION_RIGHT_BEFORE_LEFT & INTERSECTION_CONFLICT_RIGHT
"""The stop conditions `CrossIntersection.command` reads, built once (not per tick)."""


class CrossIntersection(CorridorBehavior):
    """Invocable approaching an intersection (within ``D_INTERSECTION``) when the route's lane continues
    through it, and inside one; committed until the intersection is cleared. The corridor follows the
    route; a virtual stop holds it at the intersection's entry while the light there shows red or yellow
    (`behaviors.intersection_facts`), when the ego must yield by a sign and another vehicle is about
    to enter, at an intersection without signs or lights when a vehicle from the ego's right is
    about to enter (right before left), and whatever the light or sign while a pedestrian is on the
    ego's way across or about to walk onto it (``intersection.pedestrian``). Inside, the ACC objects
    of the corridor stop it for a pedestrian stepping into its path. It has clear priority over
    URBAN_DRIVING so no lane is changed inside."""

    def __init__(self, name: str = "CrossIntersection") -> None:
        approaching = (
            INTERSECTION_AHEAD
            & (INTERSECTION_DISTANCE < p.D_INTERSECTION)
            & (DISTANCE_LEFT > INTERSECTION_DISTANCE + 20.0)
        )
        super().__init__(
            name,
            invocation=ON_ROUTE & ~ON_HIGHWAY & (INTERSECTION_INSIDE | approaching),
            commitment=ON_ROUTE & INTERSECTION_INSIDE,
        )

    def open_end(self, world: World, corridor: Corridor) -> bool:
        return lane_follow_open_end(world, corridor)

    def command(self, context: World) -> CorridorCommand:
        built = self.build(context)
        stops: tuple[VirtualStop, ...] = ()
        situation = situation_of(context)
        if situation and holds(_OUTSIDE, context):
            # The stop's station counts along the reference line, which starts where the corridor was
            # built (up to `REBUILD_DISTANCE` behind); the distance counts from the ego.
            ego = context.ego
            here = project(built.command.reference, [[ego.x, ego.y]], stations=built.command.stations)
            distance = float(here.s[0]) + max(float(situation["intersection.distance"]) - STOP_MARGIN, 0.0)
            if holds(INTERSECTION_RED_LIGHT, context):
                stops = (VirtualStop(distance, "red light"),)
            elif holds(INTERSECTION_PEDESTRIAN, context):
                stops = (VirtualStop(distance, "pedestrian crossing"),)
            elif holds(_YIELD_TO_CONFLICT, context):
                stops = (VirtualStop(distance, "yield at intersection"),)
            elif holds(_CONFLICT_FROM_THE_RIGHT, context):
                stops = (VirtualStop(distance, "right before left"),)
        objects = objects_in(context, built.area, reference=built.command.reference)
        return built.command.derive(objects=objects, stops=stops, occupied_limit=occupied_limit(context))
