"""A planned parking path: legs between gear changes, their speed profiles and driving commands.

The tracking controller finds its place on a trajectory by projecting onto it, which is ambiguous
where a path doubles back at a cusp. So the path is handed out one leg at a time: a leg is driven
in one direction and ends at rest (at a cusp or at the goal); the next leg starts from there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from behaviors.planning.pose import Pose, wrap_angle
from behaviors.planning.reeds_shepp import Samples
from scenario_library.commands import ManeuverVariant, TrajectoryCommand
from scenario_library.vehicle import BMW_320I

FloatArray = npt.NDArray[np.float64]

__all__ = ["Leg", "ParkingPath", "SpeedProfile"]

_MIN_SPACING = 1e-6
"""Consecutive poses closer than this (m) are merged (the command needs distinct poses)."""

_STANDING_LENGTH = 0.01
"""Length (m) of the stub a standing path needs (a trajectory has two distinct poses)."""


@dataclass(frozen=True, slots=True)
class SpeedProfile:
    """Slow speeds for unstructured areas: start creeping, ramp up, end each leg at rest.

    Where the curvature jumps the steering actuator needs ``steering change / steering_rate``
    seconds to follow; the vehicle passes such a point slowly enough to cover at most ``lag``
    metres meanwhile (never slower than ``kink_min``), so that it stays on the path.
    """

    forward: float = 1.5
    reverse: float = 0.8
    creep: float = 0.4
    acceleration: float = 0.5
    deceleration: float = 0.5
    kink_speed: float = 0.6
    kink_min: float = 0.15
    lag: float = 0.3
    steering_rate: float = BMW_320I.steering_rate_max
    wheelbase: float = BMW_320I.wheelbase

    def velocities(self, stations: FloatArray, curvatures: FloatArray, direction: int) -> FloatArray:
        """Signed velocities at ``stations`` of a leg with the path's ``curvatures`` there."""
        length = float(stations[-1])
        top = self.forward if direction > 0 else self.reverse
        v = np.minimum(top, np.sqrt(self.creep**2 + 2.0 * self.acceleration * stations))
        v = np.minimum(v, np.sqrt(2.0 * self.deceleration * np.maximum(length - stations, 0.0)))
        steering = np.arctan(curvatures * self.wheelbase)
        for i in np.nonzero(np.abs(np.diff(steering)) > 1e-3)[0]:
            duration = abs(float(steering[i + 1] - steering[i])) / self.steering_rate
            slow = min(max(self.lag / duration, self.kink_min), self.kink_speed)
            first, last = float(stations[i]), float(stations[i]) + slow * duration
            gap = np.maximum(np.maximum(first - stations, stations - last), 0.0)
            v = np.minimum(v, np.sqrt(slow**2 + 2.0 * self.deceleration * gap))
        v[-1] = 0.0
        result: FloatArray = direction * v
        return result


@dataclass(frozen=True, slots=True, eq=False)
class Leg:
    """A stretch driven in one direction: box-centre poses, stations and signed velocities."""

    positions: FloatArray
    headings: FloatArray
    curvatures: FloatArray
    velocities: FloatArray
    stations: FloatArray
    direction: int

    def __post_init__(self) -> None:
        for name in ("positions", "headings", "curvatures", "velocities", "stations"):
            array = np.array(getattr(self, name), dtype=np.float64)
            array.flags.writeable = False
            object.__setattr__(self, name, array)

    @property
    def length(self) -> float:
        """Length of the leg (m)."""
        return float(self.stations[-1])

    @property
    def end(self) -> Pose:
        """The pose the leg ends in, at rest."""
        return Pose(float(self.positions[-1, 0]), float(self.positions[-1, 1]), float(self.headings[-1]))

    def locate(self, x: float, y: float) -> tuple[int, float, float]:
        """Nearest segment index, station of the foot point and distance (m) of a point."""
        a = self.positions[:-1]
        d = self.positions[1:] - a
        length2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        rel = np.array([x, y]) - a
        t = np.clip(np.einsum("ij,ij->i", rel, d) / length2, 0.0, 1.0)
        foot = a + t[:, None] * d
        dist = np.hypot(*(np.array([x, y]) - foot).T)
        k = int(np.argmin(dist))
        return k, float(self.stations[k] + t[k] * math.sqrt(length2[k])), float(dist[k])


