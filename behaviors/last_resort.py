"""The last-resort maneuvers and the fail-safe stop as driving commands (paper III-C).

``EmergencyStop``: a full stop at the friction-limited deceleration, straight on in the lane at the
ego's current lateral offset (steering away from the lane while braking hard helps nobody).
``EvadeObject``: the evasive path the collision assessment found, a smooth lateral offset braking
moderately. ``SafeStop``: a comfortable stop in the current lane (at the road's edge in the rightmost
lane), or straight ahead off the road, before every object its path meets; it keeps a standing car
standing.

Each is built for the project's tracking controller: the full stop puts a virtual stop exactly at
the full-braking distance (so the controller brakes at the limit throughout), the comfortable stop
lowers the velocity objectives to zero and puts virtual stops only before objects (where comfort
would not do, the controller's kinematic bound brakes harder), the evasion lowers them at its
moderate deceleration and adds a virtual stop only where the car comes to rest within the offset.

The collision prediction itself lives in `behaviors.prediction.collision`; it is re-exported here so
that the behaviors need one import.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from behaviors.errors import BehaviorError
from behaviors.parameters import FRICTION_DECELERATION
from behaviors.path_objects import objects_on_path
from behaviors.prediction.collision import (
    EVADE_DECELERATION,
    EVASION_SURFACE_EXCLUDED,
    CollisionAssessment,
    EgoPath,
    assess_collision,
    ego_path,
    evasive_lateral,
    full_braking,
    stopping_distance,
)
from scenario_library.commands import (
    CorridorCommand,
    DrivingCommand,
    ManeuverVariant,
    ObjectRole,
    PredictedObject,
    TrajectoryCommand,
    VirtualStop,
)
from scenario_library.corridor import Corridor, CorridorError, lane_corridor, lane_sequence
from scenario_library.geometry import FloatArray
from scenario_library.vehicle import BMW_320I, VehicleParameters
from scenario_library.world import World

__all__ = [
    "ALIGN_TOLERANCE",
    "CORRIDOR_MARGIN",
    "EDGE_MARGIN",
    "EDGE_RAMP_MIN",
    "EVADE_TAIL",
    "MAX_SAFE_STOP_HORIZON",
    "MIN_TRAJECTORY",
    "SAFE_STOP_DECELERATION",
    "SAFE_STOP_GAP",
    "SAFE_STOP_TAIL",
    "SAMPLE_SPACING",
    "STOP_TAIL",
    "EvasionError",
    "emergency_stop_command",
    "evade_command",
    "safe_stop_command",
    "safe_stop_horizon",
]

SAFE_STOP_DECELERATION = 3.0
"""SafeStop brakes comfortably (m/s^2): the lane behaviors' comfortable deceleration."""

CORRIDOR_MARGIN = 0.2
"""The corridors of the stop and evasion commands are the ego's swept width plus this (m) each side."""

STOP_TAIL = 1.0
"""A stop command's reference line runs this far (m) beyond its virtual stop."""

SAFE_STOP_TAIL = 10.0
"""A SafeStop corridor runs twice the braking distance plus this (m) ahead of the ego's front."""

EVADE_TAIL = 10.0
"""An evasive corridor runs this far (m) beyond the end of the offset or the stop, whichever is later."""

SAFE_STOP_GAP = 2.0
"""SafeStop comes to rest this far (m) behind an object in its path."""

MAX_SAFE_STOP_HORIZON = 10.0
"""SafeStop predicts the objects at most this far (s) ahead."""

EDGE_MARGIN = 0.3
"""At the road's edge, SafeStop keeps this far (m) inside the lane's right bound."""

EDGE_RAMP_MIN = 20.0
"""SafeStop moves to the road's edge over at least this distance (m)."""

SAMPLE_SPACING = 0.5
"""Spacing (m) of the reference line points of the commands built here."""

MIN_TRAJECTORY = 0.2
"""Shortest straight stop trajectory (m); at standstill it only holds the car."""

ALIGN_TOLERANCE = math.pi / 3
"""A stop follows the lane while the ego heads within this (rad) of it; a straight stop follows the
road's axis within it."""


class EvasionError(BehaviorError, ValueError):
    """No drivable evasive path: the assessment found none (or no collision to evade)."""


