"""What the corridor-driving behaviors share: corridor caching, relevant objects and cost terms.

A behavior builds its maneuver corridor from the map (`scenario_library.corridor`), keeps it while
the ego stays on the same lanelet and near where it was built, and refreshes only the objects each
tick; the cost arbitrators read ``v_hat`` and the lane changes still needed off the command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from arbitration import Behavior, Condition, Situation
from behaviors import parameters as p
from behaviors.errors import BehaviorError
from behaviors.path_objects import objects_on_path
from behaviors.situation import SituationSlot
from scenario_library.commands import CorridorCommand, ManeuverVariant, PredictedObject, corridor_command
from scenario_library.commonroad.model import Interval
from scenario_library.corridor import Corridor, CorridorError, follow_lane_corridor
from scenario_library.geometry import FloatArray
from scenario_library.routing import RoutingError
from scenario_library.world import World

__all__ = [
    "ENTERING_HORIZON",
    "ENTERING_MARGIN",
    "REBUILD_DISTANCE",
    "RELEVANT_OBJECTS",
    "STANDSTILL_GOAL_SPEED",
    "Built",
    "CorridorBehavior",
    "NoCorridorError",
    "Side",
    "holds",
    "lane_change_open_end",
    "lane_changes_after",
    "lane_follow_open_end",
    "objects_in",
    "occupied_limit",
    "situation_of",
    "stops_at_route_end",
]

Side = Literal["left", "right"]

RELEVANT_OBJECTS = 4
"""How many of the closest objects ahead a corridor command carries (the closest is the ACC target)."""

ENTERING_HORIZON = 3.0
"""Objects predicted to enter the ego's path within this (s) are ACC objects of a corridor command."""

ENTERING_MARGIN = 0.3
"""The ego's path for that: its width plus this (m) each side."""

REBUILD_DISTANCE = 20.0
"""A cached corridor is rebuilt once the ego has moved this far (m), or changed lanelet."""


@dataclass(frozen=True, slots=True)
class Built:
    """A corridor command as built, with its area prepared for point queries."""

    command: CorridorCommand
    area: BaseGeometry


def situation_of(world: World) -> Situation | None:
    """The situation computed for this tick (the extraction leaves it in the world's slot)."""
    return world.slot(SituationSlot).situation


def holds(condition: Condition, world: World) -> bool:
    """Whether ``condition`` holds on this tick's situation (False when there is none)."""
    found = situation_of(world)
    return found is not None and condition.evaluate(found)


def objects_in(
    world: World,
    area: BaseGeometry,
    *,
    role: Any = "leading",
    reference: np.ndarray | None = None,
    followers: bool = False,
) -> tuple[PredictedObject, ...]:
    """The objects a corridor command carries, with their predictions, ACC objects flagged.

    The closest objects ahead whose centre lies in ``area``; the closest of them is an ACC object, and
    so is every object predicted to enter the ego's path along ``reference`` within
    `ENTERING_HORIZON` (a car cutting in, a pedestrian stepping out), not only the closest inside.
    With ``followers`` (a lane-change variant) the objects in ``area`` behind the ego are kept too,
    as ``following``: the target lane's follower matters to the maneuver.
    """
    objects = world.objects
    if len(objects) == 0:
        return ()
    inside = objects.inside(area)
    closest, nearest = _closest(world, inside)
    acc = [k == 0 for k in range(len(closest))]
    if reference is not None and len(reference) >= 2:
        half_width = 0.5 * world.ego.width + ENTERING_MARGIN
        # In the corridor already: of those the closest is the one to follow.
        for meets in objects_on_path(world, reference, half_width, ENTERING_HORIZON, skip=inside):
            if len(closest) < 2 * RELEVANT_OBJECTS:
                closest.append(meets.index)
                acc.append(True)
    found = objects.predictions(closest, role=role, acc=acc) if closest else ()
    if not followers:
        return found
    return found + (objects.predictions(nearest, role="following") if nearest else ())


@dataclass(slots=True)
class _AheadSlot:
    """This module's per-tick slot of a world: each object's distance ahead of the ego along its
    heading, as plain floats (`_closest_reference`'s numbers), once every command of the tick."""

    ahead: list[float] | None = None