@dataclass(frozen=True, slots=True, eq=False)
class ParkingPath:
    """A feasible path as legs of box-centre poses; ``goal`` is where the last leg ends."""

    legs: tuple[Leg, ...]
    goal: Pose
    variant: str

    @staticmethod
    def from_samples(
        samples: Samples, offset: float, profile: SpeedProfile, goal: Pose, variant: str
    ) -> ParkingPath:
        """Rear-axle samples turned into box-centre legs, split where the direction changes."""
        cx = samples.x + offset * np.cos(samples.heading)
        cy = samples.y + offset * np.sin(samples.heading)
        direction = samples.direction
        starts = [0, *(int(i) - 1 for i in np.nonzero(direction[1:] != direction[:-1])[0] + 1)]
        ends = [*starts[1:], len(samples) - 1]
        legs: list[Leg] = []
        for a, b in zip(starts, ends, strict=True):
            if b <= a:
                continue
            pos = np.column_stack([cx[a : b + 1], cy[a : b + 1]])
            head = samples.heading[a : b + 1]
            curv = samples.curvature[a : b + 1].copy()
            curv[0] = curv[min(1, len(curv) - 1)]
            steps = np.hypot(*np.diff(pos, axis=0).T)
            keep = np.concatenate([[True], steps > _MIN_SPACING])
            pos, head, curv = pos[keep], head[keep], curv[keep]
            if len(pos) < 2:
                continue
            stations = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pos, axis=0).T))])
            sign = int(direction[b])
            legs.append(Leg(pos, head, curv, profile.velocities(stations, curv, sign), stations, sign))
        if not legs:
            start = Pose(float(cx[0]), float(cy[0]), float(samples.heading[0]))
            return ParkingPath.standing(start, goal, variant)
        return ParkingPath(tuple(legs), goal, variant)

    @staticmethod
    def standing(pose: Pose, goal: Pose, variant: str) -> ParkingPath:
        """A path that keeps the vehicle at rest at ``pose`` (there is nothing left to drive)."""
        there = pose.ahead(_STANDING_LENGTH)
        leg = Leg(
            positions=np.array([[pose.x, pose.y], [there.x, there.y]]),
            headings=np.array([pose.heading, pose.heading]),
            curvatures=np.zeros(2),
            velocities=np.zeros(2),
            stations=np.array([0.0, _STANDING_LENGTH]),
            direction=1,
        )
        return ParkingPath((leg,), goal, variant)

    @property
    def length(self) -> float:
        """Total driven distance (m)."""
        return sum(leg.length for leg in self.legs)

    @property
    def cusps(self) -> int:
        """Number of gear changes."""
        return max(0, len(self.legs) - 1)

    @property
    def reverse(self) -> bool:
        """Whether any leg is driven backwards."""
        return any(leg.direction < 0 for leg in self.legs)

    def end_error(self) -> tuple[float, float]:
        """Position (m) and heading (rad) error of the path's end against the goal."""
        end = self.legs[-1].end
        return end.distance_to(self.goal), abs(wrap_angle(end.heading - self.goal.heading))

    def command(self, leg: int, x: float, y: float, keep_behind: int = 3) -> TrajectoryCommand:
        """The rest of leg ``leg`` seen from a box centre at ``(x, y)``, ending at rest."""
        current = self.legs[leg]
        k, _, _ = current.locate(x, y)
        first = max(0, min(k - keep_behind, len(current.positions) - 2))
        return TrajectoryCommand.of(
            positions=current.positions[first:],
            headings=current.headings[first:],
            velocities=current.velocities[first:],
            variant=ManeuverVariant(self.variant),
        )
