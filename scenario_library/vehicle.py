"""Kinematic single-track model of the ego vehicle with CommonRoad's vehicle limits.

The state is kept at the rear axle, where the kinematic single-track model is exact; the box used
for collisions and lanelet membership is centred half a wheelbase ahead of it. Within one step the
steering angle is held (after its rate limit) and the acceleration is constant, so the rear axle
moves along a circular arc: straight lines and constant-curvature motion are integrated exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scenario_library.errors import ScenarioLibraryError

__all__ = [
    "BMW_320I",
    "VehicleLimitError",
    "VehicleParameters",
    "VehicleState",
    "state_from_center",
    "step",
]


class VehicleLimitError(ScenarioLibraryError, ValueError):
    """A vehicle parameter set or state that violates the model's own limits."""


@dataclass(frozen=True, slots=True)
class VehicleParameters:
    """Geometry and input limits of the single-track model (SI units)."""

    length: float
    width: float
    wheelbase: float
    steering_min: float
    steering_max: float
    steering_rate_min: float
    steering_rate_max: float
    velocity_min: float
    velocity_max: float
    velocity_switch: float
    acceleration_max: float

    def __post_init__(self) -> None:
        if self.length <= 0 or self.width <= 0 or self.wheelbase <= 0:
            raise VehicleLimitError(f"vehicle dimensions must be positive: {self!r}")
        if not self.steering_min < 0 < self.steering_max:
            raise VehicleLimitError(f"steering range must contain 0: {self!r}")
        if not self.steering_rate_min < 0 < self.steering_rate_max:
            raise VehicleLimitError(f"steering rate range must contain 0: {self!r}")
        if not self.velocity_min <= 0 < self.velocity_max:
            raise VehicleLimitError(f"velocity range must contain 0: {self!r}")
        if self.velocity_switch <= 0 or self.acceleration_max <= 0:
            raise VehicleLimitError(f"switching velocity and a_max must be positive: {self!r}")

    @property
    def max_curvature(self) -> float:
        """Tightest curvature the steering range allows (1/m)."""
        return math.tan(min(self.steering_max, -self.steering_min)) / self.wheelbase

    def acceleration_limits(self, velocity: float) -> tuple[float, float]:
        """Lowest and highest feasible acceleration at ``velocity`` (CommonRoad's constraint).

        Above the switching velocity the engine's power bounds the forward acceleration, which is
        then ``a_max * v_switch / v``; braking is always bounded by ``a_max``.
        """
        low = -self.acceleration_max
        high = self.acceleration_max
        if velocity > self.velocity_switch:
            high = self.acceleration_max * self.velocity_switch / velocity
        if velocity >= self.velocity_max:
            high = 0.0
        if velocity <= self.velocity_min:
            low = 0.0
        return low, high


#: CommonRoad vehicle id 2 (BMW 320i): dimensions, steering and longitudinal limits.
BMW_320I = VehicleParameters(
    length=4.508,
    width=1.610,
    wheelbase=1.1561957064 + 1.4227170936,
    steering_min=-1.066,
    steering_max=1.066,
    steering_rate_min=-0.4,
    steering_rate_max=0.4,
    velocity_min=-13.9,
    velocity_max=50.8,
    velocity_switch=7.319,
    acceleration_max=11.5,
)


@dataclass(frozen=True, slots=True)
class VehicleState:
    """Rear-axle pose, steering angle, signed velocity (negative: reversing), last acceleration."""

    x: float
    y: float
    heading: float
    velocity: float
    steering: float = 0.0
    acceleration: float = 0.0

    def center(self, parameters: VehicleParameters) -> tuple[float, float]:
        """Centre of the vehicle's box, half a wheelbase ahead of the rear axle."""
        half = 0.5 * parameters.wheelbase
        return self.x + half * math.cos(self.heading), self.y + half * math.sin(self.heading)


def state_from_center(
    x: float,
    y: float,
    heading: float,
    velocity: float,
    parameters: VehicleParameters,
) -> VehicleState:
    """The rear-axle state of a vehicle whose box centre is at ``(x, y)``.

    CommonRoad's planning problems give the ego's initial position as the centre of its shape.
    """
    half = 0.5 * parameters.wheelbase
    return VehicleState(x - half * math.cos(heading), y - half * math.sin(heading), heading, velocity)


def _arc(x: float, y: float, heading: float, distance: float, curvature: float) -> tuple[float, float, float]:
    """End pose after ``distance`` (signed) along a circle of ``curvature`` from the given pose."""
    turn = curvature * distance
    if abs(turn) < 1e-9:
        # Second-order series of the arc avoids dividing by a vanishing curvature.
        return (
            x + distance * (math.cos(heading) - 0.5 * turn * math.sin(heading)),
            y + distance * (math.sin(heading) + 0.5 * turn * math.cos(heading)),
            heading + turn,
        )
    end = heading + turn
    return (
        x + (math.sin(end) - math.sin(heading)) / curvature,
        y - (math.cos(end) - math.cos(heading)) / curvature,
        end,
    )


def step(
    state: VehicleState,
    acceleration: float,
    steering_rate: float,
    dt: float,
    parameters: VehicleParameters = BMW_320I,
    reverse: bool = False,
) -> VehicleState:
    """Advance the single-track model by ``dt`` under the inputs, clipped to the vehicle's limits.

    ``reverse`` selects the gear: forward motion never turns into reversing (the vehicle stops at
    zero velocity) and vice versa, so a braking controller cannot make the car roll backwards.
    """
    rate = min(max(steering_rate, parameters.steering_rate_min), parameters.steering_rate_max)
    steering = min(max(state.steering + rate * dt, parameters.steering_min), parameters.steering_max)
    low, high = parameters.acceleration_limits(abs(state.velocity))
    if reverse:
        # Propulsion points backwards: the forward limits apply to the negated acceleration.
        accel = -min(max(-acceleration, low), high)
        v_low, v_high = max(parameters.velocity_min, -parameters.velocity_max), 0.0
    else:
        accel = min(max(acceleration, low), high)
        v_low, v_high = 0.0, parameters.velocity_max
    v0 = min(max(state.velocity, v_low), v_high)
    v1 = v0 + accel * dt
    if v1 < v_low or v1 > v_high:
        bound = v_low if v1 < v_low else v_high
        time_to_bound = (bound - v0) / accel if accel != 0.0 else 0.0
        moving = v0 * time_to_bound + 0.5 * accel * time_to_bound**2
        distance = moving + bound * (dt - time_to_bound)
        v1 = bound
    else:
        distance = v0 * dt + 0.5 * accel * dt * dt
    curvature = math.tan(steering) / parameters.wheelbase
    x, y, heading = _arc(state.x, state.y, state.heading, distance, curvature)
    return VehicleState(x, y, heading, v1, steering, accel)