def _closest(world: World, inside: npt.NDArray[np.bool_]) -> tuple[list[int], list[int]]:
    """`_closest_reference` in plain floats: the few objects a command takes are sorted quicker so.

    Python's sort is stable; so is the reference's only without ties, so a tie of distances takes
    the reference's way.
    """
    slot = world.slot(_AheadSlot)
    ahead = slot.ahead
    if ahead is None:
        ahead = slot.ahead = _ahead(world).tolist()
    inside_list = inside.tolist()
    # Two tests, not one and its else: a NaN distance is neither ahead nor behind, as in the reference.
    front = [
        k for k, (there, along) in enumerate(zip(inside_list, ahead, strict=True)) if there and along > 0.0
    ]
    back = [
        k for k, (there, along) in enumerate(zip(inside_list, ahead, strict=True)) if there and along <= 0.0
    ]
    if len({ahead[k] for k in front}) < len(front) or len({ahead[k] for k in back}) < len(back):
        return _closest_reference(world, inside)
    front.sort(key=ahead.__getitem__)
    back.sort(key=lambda k: -ahead[k])
    return front[:RELEVANT_OBJECTS], back[:RELEVANT_OBJECTS]


def _ahead(world: World) -> FloatArray:
    """Each object's distance ahead of the ego along its heading (negative: behind)."""
    objects, ego = world.objects, world.ego
    ahead: FloatArray = (objects.x - ego.x) * math.cos(ego.heading) + (objects.y - ego.y) * math.sin(
        ego.heading
    )
    return ahead


def _closest_reference(world: World, inside: npt.NDArray[np.bool_]) -> tuple[list[int], list[int]]:
    """The closest objects whose centre is inside (``inside``) ahead of the ego, nearest first, and
    the closest behind it (distance ahead not positive), at most `RELEVANT_OBJECTS` of each."""
    ahead = _ahead(world)
    chosen = np.flatnonzero(inside & (ahead > 0.0))
    closest: list[int] = chosen[np.argsort(ahead[chosen])[:RELEVANT_OBJECTS]].tolist()
    behind = np.flatnonzero(inside & (ahead <= 0.0))
    nearest: list[int] = behind[np.argsort(-ahead[behind])[:RELEVANT_OBJECTS]].tolist()
    return closest, nearest


def lane_changes_after(
    world: World, reference: np.ndarray, lanelet_ids: tuple[int, ...], length: float
) -> int:
    """Lane changes the route still needs within ``length`` metres after driving a maneuver corridor.

    The corridor's reference line starts on one of ``lanelet_ids``: the lane the maneuver ends in. This
    is the paper's ``n_LCNeeded`` (at point E: 1 for FollowEgoLane's 74 m, 0 for ChangeLaneRight's 243 m).
    """
    route = world.route
    if route is None or not lanelet_ids:
        return 0
    best: tuple[float, int, float] | None = None
    for lid in lanelet_ids:
        if lid not in world.network:
            continue
        s, d = world.network.project(lid, reference[:1])
        score = abs(float(d[0]))
        if best is None or score < best[0]:
            best = (score, lid, float(s[0]))
    if best is None:
        return 0
    try:
        return route.lane_changes_due(best[1], best[2], length)
    except RoutingError:
        return p.LANE_CHANGES_ROUTE_LOST  # the maneuver ends off the route's corridor


STANDSTILL_GOAL_SPEED = 1.0
"""A goal whose velocity interval ends below this (m/s) asks the car to stop at the route's end."""


def stops_at_route_end(world: World) -> bool:
    """Whether the car must come to a stop at the end of its route.

    It must when the goal asks for (near) standstill or lies in a parking lot (the paper's route ends
    at one); a goal region passed at speed, as most benchmark goals are, leaves the end open.
    """
    slot = world.slot(_RouteEndSlot)
    if slot.stops is not None:
        return slot.stops
    problem = world.problem
    stop = problem is None
    if problem is not None:
        for goal in problem.goal_states:
            velocity = goal.velocity
            high = velocity.end if isinstance(velocity, Interval) else velocity
            if isinstance(high, int | float) and high < STANDSTILL_GOAL_SPEED:
                stop = True
        if not stop:
            from behaviors.planning.lot import parking_goal, parking_lot

            lot, spot = parking_lot(world), parking_goal(world)
            stop = lot is not None and spot is not None and bool(shapely.contains_xy(lot, spot.x, spot.y))
    slot.stops = stop
    return stop


@dataclass(slots=True)
class _RouteEndSlot:
    """This module's per-tick slot of a world: whether the route ends in a stop, once known."""

    stops: bool | None = None