def _stations(length: float) -> FloatArray:
    count = max(math.ceil(length / SAMPLE_SPACING), 1) + 1
    return np.linspace(0.0, length, count)


def _role(world: World, index: int) -> ObjectRole:
    objects = world.objects
    if abs(float(objects.velocity[index])) < 0.1:
        return "static"
    relative = math.cos(float(objects.heading[index]) - world.ego.heading)
    if relative > math.cos(math.pi / 4):
        return "leading"
    if relative < -math.cos(math.pi / 4):
        return "oncoming"
    return "crossing"


def _partner(world: World, assessment: CollisionAssessment | None) -> tuple[PredictedObject, ...]:
    """The collision partner with its prediction, for the command's object list."""
    if assessment is None or assessment.object_id is None:
        return ()
    try:
        index = world.objects.index_of(assessment.object_id)
    except KeyError:
        return ()
    return (world.objects.predicted(index, role=_role(world, index), horizon=world.prediction_horizon),)


def _band(path: EgoPath, s: FloatArray, lateral: FloatArray, half_width: float) -> tuple[FloatArray, ...]:
    """Reference line and left/right bounds of a corridor ``half_width`` either side of it."""
    x, y, _ = path.pose(s, lateral)
    lx, ly, _ = path.pose(s, lateral + half_width)
    rx, ry, _ = path.pose(s, lateral - half_width)
    return np.column_stack([x, y]), np.column_stack([lx, ly]), np.column_stack([rx, ry])


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _stop_heading(world: World) -> float:
    """Direction of a straight stop: along the road where the ego roughly follows its axis (either
    way, as in an oncoming lane after an evasion), else the ego's own heading."""
    ego = world.ego
    where = world.lane_position
    if where is None or not where.inside:
        return ego.heading
    axis = where.heading if math.cos(ego.heading - where.heading) >= 0 else where.heading + math.pi
    return _wrap(axis) if abs(_wrap(ego.heading - axis)) < ALIGN_TOLERANCE else ego.heading


def _straight_stop(world: World, distance: float, deceleration: float, name: str) -> TrajectoryCommand:
    """A trajectory straight on in the direction of motion that ends ``distance`` ahead, at rest."""
    ego = world.ego
    direction = 1.0 if ego.velocity >= 0 else -1.0
    s = np.linspace(0.0, max(distance, MIN_TRAJECTORY), 5)
    heading = _stop_heading(world)
    c, sn = math.cos(heading), math.sin(heading)
    positions = np.column_stack([ego.x + direction * c * s, ego.y + direction * sn * s])
    return TrajectoryCommand.of(
        positions,
        np.full(len(s), heading),
        np.zeros(len(s)),
        variant=ManeuverVariant(name),
        max_deceleration=deceleration,
    )


def emergency_stop_command(
    world: World,
    assessment: CollisionAssessment | None = None,
    *,
    vehicle: VehicleParameters = BMW_320I,
) -> DrivingCommand:
    """EmergencyStop: brake at the friction limit (`full_braking`) to a standstill, straight on.

    In a lane: a corridor along it at the ego's lateral offset whose virtual stop lies exactly at the
    full-braking distance. Off the road or reversing: a straight trajectory of that length.
    """
    ego = world.ego
    a_max = full_braking(vehicle)
    if assessment is None:
        assessment = assess_collision(world, vehicle=vehicle)
    braking = stopping_distance(abs(ego.velocity), a_max)
    stop = 0.5 * ego.length + braking
    path = ego_path(world, stop + STOP_TAIL)
    if not path.lanelet_ids:
        return _straight_stop(world, braking, a_max, "emergency_stop")
    s = _stations(stop + STOP_TAIL)
    reference, left, right = _band(path, s, np.full(len(s), path.d0), 0.5 * ego.width + CORRIDOR_MARGIN)
    objects = _partner(world, assessment)
    return CorridorCommand.of(
        left_bound=left,
        right_bound=right,
        reference=reference,
        velocities=np.zeros(len(s)),
        objects=objects,
        stops=(VirtualStop(stop, "emergency stop"),),
        variant=ManeuverVariant("emergency_stop", passing=tuple((o.object_id, "behind") for o in objects)),
        lanelet_ids=path.lanelet_ids,
        max_deceleration=a_max,
    )


