"""The driving situation: every variable the behaviors' conditions read, the domain, and extraction.

The conditions of all behaviors are expressions over these variables, so the same objects run in the
simulator and are proven by :mod:`verification` under :data:`DOMAIN`. :func:`situation` computes one
tick's :class:`~arbitration.Situation` from the environment model (a
:class:`~scenario_library.world.World`), once per tick; distances and times are capped at
``GAP_CAP``/``TTC_CAP`` when nothing is there, so every value stays inside the domain.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from arbitration import Domain, Situation, Variable, boolean, integer, real
from arbitration.conditions import BooleanVariable, NumericVariable
from behaviors import parameters as p
from behaviors.intersection_facts import red_light
from behaviors.merge_gaps import merge_facts
from behaviors.prediction.collision import CollisionAssessment, assess_collision, latest_assessment
from scenario_library.corridor import lane_sequence
from scenario_library.routing import RoutingError
from scenario_library.world import World

Side = Literal["left", "right"]
SIDES: tuple[Side, Side] = ("left", "right")

# --- the vocabulary ----------------------------------------------------------------------------------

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

LEAD_DISTANCE = real(
    "lead.distance", unit="m", low=0.0, high=p.GAP_CAP, description="bumper gap to the closest object ahead"
)
LEAD_VELOCITY = real("lead.velocity", unit="m/s", low=-10.0, high=60.0, description="its speed")
LEAD_TTC = real("lead.ttc", unit="s", low=0.0, high=p.TTC_CAP, description="time to collision with it")


@dataclass(frozen=True, slots=True)
class SideLane:
    """The variables describing the adjacent lane on one side and the gap in it."""

    available: BooleanVariable
    gap_ahead: NumericVariable
    gap_behind: NumericVariable
    ttc_ahead: NumericVariable
    ttc_behind: NumericVariable
    velocity_ahead: NumericVariable
    velocity_behind: NumericVariable
    helps_route: BooleanVariable

    def variables(self) -> tuple[Variable, ...]:
        return (
            self.available,
            self.gap_ahead,
            self.gap_behind,
            self.ttc_ahead,
            self.ttc_behind,
            self.velocity_ahead,
            self.velocity_behind,
            self.helps_route,
        )


def _side(side: Side) -> SideLane:
    return SideLane(
        available=boolean(f"{side}.available", description=f"a same-direction drivable lane on the {side}"),
        gap_ahead=real(
            f"{side}.gap_ahead", unit="m", low=0.0, high=p.GAP_CAP, description="bumper gap to its leader"
        ),
        gap_behind=real(
            f"{side}.gap_behind", unit="m", low=0.0, high=p.GAP_CAP, description="bumper gap to its follower"
        ),
        ttc_ahead=real(
            f"{side}.ttc_ahead", unit="s", low=0.0, high=p.TTC_CAP, description="TTC with its leader"
        ),
        ttc_behind=real(
            f"{side}.ttc_behind", unit="s", low=0.0, high=p.TTC_CAP, description="TTC with its follower"
        ),
        velocity_ahead=real(
            f"{side}.velocity_ahead", unit="m/s", low=0.0, high=60.0, description="its leader's speed"
        ),
        velocity_behind=real(
            f"{side}.velocity_behind", unit="m/s", low=0.0, high=60.0, description="its follower's speed"
        ),
        helps_route=boolean(f"{side}.helps_route", description="changing there reduces lane changes needed"),
    )


LEFT, RIGHT = _side("left"), _side("right")
LANES: Mapping[Side, SideLane] = {"left": LEFT, "right": RIGHT}

INTERSECTION_DISTANCE = real(
    "intersection.distance", unit="m", low=0.0, high=p.GAP_CAP, description="to the next intersection ahead"
)
INTERSECTION_INSIDE = boolean("intersection.inside", description="the ego is inside an intersection")
INTERSECTION_YIELD = boolean(
    "intersection.must_yield", description="the ego's incoming has a yield or stop sign"
)
INTERSECTION_CONFLICT = boolean(
    "intersection.conflict", description="another vehicle is about to enter the next intersection"
)
# --- traffic lights (behaviors.intersection_facts) ---
INTERSECTION_RED_LIGHT = boolean(
    "intersection.red_light", description="the light before the next intersection shows red or yellow"
)

PARKING_DISTANCE = real(
    "parking.distance", unit="m", low=0.0, high=1e5, description="to the goal's parking spot"
)
PARKING_FREE_SPACE = boolean(
    "parking.free_space", description=f"no dynamic object within {p.R_MIN_FREESPACE:g} m"
)
PARKING_REACHED = boolean("parking.reached", description=f"parking pose reached within {p.R_MIN_PARKING:g} m")

COLLISION_IMMINENT = boolean(
    "collision.imminent", description="a collision is predicted that comfortable braking cannot avoid"
)
COLLISION_EVADABLE = boolean(
    "collision.evadable", description="a lateral evasive maneuver avoids the predicted collision"
)
COLLISION_TTC = real(
    "collision.ttc", unit="s", low=0.0, high=p.TTC_CAP, description="time to the first predicted collision"
)

MERGE_GAP_EXISTS = boolean(
    "merge.gap_exists", description="a gap long enough to merge into exists in the lane the route needs"
)
MERGE_ALIGNED = boolean("merge.aligned", description="the ego is level with that gap")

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
    LEAD_DISTANCE,
    LEAD_VELOCITY,
    LEAD_TTC,
    *LEFT.variables(),
    *RIGHT.variables(),
    INTERSECTION_DISTANCE,
    INTERSECTION_INSIDE,
    INTERSECTION_YIELD,
    INTERSECTION_CONFLICT,
    INTERSECTION_RED_LIGHT,
    PARKING_DISTANCE,
    PARKING_FREE_SPACE,
    PARKING_REACHED,
    COLLISION_IMMINENT,
    COLLISION_EVADABLE,
    COLLISION_TTC,
    MERGE_GAP_EXISTS,
    MERGE_ALIGNED,
)

DOMAIN = Domain(
    VARIABLES,
    assumptions=(
        ON_ROUTE.implies(EGO_ON_ROAD),
        ON_HIGHWAY.implies(EGO_ON_ROAD),
        ON_RAMP.implies(EGO_ON_ROAD),
        EGO_IN_PARKING_AREA.implies(~EGO_ON_ROAD),
        COLLISION_EVADABLE.implies(COLLISION_IMMINENT),
        MERGE_ALIGNED.implies(MERGE_GAP_EXISTS),
        *(lane.helps_route.implies(lane.available) for lane in LANES.values()),
    ),
)
"""The operational design domain: bounds of every variable plus the assumptions relating them."""


# --- extraction --------------------------------------------------------------------------------------

_DRIVING_TYPES_HIGHWAY = frozenset({"highway", "interstate", "mainCarriageWay"})
_RAMP_TYPES = frozenset({"accessRamp"})
_EXIT_TYPES = frozenset({"exitRamp"})
_YIELD_SIGNS = frozenset({"205", "206", "R1-1", "R1-2", "yield", "stop"})


@dataclass(frozen=True, slots=True)
class _Intersections:
    inside: frozenset[int]
    must_yield: frozenset[int]
    centres: tuple[tuple[frozenset[int], float, float], ...]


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
    centres: list[tuple[frozenset[int], float, float]] = []
    for intersection in scenario.intersections.values():
        members: set[int] = set()
        for incoming in intersection.incomings:
            members.update(
                incoming.successors_right + incoming.successors_straight + incoming.successors_left
            )
            for lanelet_id in incoming.incoming_lanelets:
                if lanelet_id in network and _has_yield_sign(world, lanelet_id):
                    yielding.add(lanelet_id)
        members = {m for m in members if m in network}
        inside.update(members)
        if members:
            points = np.vstack([network.center(m) for m in members])
            centres.append((frozenset(members), float(points[:, 0].mean()), float(points[:, 1].mean())))
    facts = _Intersections(frozenset(inside), frozenset(yielding), tuple(centres))
    if len(_INTERSECTION_CACHE) > 64:
        _INTERSECTION_CACHE.clear()
    _INTERSECTION_CACHE[id(scenario)] = (scenario, facts)
    return facts


def _has_yield_sign(world: World, lanelet_id: int) -> bool:
    signs = world.scenario.traffic_signs
    for sign_id in world.network.lanelet(lanelet_id).traffic_signs:
        sign = signs.get(sign_id)
        if sign is None:
            continue
        if any(e.traffic_sign_element_id in _YIELD_SIGNS for e in sign.traffic_sign_elements):
            return True
    return False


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


def _side_gap(world: World, side: Side) -> tuple[float, float, float, float, float, float]:
    """Gap, TTC and speed of the leader and follower in the adjacent lane, capped when absent."""
    gap = world.gap(side)
    v_ego = min(max(world.ego.velocity, 0.0), 60.0)
    ahead, behind = gap.ahead, gap.behind
    return (
        _cap(ahead.distance, p.GAP_CAP) if ahead else p.GAP_CAP,
        _cap(behind.distance, p.GAP_CAP) if behind else p.GAP_CAP,
        _cap(ahead.ttc, p.TTC_CAP) if ahead else p.TTC_CAP,
        _cap(behind.ttc, p.TTC_CAP) if behind else p.TTC_CAP,
        _cap(ahead.velocity, 60.0) if ahead else v_ego,
        _cap(behind.velocity, 60.0) if behind else 0.0,
    )


def _cap(value: float, high: float) -> float:
    if not math.isfinite(value):
        return high
    return float(min(max(value, 0.0), high))


def _lane_changes(world: World, lanelet_id: int | None) -> int:
    if world.route is None or lanelet_id is None or lanelet_id not in world.route:
        return 0
    return world.route.lane_changes_needed(lanelet_id)


def _between_lanes(world: World) -> bool:
    """Whether the ego's full shape leaves its lane (the lanelet with its predecessors and successors)."""
    lanelet_id = world.ego_lanelet
    if lanelet_id is None:
        return False
    network = world.network
    lane = {lanelet_id, *network.successors(lanelet_id), *network.predecessors(lanelet_id)}
    return not network.is_covered(world.ego.polygon(), lane)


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


