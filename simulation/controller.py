"""Tracking controller: turns a driving command into acceleration and steering rate for the ego.

Corridor commands stand in for the paper's trajectory planner plus controller: pure pursuit on the
reference line for steering; for speed the lower of a cruise controller towards the velocity
objective (previewed, so the ego slows before a lower objective), IDM following of ACC-flagged
objects and IDM stopping at virtual stop objects, backed by a kinematic bound that never lets the
front pass a stop. Trajectory commands are followed slowly, forward or backward, and end at rest.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from scenario_library.commands import CorridorCommand, DrivingCommand, TrajectoryCommand
from scenario_library.geometry import FloatArray
from scenario_library.vehicle import BMW_320I, VehicleParameters, VehicleState
from simulation.idm import IDMParameters, idm_scalar

__all__ = [
    "ACC_IDM",
    "STOP_IDM",
    "Control",
    "ControllerParameters",
    "TrackingController",
]


@dataclass(frozen=True, slots=True)
class Control:
    """Inputs to the single-track model for one step."""

    acceleration: float
    steering_rate: float
    reverse: bool = False


#: Car following in ACC: IDM with a comfortable 2 m/s^2 / 3 m/s^2 and a 2 m standstill gap.
ACC_IDM = IDMParameters(acceleration=2.0, deceleration=3.0, min_gap=2.0)
#: Approaching a virtual stop: IDM towards a standing object half a metre beyond the stop.
STOP_IDM = IDMParameters(acceleration=2.0, deceleration=3.0, min_gap=0.5)


@dataclass(frozen=True, slots=True)
class ControllerParameters:
    """Gains and margins of the tracking controller."""

    lookahead_time: float = 0.9
    lookahead_min: float = 4.0
    lookahead_max: float = 40.0
    speed_gain: float = 1.5
    comfort_acceleration: float = 2.0
    preview_share: float = 0.75
    acc: IDMParameters = ACC_IDM
    stop: IDMParameters = STOP_IDM
    stop_margin: float = 0.3
    parking_lookahead: float = 3.0
    parking_speed_gain: float = 1.0


#: Up to this many points, a line's stations are found in plain floats rather than numpy.
_FEW_POINTS = 48


class TrackingController:
    """Executes corridor and trajectory commands on the kinematic single-track model."""

    def __init__(
        self,
        vehicle: VehicleParameters = BMW_320I,
        parameters: ControllerParameters = ControllerParameters(),
    ) -> None:
        self.vehicle = vehicle
        self.parameters = parameters
        self._line: _Line | None = None

    def control(self, state: VehicleState, command: DrivingCommand, dt: float) -> Control:
        """The inputs that track ``command`` from ``state`` over the next step of ``dt``."""
        if isinstance(command, CorridorCommand):
            return self._corridor(state, command, dt)
        if isinstance(command, TrajectoryCommand):
            return self._trajectory(state, command, dt)
        raise TypeError(f"not a driving command: {type(command).__name__}")

    # --- steering -------------------------------------------------------------------------

    def _steer_towards(
        self,
        state: VehicleState,
        target: FloatArray | tuple[float, float],
        lookahead: float,
        backwards: bool,
        dt: float,
    ) -> float:
        """Steering rate for pure pursuit of ``target`` from the rear axle."""
        direction = state.heading + (math.pi if backwards else 0.0)
        alpha = math.atan2(target[1] - state.y, target[0] - state.x) - direction
        alpha = math.atan2(math.sin(alpha), math.cos(alpha))
        curvature = 2.0 * math.sin(alpha) / max(lookahead, 1e-3)
        if backwards:
            curvature = -curvature
        wanted = math.atan(curvature * self.vehicle.wheelbase)
        wanted = min(max(wanted, self.vehicle.steering_min), self.vehicle.steering_max)
        rate = (wanted - state.steering) / dt
        return min(max(rate, self.vehicle.steering_rate_min), self.vehicle.steering_rate_max)

    # --- corridor commands ----------------------------------------------------------------

    def _corridor(self, state: VehicleState, command: CorridorCommand, dt: float) -> Control:
        p = self.parameters
        line = self._line_of(command)
        v = max(state.velocity, 0.0)
        station_rear = line.station(state.x, state.y)
        lookahead = min(max(p.lookahead_time * v, p.lookahead_min), p.lookahead_max)
        target = line.point_at(station_rear + lookahead)
        steering_rate = self._steer_towards(state, target, lookahead, False, dt)
        half_length = 0.5 * self.vehicle.length
        station_center = station_rear + 0.5 * self.vehicle.wheelbase
        station_front = station_center + half_length
        objective = min(
            line.lowest_velocity(station_center - half_length, station_front), command.occupied_limit
        )
        acceleration = self._cruise(v, station_front, objective, line, command.max_deceleration)
        for obj in command.acc_objects:
            position = obj.position
            obj_station = line.station(float(position[0]), float(position[1]))
            gap = obj_station - station_center - 0.5 * (self.vehicle.length + obj.length)
            if obj_station < station_center:
                continue
            follow = idm_scalar(v, max(objective, 0.1), gap, obj.velocity, p.acc)
            acceleration = min(acceleration, follow)
        for stop in command.all_stops():
            gap = stop.station - station_front - p.stop_margin
            if gap < -1.0:
                continue
            acceleration = min(acceleration, self._stop_acceleration(v, gap, command))
        return Control(acceleration, steering_rate, reverse=False)

    def _line_of(self, command: CorridorCommand) -> _Line:
        """The command's reference line in plain floats, rebuilt only when the line changes.

        Behaviors hand over a new command every tick but keep a corridor's (frozen) arrays, so
        the same line is looked up many ticks in a row.
        """
        line = self._line
        if line is None or not line.belongs_to(command):
            line = _Line.of(command)
            self._line = line
        return line

    def _cruise(
        self, v: float, station_front: float, objective: float, line: _Line, max_deceleration: float
    ) -> float:
        """Speed control towards the objective, previewing lower objectives ahead.

        A lower objective ahead is approached along the braking curve of ``preview_share`` of the
        command's deceleration, with that deceleration fed forward: a proportional loop alone
        trails the curve by ``deceleration / speed_gain`` (2 m/s at 3 m/s^2) and would reach the
        lower limit that much too fast; the rest of the deceleration is left for correction.
        """
        p = self.parameters
        wanted = objective
        # Objectives ahead of the front, each as the speed from which it is reachable braking.
        stations, speeds = line.stations, line.speeds
        deceleration = p.preview_share * max_deceleration
        braking = 2.0 * deceleration
        feed_forward = 0.0
        for k in range(bisect.bisect_right(stations, station_front), len(stations)):
            reachable = math.sqrt(speeds[k] * speeds[k] + braking * (stations[k] - station_front))
            if reachable < wanted:
                wanted = reachable
                feed_forward = -deceleration
        accel = p.speed_gain * (wanted - v) + feed_forward
        return min(max(accel, -max_deceleration), p.comfort_acceleration)

    def _stop_acceleration(self, v: float, gap: float, command: CorridorCommand) -> float:
        """Braking for a virtual stop ``gap`` metres ahead of the front (minus a margin)."""
        follow = idm_scalar(v, max(v, 0.1) + 50.0, max(gap, 1e-3), 0.0, self.parameters.stop)
        # IDM shapes the approach within the command's deceleration; only the kinematic bound, which
        # keeps the front from passing the stop, may brake harder.
        follow = max(follow, -command.max_deceleration)
        return min(follow, self._braking_to(v, gap, 0.5, command))

    def _braking_to(self, speed: float, distance: float, share: float, command: DrivingCommand) -> float:
        """Deceleration (as a negative acceleration) that stops within ``distance``.

        Applied only once it exceeds ``share`` of the command's comfortable deceleration, so that a
        far-away stop does not slow the vehicle early; at the stop itself: full braking.
        """
        if distance <= 0.02:
            return -self.vehicle.acceleration_max
        needed = speed * speed / (2.0 * distance)
        if needed > share * command.max_deceleration:
            return -needed
        return math.inf

    # --- trajectory commands --------------------------------------------------------------

    def _trajectory(self, state: VehicleState, command: TrajectoryCommand, dt: float) -> Control:
        p = self.parameters
        half = 0.5 * self.vehicle.wheelbase
        center = np.array(
            [state.x + half * math.cos(state.heading), state.y + half * math.sin(state.heading)]
        )
        station = _station(command.positions, command.stations, center)
        station = min(max(station, 0.0), command.length)
        v_ref = float(np.interp(station, command.stations, command.velocities))
        if abs(v_ref) < 1e-6:
            later = command.velocities[command.stations > station]
            nonzero = later[np.abs(later) > 1e-6]
            v_ref = float(nonzero[0]) * 1e-3 if len(nonzero) else 0.0
        backwards = v_ref < 0 or (v_ref == 0 and state.velocity < 0)
        moving_back = state.velocity < -0.05
        moving_fwd = state.velocity > 0.05
        if (backwards and moving_fwd) or (not backwards and moving_back):
            # Change gear only at standstill: brake in the current gear first.
            current_back = moving_back
            return Control(
                -command.max_deceleration if not current_back else command.max_deceleration,
                0.0,
                reverse=current_back,
            )
        remaining = command.length - station
        speed = min(abs(v_ref), math.sqrt(2.0 * command.max_deceleration * max(remaining, 0.0)))
        magnitude = min(
            max(p.parking_speed_gain * (speed - abs(state.velocity)), -command.max_deceleration),
            p.comfort_acceleration,
        )
        magnitude = min(magnitude, self._braking_to(abs(state.velocity), remaining, 0.3, command))
        # Pure pursuit for the reference point that leads the motion: rear axle forward, and
        # the rear axle driving backwards too (the target then lies behind the car).
        lookahead = p.parking_lookahead
        target_center = _point_at(command.positions, command.stations, station + lookahead)
        heading_there = float(np.interp(station + lookahead, command.stations, np.unwrap(command.headings)))
        target = target_center - half * np.array([math.cos(heading_there), math.sin(heading_there)])
        rear = np.array([state.x, state.y])
        distance = float(np.hypot(*(target - rear)))
        steering_rate = self._steer_towards(state, target, max(distance, 0.5), backwards, dt)
        acceleration = -magnitude if backwards else magnitude
        return Control(acceleration, steering_rate, reverse=backwards)


@dataclass(frozen=True, slots=True, eq=False)
class _Line:
    """A corridor's reference line, its arc lengths and velocity objectives as plain floats.

    ``reference``, ``velocities`` and ``station_array`` are the command's own arrays, kept to
    recognise the line and for lines too long for plain floats.
    """

    reference: FloatArray
    velocities: FloatArray
    station_array: FloatArray
    stations: list[float]
    speeds: list[float]
    xs: list[float]
    ys: list[float]
    #: `_segments` of the line.
    segments: list[tuple[float, float, float, float, float, float]]
    #: Unit direction of the last segment, along which the line extends beyond its end.
    tangent: tuple[float, float]

    @staticmethod
    def of(command: CorridorCommand) -> _Line:
        """The line of a corridor command."""
        reference = command.reference
        xs, ys = reference[:, 0].tolist(), reference[:, 1].tolist()
        last = reference[-1] - reference[-2]
        tangent = last / max(float(np.hypot(*last)), 1e-12)
        return _Line(
            reference,
            command.velocities,
            command.stations,
            command.stations.tolist(),
            command.velocities.tolist(),
            xs,
            ys,
            _segments(xs, ys),
            (float(tangent[0]), float(tangent[1])),
        )

    def belongs_to(self, command: CorridorCommand) -> bool:
        """Whether this is the line of ``command`` (its arrays are frozen: identity suffices)."""
        return self.reference is command.reference and self.velocities is command.velocities

    def station(self, px: float, py: float) -> float:
        """`_station` of a point: the arc length of its foot, extending the first and last segments."""
        if len(self.xs) > _FEW_POINTS:
            return _station(self.reference, self.station_array, np.array([px, py]))
        return _station_on(self.segments, self.stations, px, py)

    def point_at(self, station: float) -> tuple[float, float]:
        """`_point_at`: the point at an arc length, extending the last segment beyond the end."""
        stations = self.stations
        if station <= stations[-1]:
            return _interp(station, stations, self.xs), _interp(station, stations, self.ys)
        beyond = station - stations[-1]
        return self.xs[-1] + self.tangent[0] * beyond, self.ys[-1] + self.tangent[1] * beyond

    def lowest_velocity(self, start: float, end: float) -> float:
        """The lowest velocity objective of the points around the vehicle, ``start`` (rear) to
        ``end`` (front), the points just outside included: the speed-limit metric takes the lowest
        limit the ego overlaps, so a limit is kept until the rear has left it, and a rise between
        two points (a lanelet of a higher limit beginning) is not driven into early."""
        stations, speeds = self.stations, self.speeds
        first = max(bisect.bisect_right(stations, start) - 1, 0)
        last = min(bisect.bisect_left(stations, end), len(stations) - 1)
        return min(speeds[first : last + 1])


def _interp(x: float, xp: list[float], fp: list[float]) -> float:
    """``np.interp`` of one value on increasing ``xp``, in plain floats with numpy's arithmetic."""
    if x >= xp[-1]:
        return fp[-1]
    if x < xp[0]:
        return fp[0]
    j = bisect.bisect_right(xp, x) - 1
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