def evade_command(world: World, assessment: CollisionAssessment | None = None) -> CorridorCommand:
    """EvadeObject: drive the assessment's evasive offset, braking moderately (`EVADE_DECELERATION`).

    The corridor is the ego's swept band along the offset path; the velocity objectives fall at the
    moderate deceleration from the current speed. Raises `EvasionError` without a drivable evasion.
    """
    ego = world.ego
    if assessment is None:
        assessment = assess_collision(world)
    side = assessment.evade_side
    if side is None:
        raise EvasionError("no drivable evasive path: nothing to evade, or both sides are blocked")
    speed = max(ego.velocity, 0.0)
    half = 0.5 * ego.length
    braking = stopping_distance(speed, EVADE_DECELERATION)
    length = max(assessment.evade_length, braking) + half + EVADE_TAIL
    path = ego_path(world, length)
    s = _stations(length)
    lateral, _ = evasive_lateral(s, path.d0, assessment.evade_offset, assessment.evade_length, path.slope)
    reference, left, right = _band(path, s, lateral, 0.5 * ego.width + CORRIDOR_MARGIN)
    # The controller reads the objective at the ego's front: there it is the speed the centre should have.
    centre_travel = np.maximum(s - half, 0.0)
    velocities = np.sqrt(np.maximum(speed * speed - 2.0 * EVADE_DECELERATION * centre_travel, 0.0))
    network = world.network
    covered = tuple(
        lid
        for lid in network.lanelets_intersecting(shapely.LineString(reference))
        if not EVASION_SURFACE_EXCLUDED.intersection(network.types(lid))
    )
    target = tuple(lid for lid in network.lanelets_at(*reference[-1]) if lid in covered)
    objects = _partner(world, assessment)
    # Coming to rest within the offset (at low speed), a virtual stop makes the controller brake in
    # time; at speed the falling objectives alone give the moderate braking.
    rest = (
        (VirtualStop(half + braking, "evasion comes to rest"),) if braking < assessment.evade_length else ()
    )
    return CorridorCommand.of(
        left_bound=left,
        right_bound=right,
        reference=reference,
        velocities=velocities,
        objects=objects,
        stops=rest,
        variant=ManeuverVariant(
            f"evade_{side}",
            passing=tuple((o.object_id, side) for o in objects),
            target_lanelets=target,
        ),
        lanelet_ids=covered,
        max_deceleration=EVADE_DECELERATION,
    )


def _lane_ids(world: World, reach: float) -> tuple[int, ...] | None:
    """The ego's lane over ``reach`` metres (along the route where it can), ``None`` off the lane."""
    where = world.lane_position
    ego = world.ego
    if (
        where is None
        or not where.inside
        or ego.velocity < 0
        or not world.network.is_drivable(where.lanelet_id)
    ):
        return None  # reversing, off the road or in a parking lot: no lane to stop in
    if abs(_wrap(ego.heading - where.heading)) >= ALIGN_TOLERANCE:
        return None
    network = world.network
    ids = lane_sequence(network, where.lanelet_id, where.s + reach, world.route)
    if sum(network.length(lid) for lid in ids) < where.s + reach:
        ids = lane_sequence(network, where.lanelet_id, where.s + reach)
    return ids


def safe_stop_horizon(speed: float, deceleration: float) -> float:
    """How far ahead (s) SafeStop looks for objects: until it stands, plus a second, at most 10 s."""
    return min(abs(speed) / deceleration + 1.0, MAX_SAFE_STOP_HORIZON)


def _stops_for(
    world: World, reference: FloatArray, deceleration: float
) -> tuple[tuple[VirtualStop, ...], tuple[PredictedObject, ...]]:
    """A virtual stop before every object that meets the path while the ego stops, and the objects.

    An object in the path now that drives away along it is credited with its own full-braking
    distance (as RSS credits a front car with b_max): the ego stops behind where it would stand.
    An object predicted to enter the path is stopped for where it enters. No stop lies behind the
    ego's front: one that close asks for full braking at once.
    """
    ego = world.ego
    half_width = 0.5 * ego.width + CORRIDOR_MARGIN
    horizon = safe_stop_horizon(ego.velocity, deceleration)
    found = objects_on_path(world, reference, half_width, horizon)
    if not found:
        return (), ()
    front = 0.5 * ego.length
    stops: list[VirtualStop] = []
    for meets in found:
        credit = 0.0
        if meets.time == 0.0 and meets.along_speed > 0.0:
            credit = stopping_distance(meets.along_speed, FRICTION_DECELERATION)
        station = max(meets.station - SAFE_STOP_GAP + credit, front)
        stops.append(VirtualStop(station, f"safe stop before object {meets.object_id}"))
    objects = tuple(
        world.objects.predicted(m.index, role=_role(world, m.index), horizon=horizon) for m in found
    )
    return tuple(stops), objects


