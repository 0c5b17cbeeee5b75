"""The driving situation: every variable the behaviors' conditions read, the domain, and extraction.

The conditions of all behaviors are expressions over these variables, so the same objects run in the
simulator and are proven by :mod:`verification` under :data:`DOMAIN`. :func:`situation` computes one
tick's :class:`~arbitration.Situation` from the environment model (a
:class:`~scenario_library.world.World`), once per tick.

The extraction reports, it never hides: no value is clamped into its bounds and no NaN or infinity is
replaced, so an out-of-domain value reaches the domain monitor of the tick (``Decision.domain_violations``)
and :data:`DOMAIN_VIOLATED`, which the graphs react to (see :mod:`behaviors.graphs`). "Nothing there" is
explicit: ``lead.present``, ``<side>.ahead_present``/``behind_present``, ``intersection.ahead``,
``parking.goal_exists`` and ``collision.predicted`` say whether the object exists, and
``lead.closing``/``<side>.ahead_closing``/``behind_closing`` whether its TTC is finite. A distance,
speed or TTC is meaningful only when its flag holds; otherwise it carries a fixed placeholder inside
its bounds (``ABSENT_GAP``, ``ABSENT_TTC``, ``ABSENT_VELOCITY``) that conditions must not read
unguarded. The domain relates nothing to a placeholder, so proofs hold whatever its value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from arbitration import Condition, Domain, Situation, Variable, boolean, integer, real
from arbitration.conditions import BooleanVariable, NumericVariable, Value
from behaviors import parameters as p
from behaviors.intersection_facts import red_light
from behaviors.merge_gaps import merge_facts
from behaviors.prediction.collision import CollisionAssessment, collision_outlook, latest_assessment
from scenario_library.corridor import lane_sequence
from scenario_library.routing import RoutingError
from scenario_library.world import DEFAULT_PREDICTION_STEP, Lead, World

Side = Literal["left", "right"]
SIDES: tuple[Side, Side] = ("left", "right")

# --- the vocabulary ----------------------------------------------------------------------------------

ABSENT_GAP = p.GAP_CAP
"""Placeholder (m) of a gap or distance whose object is not there (meaningful only when present)."""
ABSENT_TTC = p.TTC_CAP
"""Placeholder (s) of a TTC that is not finite: nothing there, or not closing in."""
ABSENT_VELOCITY = 0.0
"""Placeholder (m/s) of the speed of an object that is not there."""

EGO_VELOCITY = real("ego.velocity", unit="m/s", low=-10.0, high=60.0, description="signed ego speed")
EGO_ON_ROAD = boolean("ego.on_road", description="the ego's centre lies in a drivable lanelet")
EGO_BETWEEN_LANES = boolean(
    "ego.between_lanes", description="the ego's full shape is not within one lane (it straddles a boundary)"
)
EGO_IN_PARKING_AREA = boolean("ego.in_parking_area", description="the ego's centre lies in a parking area")

ON_ROUTE = boolean("route.on_route", description="the ego's lanelet belongs to the route's corridor")
ON_HIGHWAY = boolean("route.on_highway", description="the ego's lanelet is a highway lanelet")
ON_RAMP = boolean("route.on_ramp", description="the ego is on an on-ramp or acceleration lane that ends")
EXIT_AHEAD = boolean(
    "route.exit_ahead", description=f"the route leaves the highway on the right within {p.D_EXIT:g} m"
)
LANE_CHANGES_NEEDED = integer(
    "route.lane_changes_needed", low=0, high=20, description="lane changes still needed to reach the goal"
)
DISTANCE_LEFT = real(
    "route.distance_left", unit="m", low=0.0, high=1e5, description="distance in which they are possible"
)
DISTANCE_TO_END = real("route.distance_to_end", unit="m", low=0.0, high=1e5, description="to the route's end")

LEAD_PRESENT = boolean(
    "lead.present", description="an object is ahead in the ego's lane (the other lead.* need it)"
)
LEAD_DISTANCE = real(
    "lead.distance",
    unit="m",
    low=p.GAP_LOW,
    high=p.GAP_HIGH,
    description="bumper gap to the closest object ahead (negative: overlapping)",
)
LEAD_VELOCITY = real("lead.velocity", unit="m/s", low=-10.0, high=60.0, description="its speed")
LEAD_CLOSING = boolean("lead.closing", description="the ego closes in on it (lead.ttc needs it)")
LEAD_TTC = real("lead.ttc", unit="s", low=0.0, description="time to collision with it")


@dataclass(frozen=True, slots=True)
class SideLane:
    """The variables describing the adjacent lane on one side and the gap in it.

    ``gap_*`` and ``velocity_*`` are meaningful only when ``*_present`` holds, ``ttc_*`` only when
    ``*_closing`` holds.
    """

    available: BooleanVariable
    ahead_present: BooleanVariable
    behind_present: BooleanVariable
    gap_ahead: NumericVariable
    gap_behind: NumericVariable
    ahead_closing: BooleanVariable
    behind_closing: BooleanVariable
    ttc_ahead: NumericVariable
    ttc_behind: NumericVariable
    velocity_ahead: NumericVariable
    velocity_behind: NumericVariable
    helps_route: BooleanVariable
    signalled: NumericVariable

    def variables(self) -> tuple[Variable, ...]:
        return (
            self.available,
            self.ahead_present,
            self.behind_present,
            self.gap_ahead,
            self.gap_behind,
            self.ahead_closing,
            self.behind_closing,
            self.ttc_ahead,
            self.ttc_behind,
            self.velocity_ahead,
            self.velocity_behind,
            self.helps_route,
            self.signalled,
        )

    def assumptions(self) -> tuple[Condition, ...]:
        """What holds by construction: a closing object is present, a present one is in an existing lane."""
        return (
            self.helps_route.implies(self.available),
            self.ahead_present.implies(self.available),
            self.behind_present.implies(self.available),
            self.ahead_closing.implies(self.ahead_present),
            self.behind_closing.implies(self.behind_present),
        )


def _side(side: Side) -> SideLane:
    def gap(where: str, whom: str) -> NumericVariable:
        return real(
            f"{side}.gap_{where}",
            unit="m",
            low=p.GAP_LOW,
            high=p.GAP_HIGH,
            description=f"bumper gap to its {whom} (negative: alongside)",
        )

    return SideLane(
        available=boolean(f"{side}.available", description=f"a same-direction drivable lane on the {side}"),
        ahead_present=boolean(f"{side}.ahead_present", description="it has a leader (gap, speed need it)"),
        behind_present=boolean(
            f"{side}.behind_present", description="it has a follower (gap, speed need it)"
        ),
        gap_ahead=gap("ahead", "leader"),
        gap_behind=gap("behind", "follower"),
        ahead_closing=boolean(f"{side}.ahead_closing", description="the ego closes in on its leader"),
        behind_closing=boolean(f"{side}.behind_closing", description="its follower closes in on the ego"),
        ttc_ahead=real(f"{side}.ttc_ahead", unit="s", low=0.0, description="TTC with its leader"),
        ttc_behind=real(f"{side}.ttc_behind", unit="s", low=0.0, description="TTC with its follower"),
        velocity_ahead=real(
            f"{side}.velocity_ahead", unit="m/s", low=0.0, high=60.0, description="its leader's speed"
        ),
        velocity_behind=real(
            f"{side}.velocity_behind", unit="m/s", low=0.0, high=60.0, description="its follower's speed"
        ),
        helps_route=boolean(f"{side}.helps_route", description="changing there reduces lane changes needed"),
        signalled=real(
            f"{side}.signalled",
            unit="s",
            low=0.0,
            high=1e5,
            description=f"how long the ego's turn signal has flashed to the {side} (0: not)",
        ),
    )


LEFT, RIGHT = _side("left"), _side("right")
LANES: Mapping[Side, SideLane] = {"left": LEFT, "right": RIGHT}

INTERSECTION_AHEAD = boolean(
    "intersection.ahead", description="an intersection lies ahead in the ego's lane (distance needs it)"
)
INTERSECTION_DISTANCE = real(
    "intersection.distance", unit="m", low=0.0, high=p.GAP_HIGH, description="to the next intersection ahead"
)
INTERSECTION_INSIDE = boolean("intersection.inside", description="the ego is inside an intersection")
INTERSECTION_YIELD = boolean(
    "intersection.must_yield", description="the ego's incoming has a yield or stop sign"
)
INTERSECTION_CONFLICT = boolean(
    "intersection.conflict", description="another vehicle is about to enter the next intersection"
)
INTERSECTION_RIGHT_BEFORE_LEFT = boolean(
    "intersection.right_before_left",
    description="no priority, yield or stop sign and no light at the next intersection: the right goes first",
)
INTERSECTION_CONFLICT_RIGHT = boolean(
    "intersection.conflict_right",
    description="a vehicle crossing from the ego's right is about to enter the next intersection",
)
INTERSECTION_PEDESTRIAN = boolean(
    "intersection.pedestrian",
    description=(
        f"a pedestrian is on the ego's way through the next intersection or walks onto it within "
        f"{p.PEDESTRIAN_HORIZON:g} s"
    ),
)
# --- traffic lights (behaviors.intersection_facts) ---
INTERSECTION_RED_LIGHT = boolean(
    "intersection.red_light", description="the light before the next intersection shows red or yellow"
)

PARKING_GOAL = boolean(
    "parking.goal_exists", description="the goal has a parking spot (parking.distance needs it)"
)
PARKING_DISTANCE = real(
    "parking.distance", unit="m", low=0.0, high=1e5, description="to the goal's parking spot"
)
PARKING_FREE_SPACE = boolean(
    "parking.free_space", description=f"no dynamic object within {p.R_MIN_FREESPACE:g} m"
)
PARKING_REACHED = boolean("parking.reached", description=f"parking pose reached within {p.R_MIN_PARKING:g} m")

COLLISION_PREDICTED = boolean(
    "collision.predicted", description="a contact is predicted within the horizon (collision.ttc needs it)"
)
COLLISION_IMMINENT = boolean(
    "collision.imminent", description="a collision is predicted that comfortable braking cannot avoid"
)
COLLISION_EVADABLE = boolean(
    "collision.evadable", description="a lateral evasive maneuver avoids the predicted collision"
)
COLLISION_TTC = real("collision.ttc", unit="s", low=0.0, description="time to the first predicted collision")

MERGE_GAP_EXISTS = boolean(
    "merge.gap_exists", description="a gap long enough to merge into exists in the lane the route needs"
)
MERGE_ALIGNED = boolean("merge.aligned", description="the ego is level with that gap")

DOMAIN_VIOLATED = boolean(
    "domain.violated",
    description="the other values break an assumption of the domain (the monitor's verdict)",
)

VARIABLES: tuple[Variable, ...] = (
    EGO_VELOCITY,
    EGO_ON_ROAD,
    EGO_BETWEEN_LANES,
    EGO_IN_PARKING_AREA,
    ON_ROUTE,
    ON_HIGHWAY,
    ON_RAMP,
    EXIT_AHEAD,
    LANE_CHANGES_NEEDED,
    DISTANCE_LEFT,
    DISTANCE_TO_END,
    LEAD_PRESENT,
    LEAD_DISTANCE,
    LEAD_VELOCITY,
    LEAD_CLOSING,
    LEAD_TTC,
    *LEFT.variables(),
    *RIGHT.variables(),
    INTERSECTION_AHEAD,
    INTERSECTION_DISTANCE,
    INTERSECTION_INSIDE,
    INTERSECTION_YIELD,
    INTERSECTION_CONFLICT,
    INTERSECTION_RIGHT_BEFORE_LEFT,
    INTERSECTION_CONFLICT_RIGHT,
    INTERSECTION_PEDESTRIAN,
    PARKING_GOAL,
    INTERSECTION_RED_LIGHT,
    PARKING_DISTANCE,
    PARKING_FREE_SPACE,
    PARKING_REACHED,
    COLLISION_PREDICTED,
    COLLISION_IMMINENT,
    COLLISION_EVADABLE,
    COLLISION_TTC,
    MERGE_GAP_EXISTS,
    MERGE_ALIGNED,
    DOMAIN_VIOLATED,
)

DOMAIN = Domain(
    VARIABLES,
    assumptions=(
        ON_ROUTE.implies(EGO_ON_ROAD),
        ON_HIGHWAY.implies(EGO_ON_ROAD),
        ON_RAMP.implies(EGO_ON_ROAD),
        EGO_IN_PARKING_AREA.implies(~EGO_ON_ROAD),
        LEAD_CLOSING.implies(LEAD_PRESENT),
        COLLISION_IMMINENT.implies(COLLISION_PREDICTED),
        COLLISION_EVADABLE.implies(COLLISION_IMMINENT),
        MERGE_ALIGNED.implies(MERGE_GAP_EXISTS),
        *(assumption for lane in LANES.values() for assumption in lane.assumptions()),
    ),
)
"""The operational design domain: bounds of every variable plus the assumptions relating them.