def _intersection_facts(world: World, ahead: list[tuple[int, float]]) -> tuple[float, bool, bool, bool]:
    facts = _intersections(world)
    lanelet_id = world.ego_lanelet
    inside = lanelet_id is not None and lanelet_id in facts.inside
    distance = p.GAP_CAP
    must_yield = False
    next_members: frozenset[int] | None = None
    if ahead:
        previous: int | None = None
        for lid, start in ahead:
            if lid in facts.inside and start >= 0.0:
                distance = min(start, p.GAP_CAP)
                must_yield = previous is not None and previous in facts.must_yield
                next_members = next((m for m, _, _ in facts.centres if lid in m), None)
                break
            previous = lid
    conflict = False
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
            conflict = bool(np.any(approaching & moving & (time_to < ego_to + 4.0) & (distance_to < 80.0)))
    return distance, inside, must_yield, conflict


def _parking_facts(world: World) -> tuple[float, bool, bool, bool]:
    from behaviors.planning import lot

    distance = lot.parking_distance(world)
    return (
        float(min(distance, 1e5)) if math.isfinite(distance) else 1e5,
        lot.free_space(world, p.R_MIN_FREESPACE),
        lot.parking_reached(world, p.R_MIN_PARKING, p.HEADING_TOLERANCE_PARKING),
        lot.in_parking_area(world),
    )