class CorridorBehavior(Behavior):
    """A behavior whose command drives a maneuver corridor built from the map."""

    variant_name = "follow_lane"
    #: Velocity objective (m/s) where the map gives no speed limit.
    default_speed = p.URBAN_DEFAULT_SPEED

    def __init__(self, name: str, invocation: Condition, commitment: Condition | None = None) -> None:
        super().__init__(name, invocation=invocation, commitment=commitment)
        self._built: Built | None = None
        self._key: tuple[object, ...] | None = None
        self._where = (math.inf, math.inf)

    def corridor(self, world: World) -> Corridor:
        """The maneuver corridor for this tick: by default the route's lane from the ego on, up to the
        horizon, the route's end or the last point where a needed lane change is possible (Fig. 6);
        maneuvers that leave the lane say how theirs is laid."""
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        return follow_lane_corridor(
            world.network, where, world.route, horizon=p.CORRIDOR_HORIZON, default_speed=self.default_speed
        )

    def key(self, world: World) -> tuple[object, ...]:
        """What the cached corridor depends on besides the ego's position."""
        return (world.ego_lanelet, id(world.route))

    def open_end(self, world: World, corridor: Corridor) -> bool:
        """Whether the corridor's end is no stop (by default every end is one: the car never leaves it)."""
        return False

    def build(self, world: World) -> Built:
        """The corridor command, from the cache while it is still valid."""
        key = self.key(world)
        moved = math.hypot(world.ego.x - self._where[0], world.ego.y - self._where[1])
        if self._built is None or key != self._key or moved > REBUILD_DISTANCE:
            corridor = self.corridor(world)
            variant = ManeuverVariant(self.variant_name, target_lanelets=corridor.lanelet_ids)
            command = corridor_command(corridor, variant=variant, open_end=self.open_end(world, corridor))
            area = command.polygon()
            shapely.prepare(area)
            self._built = Built(command, area)
            self._key = key
            self._where = (world.ego.x, world.ego.y)
        return self._built

    def command(self, context: World) -> CorridorCommand:
        built = self.build(context)
        objects = objects_in(
            context,
            built.area,
            reference=built.command.reference,
            followers=built.command.variant.is_lane_change,
        )
        return built.command.derive(objects=objects, occupied_limit=occupied_limit(context))

    def lose_control(self, context: Any) -> None:
        self._built = None


@dataclass(slots=True)
class _OccupiedSlot:
    limit: float | None = None


def occupied_limit(world: World) -> float:
    """The speed limit that binds the ego where it is (m/s, inf where none is known): the lowest of
    the lanelets its shape overlaps that run along it (`RoadNetwork.binding_speed_limit`, as the
    speed-limit metric reads it), once per world."""
    slot = world.slot(_OccupiedSlot)
    if slot.limit is None:
        ego = world.ego
        slot.limit = world.network.binding_speed_limit(world.ego_lanelets(), ego.x, ego.y, ego.heading)
    return slot.limit


def lane_follow_open_end(world: World, corridor: Corridor) -> bool:
    """A lane-following corridor is open where it is cut by the horizon, or where it runs to the route's
    end without a lane change pending and the goal does not ask for a stop there."""
    if corridor.length >= p.CORRIDOR_HORIZON - 1.0:
        return True
    lanelet_id = world.ego_lanelet
    route = world.route
    if route is None or lanelet_id is None or lanelet_id not in route:
        return False
    return route.lane_changes_needed(lanelet_id) == 0 and not stops_at_route_end(world)


def lane_change_open_end(world: World, corridor: Corridor) -> bool:
    """A lane-change corridor's end is no stop where the lane and the route go on past it.

    Closed only where the target lane itself ends (no successor: an acceleration lane, a dead end)
    or where the route ends and the goal asks for a stop. Where the corridor ends at the next
    lane-change point the route goes on beside it: a stop there would be charged to ``v_hat`` and
    would halt the car in a live lane (the highway deadlock), so it is open.
    """
    if corridor.length >= p.CORRIDOR_HORIZON - 1.0:
        return True
    if not corridor.lanelet_ids:
        return False
    last = corridor.lanelet_ids[-1]
    if last not in world.network or not world.network.successors(last):
        return False
    route = world.route
    if route is None or last not in route:
        return True
    if route.lane_changes_needed(last) > 0 or last != route.end:
        return True
    return not stops_at_route_end(world)


class NoCorridorError(CorridorError, BehaviorError):
    """The behavior cannot lay its corridor here (e.g. the ego is off the map)."""