``domain.violated`` is related to nothing: the proofs cover both of its values, and the extraction
sets it from the other values' check against this domain.
"""


# --- extraction --------------------------------------------------------------------------------------

_DRIVING_TYPES_HIGHWAY = frozenset({"highway", "interstate", "mainCarriageWay"})
_RAMP_TYPES = frozenset({"accessRamp"})
_EXIT_TYPES = frozenset({"exitRamp"})
_YIELD_SIGNS = frozenset({"205", "206", "R1-1", "R1-2", "yield", "stop"})
_PRIORITY_SIGNS = frozenset({"301", "306", "priority"})
"""Right of way at the next intersection (301) and priority road (306): with a yield sign they regulate
an intersection; where none of them stands and no light does, the vehicle from the right goes first."""


@dataclass(frozen=True, slots=True)
class _Intersections:
    inside: frozenset[int]
    must_yield: frozenset[int]
    centres: tuple[tuple[frozenset[int], float, float], ...]
    unregulated: frozenset[int]
    """Lanelets inside intersections without signs or lights: right before left."""


_INTERSECTION_CACHE: dict[int, tuple[object, _Intersections]] = {}


def _intersections(world: World) -> _Intersections:
    """Lanelets inside intersections, incomings that must yield and intersection centres (cached)."""
    scenario = world.scenario
    cached = _INTERSECTION_CACHE.get(id(scenario))
    if cached is not None and cached[0] is scenario:
        return cached[1]
    network = world.network
    inside: set[int] = set()
    yielding: set[int] = set()
    unregulated: set[int] = set()
    centres: list[tuple[frozenset[int], float, float]] = []
    for intersection in scenario.intersections.values():
        members: set[int] = set()
        regulated = False
        for incoming in intersection.incomings:
            members.update(
                incoming.successors_right + incoming.successors_straight + incoming.successors_left
            )
            for lanelet_id in incoming.incoming_lanelets:
                if lanelet_id not in network:
                    continue
                codes = _sign_codes(world, lanelet_id)
                if codes & _YIELD_SIGNS:
                    yielding.add(lanelet_id)
                if codes & (_YIELD_SIGNS | _PRIORITY_SIGNS) or network.lanelet(lanelet_id).traffic_lights:
                    regulated = True
        members = {m for m in members if m in network}
        inside.update(members)
        if not regulated:
            unregulated.update(members)
        if members:
            points = np.vstack([network.center(m) for m in members])
            centres.append((frozenset(members), float(points[:, 0].mean()), float(points[:, 1].mean())))
    facts = _Intersections(frozenset(inside), frozenset(yielding), tuple(centres), frozenset(unregulated))
    if len(_INTERSECTION_CACHE) > 64:
        _INTERSECTION_CACHE.clear()
    _INTERSECTION_CACHE[id(scenario)] = (scenario, facts)
    return facts


def _sign_codes(world: World, lanelet_id: int) -> set[str]:
    """The element codes of the traffic signs a lanelet refers to."""
    signs = world.scenario.traffic_signs
    return {
        element.traffic_sign_element_id
        for sign_id in world.network.lanelet(lanelet_id).traffic_signs
        if (sign := signs.get(sign_id)) is not None
        for element in sign.traffic_sign_elements
    }


def lanes_ahead(world: World, horizon: float = p.CORRIDOR_HORIZON) -> list[tuple[int, float]]:
    """The lanelets of the ego's lane ahead (along the route where it has one) with the distance (m)
    from the ego to where each starts (negative for the ego's own lanelet)."""
    position = world.lane_position
    lanelet_id = world.ego_lanelet
    if position is None or lanelet_id is None:
        return []
    ids = lane_sequence(world.network, lanelet_id, position.s + horizon, world.route)
    result: list[tuple[int, float]] = []
    start = -position.s
    for lid in ids:
        result.append((lid, start))
        start += world.network.length(lid)
    return result


def _tracked(found: Lead | None) -> tuple[bool, bool, float, float, float]:
    """Present, closing in, gap, speed and TTC of one tracked object, as measured.

    An absent object gets the placeholders; a present one its raw numbers, NaN and all. Only a TTC of
    exactly ``+inf`` means "not closing in"; a NaN TTC counts as closing, so it reaches the monitor.
    """
    if found is None:
        return False, False, ABSENT_GAP, ABSENT_VELOCITY, ABSENT_TTC
    closing = found.ttc != math.inf
    ttc = float(found.ttc) if closing else ABSENT_TTC
    return True, closing, float(found.distance), float(found.velocity), ttc


def _side_values(world: World, side: Side, available: bool) -> dict[str, Value]:
    """The variables of the adjacent lane on ``side``: its leader and follower, when there is a lane."""
    gap = world.gap(side) if available else None
    values: dict[str, Value] = {}
    for where, found in (("ahead", gap.ahead if gap else None), ("behind", gap.behind if gap else None)):
        present, closing, distance, velocity, ttc = _tracked(found)
        values[f"{side}.{where}_present"] = present
        values[f"{side}.{where}_closing"] = closing
        values[f"{side}.gap_{where}"] = distance
        values[f"{side}.velocity_{where}"] = velocity
        values[f"{side}.ttc_{where}"] = ttc
    return values


def _lane_changes(world: World, lanelet_id: int | None) -> int:
    if world.route is None or lanelet_id is None or lanelet_id not in world.route:
        return 0
    return world.route.lane_changes_needed(lanelet_id)


def _between_lanes(world: World) -> bool:
    """Whether the ego's full shape leaves its lane (the lanelet with its predecessors and successors)."""
    lanelet_id = world.ego_lanelet
    if lanelet_id is None:
        return False
    return not world.network.lane_covers(lanelet_id, world.ego.polygon())


def _exit_ahead(world: World, ahead: list[tuple[int, float]]) -> bool:
    route = world.route
    if route is None:
        return False
    network = world.network
    for lid, start in ahead:
        if start > p.D_EXIT:
            break
        right = network.right(lid)
        if right is not None and route.on_route(right) and set(network.types(right)) & _EXIT_TYPES:
            return True
        if start >= 0 and set(network.types(lid)) & _EXIT_TYPES and route.on_route(lid):
            return True
    return False


@dataclass(frozen=True, slots=True)
class _NextIntersection:
    found: bool
    distance: float
    inside: bool
    must_yield: bool
    conflict: bool
    right_before_left: bool
    conflict_right: bool
    pedestrian: bool


_WAY_AREAS: dict[tuple[int, tuple[int, ...]], tuple[object, BaseGeometry]] = {}
"""`_way_area` by network and way: a way through an intersection is asked about many ticks in a row."""


def _way_area(world: World, way: tuple[int, ...]) -> BaseGeometry:
    """The lanelets of ``way`` united and grown by `PEDESTRIAN_MARGIN <behaviors.parameters>`
    (prepared): the map is frozen, so the same way is built once, not every tick."""
    network = world.network
    key = (id(network), way)
    cached = _WAY_AREAS.get(key)
    if cached is not None and cached[0] is network:
        return cached[1]
    area = _way_area_reference(world, way)
    shapely.prepare(area)
    if len(_WAY_AREAS) > 256:
        _WAY_AREAS.clear()
    _WAY_AREAS[key] = (network, area)
    return area


def _way_area_reference(world: World, way: tuple[int, ...]) -> BaseGeometry:
    """`_way_area` built anew: the union of the way's lanelets, buffered."""
    area: BaseGeometry = shapely.union_all([world.network.polygon(lid) for lid in way]).buffer(
        p.PEDESTRIAN_MARGIN
    )
    return area


def _pedestrian_on_way(world: World, way: list[int]) -> bool:
    """Whether a pedestrian stands on the lanelets ``way`` (the ego's way through an intersection)
    or, walking at constant velocity, steps onto them within `PEDESTRIAN_HORIZON`."""
    objects = world.objects
    walking = [k for k, kind in enumerate(objects.obstacle_types) if kind == "pedestrian"]
    if not walking or not way:
        return False
    area = _way_area(world, tuple(way))
    times = objects.prediction_times(p.PEDESTRIAN_HORIZON, DEFAULT_PREDICTION_STEP)
    for k in walking:
        heading, speed = float(objects.heading[k]), float(objects.velocity[k])
        x = float(objects.x[k]) + speed * math.cos(heading) * times
        y = float(objects.y[k]) + speed * math.sin(heading) * times
        if bool(np.any(shapely.contains_xy(area, x, y))):
            return True
    return False


def _intersection_facts(world: World, ahead: list[tuple[int, float]]) -> _NextIntersection:
    """Whether an intersection lies ahead and how far, whether the ego is inside one, must yield (by a
    sign, or as right before left), and whether another vehicle (one from the right) is about to enter."""
    facts = _intersections(world)
    lanelet_id = world.ego_lanelet
    inside = lanelet_id is not None and lanelet_id in facts.inside
    found = False
    distance = ABSENT_GAP
    must_yield = right_before_left = False
    next_members: frozenset[int] | None = None
    way: list[int] = []
    if ahead:
        previous: int | None = None
        for index, (lid, start) in enumerate(ahead):
            if lid in facts.inside and start >= 0.0:
                found, distance = True, float(start)
                must_yield = previous is not None and previous in facts.must_yield
                right_before_left = lid in facts.unregulated
                next_members = next((m for m, _, _ in facts.centres if lid in m), None)
                for following, _ in ahead[index:]:
                    if following not in facts.inside:
                        break
                    way.append(following)
                break
            previous = lid
    conflict = conflict_right = False
    if next_members is not None and len(world.objects):
        centre = next((c for c in facts.centres if c[0] == next_members), None)
        objects = world.objects
        if centre is not None:
            dx, dy = centre[1] - objects.x, centre[2] - objects.y
            distance_to = np.hypot(dx, dy)
            approaching = (np.cos(objects.heading) * dx + np.sin(objects.heading) * dy) > 0
            moving = objects.velocity > 0.5
            time_to = distance_to / np.maximum(objects.velocity, 0.1)
            ego_to = distance / max(world.ego.velocity, 1.0)
            entering = approaching & moving & (time_to < ego_to + 4.0) & (distance_to < 80.0)
            conflict = bool(np.any(entering))
            h = world.ego.heading
            right = (np.cos(h) * (objects.y - centre[2]) - np.sin(h) * (objects.x - centre[1])) < 0.0
            crossing = np.abs(np.cos(objects.heading - h)) < 0.5
            conflict_right = bool(np.any(entering & right & crossing))
    pedestrian = _pedestrian_on_way(world, way) if found else False
    return _NextIntersection(
        found, distance, inside, must_yield, conflict, right_before_left, conflict_right, pedestrian
    )


def _parking_facts(world: World) -> tuple[bool, float, bool, bool, bool]:
    """Whether the goal has a parking spot and how far it is, free space, reached, in a parking area."""
    from behaviors.planning import lot

    distance = lot.parking_distance(world)
    exists = distance != math.inf  # the planner's "no spot"; a NaN distance reaches the monitor
    return (
        exists,
        float(distance) if exists else ABSENT_GAP,
        lot.free_space(world, p.R_MIN_FREESPACE),
        lot.parking_reached(world, p.R_MIN_PARKING, p.HEADING_TOLERANCE_PARKING),
        lot.in_parking_area(world),
    )


def _collision_facts(world: World) -> tuple[bool, bool, bool, float]:
    """Predicted, imminent, evadable, and the time to the predicted contact (``inf``: none).

    An ego state that is not finite admits no prediction: the contact is then unknown, reported as
    predicted and imminent, not evadable, at a NaN time (which the monitor reports).
    """
    ego = world.ego
    if not all(math.isfinite(value) for value in (ego.x, ego.y, ego.heading, ego.velocity)):
        return True, True, False, math.nan
    ttc, imminent, evadable = collision_outlook(world)  # the assessment's, evasion checked if imminent
    predicted = ttc != math.inf
    return predicted, bool(imminent), bool(evadable), float(ttc) if predicted else ABSENT_TTC


@dataclass(slots=True)
class SituationSlot:
    """The situation's per-tick slot of a world: what this tick's extraction returned."""

    situation: Situation | None = None


def collision_assessment(world: World) -> CollisionAssessment | None:
    """This tick's collision assessment, as the situation extraction left it in the world's slot."""
    return latest_assessment(world)


def situation(world: World) -> Situation:
    """The tick's situation: every variable of :data:`VARIABLES`, computed from the environment model.

    Every number is as measured (see the module docstring); ``domain.violated`` is the verdict of
    :data:`DOMAIN` on the others, so a tick outside the domain is visible to the graph itself.
    """
    network = world.network
    ego = world.ego
    route = world.route
    lanelet_id = world.ego_lanelet
    values: dict[str, Value] = {"ego.velocity": float(ego.velocity)}
    on_road = lanelet_id is not None and network.is_drivable(lanelet_id)
    values["ego.on_road"] = on_road
    values["ego.between_lanes"] = on_road and _between_lanes(world)
    on_route = on_road and world.on_route
    values["route.on_route"] = on_route
    types = set(network.types(lanelet_id)) if lanelet_id is not None else set()
    values["route.on_highway"] = on_road and bool(types & _DRIVING_TYPES_HIGHWAY)
    ramp = (
        on_road
        and bool(types & _RAMP_TYPES)
        and lanelet_id is not None
        and network.left(lanelet_id) is not None
    )
    values["route.on_ramp"] = ramp
    needed = _lane_changes(world, lanelet_id) if on_route else 0
    values["route.lane_changes_needed"] = int(needed)
    position = world.lane_position
    s = position.s if position is not None else 0.0
    distance_left = 0.0
    distance_to_end = 0.0
    if on_route and route is not None and lanelet_id is not None:
        try:
            distance_left = route.distance_left(lanelet_id, s)
            distance_to_end = _distance_to_end(world, lanelet_id, s)
        except RoutingError:
            pass
    values["route.distance_left"] = float(distance_left)
    values["route.distance_to_end"] = float(distance_to_end)

    present, closing, distance, velocity, ttc = _tracked(world.lead)
    values["lead.present"] = present
    values["lead.distance"] = distance
    values["lead.velocity"] = velocity
    values["lead.closing"] = closing
    values["lead.ttc"] = ttc

    ahead = lanes_ahead(world) if on_road else []
    for side in SIDES:
        target = network.neighbour(lanelet_id, side) if on_road and lanelet_id is not None else None
        available = target is not None and network.is_drivable(target)
        values[f"{side}.available"] = available
        values.update(_side_values(world, side, available))
        values[f"{side}.helps_route"] = bool(
            available
            and on_route
            and route is not None
            and target is not None
            and target in route
            and _lane_changes(world, target) < needed
        )
        values[f"{side}.signalled"] = float(world.turn_signal.time_on(side))
    values["route.exit_ahead"] = bool(values["route.on_highway"]) and _exit_ahead(world, ahead)

    junction = _intersection_facts(world, ahead)
    values["intersection.ahead"] = junction.found
    values["intersection.distance"] = junction.distance
    values["intersection.inside"] = junction.inside
    values["intersection.must_yield"] = junction.must_yield
    values["intersection.conflict"] = junction.conflict
    values["intersection.right_before_left"] = junction.right_before_left
    values["intersection.conflict_right"] = junction.conflict_right
    values["intersection.pedestrian"] = junction.pedestrian
    values["intersection.red_light"] = red_light(world, ahead, _intersections(world).inside)

    goal_exists, parking_distance, free, reached, in_area = _parking_facts(world)
    values["parking.goal_exists"] = goal_exists
    values["parking.distance"] = parking_distance
    values["parking.free_space"] = free
    values["parking.reached"] = reached
    values["ego.in_parking_area"] = in_area and not on_road

    predicted, imminent, evadable, ttc = _collision_facts(world)
    values["collision.predicted"] = predicted
    values["collision.imminent"] = imminent
    values["collision.evadable"] = evadable
    values["collision.ttc"] = ttc

    gap_exists, aligned = merge_facts(world, values)  # the gap search of behaviors.merge_gaps
    values["merge.gap_exists"] = gap_exists
    values["merge.aligned"] = aligned and gap_exists
    values["domain.violated"] = bool(DOMAIN.violated(values))
    result = Situation(values)
    world.slot(SituationSlot).situation = result  # the commands of this tick read it (to abort, say)
    return result


def _distance_to_end(world: World, lanelet_id: int, s: float) -> float:
    route = world.route
    assert route is not None
    if route.on_route(lanelet_id):
        ids = route.lanelet_ids
        index = ids.index(lanelet_id)
        remaining = world.network.length(lanelet_id) - s
        for lid, transition in zip(ids[index + 1 :], route.transitions[index + 1 :], strict=True):
            if transition == "follow":
                remaining += world.network.length(lid)
        return max(remaining, 0.0)
    return route.distance_left(lanelet_id, s)


def variable_table() -> str:
    """The vocabulary as a Markdown table (for the README and reports)."""
    rows = ["| variable | type | unit | bounds | meaning |", "| --- | --- | --- | --- | --- |"]
    for variable in VARIABLES:
        bounds = ""
        if variable.low is not None or variable.high is not None:
            # A real without a bound on one side must still be finite there (the domain says so).
            low = "finite" if variable.low is None else f"{variable.low:g}"
            high = "finite" if variable.high is None else f"{variable.high:g}"
            bounds = f"[{low}, {high}]"
        rows.append(
            f"| `{variable.name}` | {variable.kind} | {variable.unit} | {bounds} | {variable.description} |"
        )
    return "\n".join(rows)


__all__ = [
    "ABSENT_GAP",
    "ABSENT_TTC",
    "ABSENT_VELOCITY",
    "COLLISION_EVADABLE",
    "COLLISION_IMMINENT",
    "COLLISION_PREDICTED",
    "COLLISION_TTC",
    "DISTANCE_LEFT",
    "DISTANCE_TO_END",
    "DOMAIN",
    "DOMAIN_VIOLATED",
    "EGO_BETWEEN_LANES",
    "EGO_IN_PARKING_AREA",
    "EGO_ON_ROAD",
    "EGO_VELOCITY",
    "EXIT_AHEAD",
    "INTERSECTION_AHEAD",
    "INTERSECTION_CONFLICT",
    "INTERSECTION_CONFLICT_RIGHT",
    "INTERSECTION_DISTANCE",
    "INTERSECTION_INSIDE",
    "INTERSECTION_PEDESTRIAN",
    "INTERSECTION_RED_LIGHT",
    "INTERSECTION_RIGHT_BEFORE_LEFT",
    "INTERSECTION_YIELD",
    "LANES",
    "LANE_CHANGES_NEEDED",
    "LEAD_CLOSING",
    "LEAD_DISTANCE",
    "LEAD_PRESENT",
    "LEAD_TTC",
    "LEAD_VELOCITY",
    "LEFT",
    "MERGE_ALIGNED",
    "MERGE_GAP_EXISTS",
    "ON_HIGHWAY",
    "ON_RAMP",
    "ON_ROUTE",
    "PARKING_DISTANCE",
    "PARKING_FREE_SPACE",
    "PARKING_GOAL",
    "PARKING_REACHED",
    "RIGHT",
    "SIDES",
    "VARIABLES",
    "Side",
    "SideLane",
    "SituationSlot",
    "collision_assessment",
    "lanes_ahead",
    "situation",
    "variable_table",
]