def _is_road_edge(world: World, lanelet_id: int) -> bool:
    """Whether the lane is the road's rightmost: no same-direction drivable lane on its right."""
    network = world.network
    right = network.neighbour(lanelet_id, "right")
    return right is None or not network.is_drivable(right)


def _towards_edge(world: World, corridor: Corridor, braking: float) -> FloatArray:
    """The corridor's reference line, shifted smoothly towards its right bound in the road's
    rightmost lane (the car stops at the road's edge, out of the way), else unchanged."""
    reference = corridor.reference
    if not corridor.lanelet_ids or not _is_road_edge(world, corridor.lanelet_ids[0]):
        return reference
    room = shapely.distance(corridor.right_line, shapely.points(reference))
    free = np.maximum(room - 0.5 * world.ego.width - EDGE_MARGIN, 0.0)
    stations = corridor.stations
    ramp = max(braking, EDGE_RAMP_MIN)
    t = np.clip(stations / ramp, 0.0, 1.0)
    where = world.lane_position
    # From where the ego is now (the line is laid anew each tick), never beyond the edge's offset.
    now = min(max(-where.d, 0.0), float(free[0])) if where is not None else 0.0
    offset = now + (free - now) * (t * t * (3.0 - 2.0 * t))
    tangent = np.gradient(reference, axis=0)
    norm = np.maximum(np.hypot(tangent[:, 0], tangent[:, 1]), 1e-12)
    right = np.column_stack([tangent[:, 1] / norm, -tangent[:, 0] / norm])
    shifted: FloatArray = reference + right * offset[:, None]
    return shifted


def safe_stop_command(world: World, *, deceleration: float = SAFE_STOP_DECELERATION) -> DrivingCommand:
    """SafeStop: brake to a standstill in the current lane (at the road's edge in the rightmost lane),
    else straight on, stopping before every object the path meets; hold it.

    In the lane, zero velocity objectives make the controller brake at ``deceleration`` (the
    corridor runs well beyond the stopping point, so that its end does not demand harder braking);
    virtual stops before the objects in the path (`_stops_for`) make it brake harder where comfort
    would not do, up to the vehicle's limit. A standing car's objective of zero keeps it standing.
    """
    ego = world.ego
    braking = stopping_distance(abs(ego.velocity), deceleration)
    reach = 2.0 * braking + 0.5 * ego.length + SAFE_STOP_TAIL
    where = world.lane_position
    ids = _lane_ids(world, reach)
    if ids is not None and where is not None:
        try:
            corridor = lane_corridor(world.network, ids, start_s=where.s, length=reach)
        except CorridorError:
            corridor = None
        if corridor is not None and corridor.length >= braking + 0.5 * ego.length:
            reference = _towards_edge(world, corridor, braking)
            stops, objects = _stops_for(world, reference, deceleration)
            return CorridorCommand.of(
                left_bound=corridor.left,
                right_bound=corridor.right,
                reference=reference,
                velocities=np.zeros(len(reference)),
                objects=objects,
                stops=stops,
                variant=ManeuverVariant("safe_stop", passing=tuple((o.object_id, "behind") for o in objects)),
                lanelet_ids=corridor.lanelet_ids,
                max_deceleration=deceleration,
            )
    straight = _straight_stop(world, reach, deceleration, "safe_stop")
    stops, objects = _stops_for(world, straight.positions, deceleration)
    distance = braking
    if stops:
        distance = min(braking, max(stops[0].station - 0.5 * ego.length, 0.0))
    return _straight_stop(world, distance, deceleration, "safe_stop")