def _point_at(line: FloatArray, stations: FloatArray, station: float) -> FloatArray:
    """Point at arc length ``station``, extending the last segment beyond the line's end."""
    if station <= stations[-1]:
        x = float(np.interp(station, stations, line[:, 0]))
        y = float(np.interp(station, stations, line[:, 1]))
        return np.array([x, y])
    tangent = line[-1] - line[-2]
    tangent = tangent / max(float(np.hypot(*tangent)), 1e-12)
    result: FloatArray = line[-1] + tangent * (station - stations[-1])
    return result


def _station(line: FloatArray, stations: FloatArray, point: FloatArray) -> float:
    """Arc length of the point's foot on ``line``, extending the first and last segments."""
    if len(line) <= _FEW_POINTS:
        segments = _segments(line[:, 0].tolist(), line[:, 1].tolist())
        return _station_on(segments, stations.tolist(), float(point[0]), float(point[1]))
    start = line[:-1]
    delta = line[1:] - start
    length2 = np.maximum(np.einsum("ij,ij->i", delta, delta), 1e-12)
    rel = point - start
    t = np.einsum("ij,ij->i", rel, delta) / length2
    clipped = np.minimum(np.maximum(t, 0.0), 1.0)
    foot = rel - clipped[:, None] * delta
    k = int(np.argmin(np.einsum("ij,ij->i", foot, foot)))
    along = float(t[k]) if (k == 0 and t[k] < 0) or (k == len(t) - 1 and t[k] > 1) else float(clipped[k])
    return float(stations[k]) + along * math.sqrt(float(length2[k]))


def _segments(xs: list[float], ys: list[float]) -> list[tuple[float, float, float, float, float, float]]:
    """Per segment of a polyline: start, direction, squared length (at least 1e-12) and length."""
    segments = []
    for k in range(len(xs) - 1):
        dx, dy = xs[k + 1] - xs[k], ys[k + 1] - ys[k]
        length2 = max(dx * dx + dy * dy, 1e-12)
        segments.append((xs[k], ys[k], dx, dy, length2, math.sqrt(length2)))
    return segments


def _station_on(
    segments: list[tuple[float, float, float, float, float, float]],
    stations: list[float],
    px: float,
    py: float,
) -> float:
    """`_station` on a short polyline given by its `_segments`, in plain floats."""
    best, best_station = math.inf, 0.0
    last = len(segments) - 1
    for k, (ax, ay, dx, dy, length2, length) in enumerate(segments):
        t = ((px - ax) * dx + (py - ay) * dy) / length2
        clipped = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        fx, fy = px - ax - clipped * dx, py - ay - clipped * dy
        dist2 = fx * fx + fy * fy
        if dist2 < best:
            along = t if (k == 0 and t < 0) or (k == last and t > 1) else clipped
            best, best_station = dist2, stations[k] + along * length
    return best_station