def _collision_facts(world: World) -> tuple[bool, bool, float]:
    assessment = assess_collision(world)
    ttc = assessment.time_to_collision
    return (
        bool(assessment.imminent),
        bool(assessment.imminent and assessment.evadable),
        float(min(ttc, p.TTC_CAP)) if math.isfinite(ttc) else p.TTC_CAP,
    )


@dataclass(slots=True)
class SituationSlot:
    """The situation's per-tick slot of a world: what this tick's extraction returned."""

    situation: Situation | None = None


def collision_assessment(world: World) -> CollisionAssessment | None:
    """This tick's collision assessment, as the situation extraction left it in the world's slot."""
    return latest_assessment(world)


def situation(world: World) -> Situation:
    """The tick's situation: every variable of :data:`VARIABLES`, computed from the environment model."""
    network = world.network
    ego = world.ego
    route = world.route
    lanelet_id = world.ego_lanelet
    values: dict[str, bool | int | float | str] = {
        "ego.velocity": float(min(max(ego.velocity, -10.0), 60.0)),
    }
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
    values["route.lane_changes_needed"] = int(min(needed, 20))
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
    values["route.distance_left"] = float(min(distance_left, 1e5))
    values["route.distance_to_end"] = float(min(distance_to_end, 1e5))

    lead = world.lead
    values["lead.distance"] = float(min(max(lead.distance, 0.0), p.GAP_CAP)) if lead else p.GAP_CAP
    values["lead.velocity"] = float(min(max(lead.velocity, -10.0), 60.0)) if lead else 60.0
    values["lead.ttc"] = (
        float(min(max(lead.ttc, 0.0), p.TTC_CAP)) if lead and math.isfinite(lead.ttc) else p.TTC_CAP
    )

    ahead = lanes_ahead(world) if on_road else []
    names = ("gap_ahead", "gap_behind", "ttc_ahead", "ttc_behind", "velocity_ahead", "velocity_behind")
    for side in SIDES:
        target = network.neighbour(lanelet_id, side) if on_road and lanelet_id is not None else None
        available = target is not None and network.is_drivable(target)
        gaps = _side_gap(world, side) if available else (p.GAP_CAP, p.GAP_CAP, p.TTC_CAP, p.TTC_CAP, 0.0, 0.0)
        values[f"{side}.available"] = available
        for name, value in zip(names, gaps, strict=True):
            values[f"{side}.{name}"] = value
        values[f"{side}.helps_route"] = bool(
            available
            and on_route
            and route is not None
            and target is not None
            and target in route
            and _lane_changes(world, target) < needed
        )
    values["route.exit_ahead"] = bool(values["route.on_highway"]) and _exit_ahead(world, ahead)

    distance, inside, must_yield, conflict = _intersection_facts(world, ahead)
    values["intersection.distance"] = distance
    values["intersection.inside"] = inside
    values["intersection.must_yield"] = must_yield
    values["intersection.conflict"] = conflict
    values["intersection.red_light"] = red_light(world, ahead, _intersections(world).inside)

    parking_distance, free, reached, in_area = _parking_facts(world)
    values["parking.distance"] = parking_distance
    values["parking.free_space"] = free
    values["parking.reached"] = reached
    values["ego.in_parking_area"] = in_area and not on_road

    imminent, evadable, ttc = _collision_facts(world)
    values["collision.imminent"] = imminent
    values["collision.evadable"] = evadable
    values["collision.ttc"] = ttc

    gap_exists, aligned = merge_facts(world, values)  # the gap search of behaviors.merge_gaps
    values["merge.gap_exists"] = gap_exists
    values["merge.aligned"] = aligned and gap_exists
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
            low = "" if variable.low is None else f"{variable.low:g}"
            high = "" if variable.high is None else f"{variable.high:g}"
            bounds = f"[{low}, {high}]"
        rows.append(
            f"| `{variable.name}` | {variable.kind} | {variable.unit} | {bounds} | {variable.description} |"
        )
    return "\n".join(rows)


__all__ = [
    "DOMAIN",
    "LANES",
    "LEFT",
    "RIGHT",
    "SIDES",
    "VARIABLES",
    "SideLane",
    "SituationSlot",
    "collision_assessment",
    "lanes_ahead",
    "situation",
    "variable_table",
]
