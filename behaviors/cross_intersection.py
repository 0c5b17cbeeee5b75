"""CrossIntersection (paper III-C/D): clear intersections, yielding where a sign, a light or the rule of
the right says so."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.maneuvers import (
    CorridorBehavior,
    holds,
    lane_follow_open_end,
    objects_in,
    situation_of,
)
from behaviors.situation import (
    DISTANCE_LEFT,
    INTERSECTION_AHEAD,
    INTERSECTION_CONFLICT,
    INTERSECTION_CONFLICT_RIGHT,
    INTERSECTION_DISTANCE,
    INTERSECTION_INSIDE,
    INTERSECTION_RED_LIGHT,
    INTERSECTION_RIGHT_BEFORE_LEFT,
    INTERSECTION_YIELD,
    ON_HIGHWAY,
    ON_ROUTE,
)
from scenario_library.commands import CorridorCommand, VirtualStop
from scenario_library.corridor import Corridor
from scenario_library.world import World

__all__ = [
    "STOP_MARGIN",
    "CrossIntersection",
]

STOP_MARGIN = 1.0
"""The virtual stop lies this far (m) before the intersection's first lanelet."""


class CrossIntersection(CorridorBehavior):
    """Invocable approaching an intersection (within ``D_INTERSECTION``) when the route's lane continues
    through it, and inside one; committed until the intersection is cleared. The corridor follows the
    route; a virtual stop holds it at the intersection's entry while the light there shows red or yellow
    (`behaviors.intersection_facts`), when the ego must yield by a sign and another vehicle is about
    to enter, and at an intersection without signs or lights when a vehicle from the ego's right is
    about to enter (right before left). It has clear priority over URBAN_DRIVING so no lane is
    changed inside."""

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
        if situation and holds(~INTERSECTION_INSIDE, context):
            distance = max(float(situation["intersection.distance"]) - STOP_MARGIN, 0.0)
            if holds(INTERSECTION_RED_LIGHT, context):
                stops = (VirtualStop(distance, "red light"),)
            elif holds(INTERSECTION_YIELD & INTERSECTION_CONFLICT, context):
                stops = (VirtualStop(distance, "yield at intersection"),)
            elif holds(INTERSECTION_RIGHT_BEFORE_LEFT & INTERSECTION_CONFLICT_RIGHT, context):
                stops = (VirtualStop(distance, "right before left"),)
        objects = objects_in(context, built.area, reference=built.command.reference)
        return built.command.derive(objects=objects, stops=stops)
