"""The single-track model against closed-form motion, and its limits."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.vehicle import (
    BMW_320I,
    VehicleLimitError,
    VehicleParameters,
    VehicleState,
    state_from_center,
    step,
)


def drive(
    state: VehicleState, acceleration: float, rate: float, steps: int, dt: float = 0.1, reverse: bool = False
) -> VehicleState:
    for _ in range(steps):
        state = step(state, acceleration, rate, dt, reverse=reverse)
    return state


def test_parameters_are_the_commonroad_bmw_320i() -> None:
    assert (BMW_320I.length, BMW_320I.width) == (4.508, 1.61)
    assert BMW_320I.wheelbase == pytest.approx(2.578912800)
    assert BMW_320I.velocity_switch == pytest.approx(7.319)


@given(
    v0=st.floats(0.0, 30.0),
    a=st.floats(-1.0, 1.0),
    heading=st.floats(-math.pi, math.pi),
)
def test_straight_line_matches_closed_form(v0: float, a: float, heading: float) -> None:
    start = VehicleState(1.0, -2.0, heading, v0)
    end = drive(start, a, 0.0, 30)
    t = 3.0
    stop = v0 / -a if a < 0 else math.inf
    if stop < t:
        distance, v = v0 * stop + 0.5 * a * stop * stop, 0.0
    else:
        distance, v = v0 * t + 0.5 * a * t * t, v0 + a * t
    assert end.velocity == pytest.approx(v, abs=1e-9)
    assert end.x == pytest.approx(1.0 + distance * math.cos(heading), abs=1e-9)
    assert end.y == pytest.approx(-2.0 + distance * math.sin(heading), abs=1e-9)
    assert end.heading == pytest.approx(heading, abs=1e-12)


@given(v=st.floats(1.0, 20.0), steering=st.floats(-0.5, 0.5).filter(lambda s: abs(s) > 1e-3))
def test_constant_curvature_matches_a_circle(v: float, steering: float) -> None:
    start = VehicleState(0.0, 0.0, 0.3, v, steering=steering)
    end = drive(start, 0.0, 0.0, 50)
    curvature = math.tan(steering) / BMW_320I.wheelbase
    heading = 0.3 + curvature * v * 5.0
    cx, cy = -math.sin(0.3) / curvature, math.cos(0.3) / curvature
    assert end.heading == pytest.approx(heading, abs=1e-9)
    assert end.x == pytest.approx(cx + math.sin(heading) / curvature, abs=1e-7)
    assert end.y == pytest.approx(cy - math.cos(heading) / curvature, abs=1e-7)


@given(
    a=st.floats(-50.0, 50.0),
    rate=st.floats(-5.0, 5.0),
    v0=st.floats(0.0, 50.0),
    steering=st.floats(-1.0, 1.0),
)
def test_limits_are_respected(a: float, rate: float, v0: float, steering: float) -> None:
    state = VehicleState(0.0, 0.0, 0.0, v0, steering=steering)
    nxt = step(state, a, rate, 0.1)
    low, high = BMW_320I.acceleration_limits(v0)
    assert low - 1e-9 <= nxt.acceleration <= high + 1e-9
    assert abs(nxt.steering - steering) <= 0.4 * 0.1 + 1e-12
    assert BMW_320I.steering_min <= nxt.steering <= BMW_320I.steering_max
    assert 0.0 <= nxt.velocity <= BMW_320I.velocity_max


def test_acceleration_is_reduced_above_the_switching_velocity() -> None:
    low, high = BMW_320I.acceleration_limits(2 * BMW_320I.velocity_switch)
    assert high == pytest.approx(BMW_320I.acceleration_max / 2)
    assert low == -BMW_320I.acceleration_max


def test_braking_stops_and_never_reverses() -> None:
    end = drive(VehicleState(0.0, 0.0, 0.0, 2.0), -5.0, 0.0, 20)
    assert end.velocity == 0.0
    assert end.x == pytest.approx(2.0 * 2.0 / (2 * 5.0))


def test_reverse_gear_drives_backwards_within_limits() -> None:
    end = drive(VehicleState(0.0, 0.0, 0.0, 0.0), -1.0, 0.0, 20, reverse=True)
    assert end.velocity == pytest.approx(-2.0)
    assert end.x == pytest.approx(-2.0)


def test_center_and_rear_axle_round_trip() -> None:
    state = state_from_center(10.0, 5.0, 1.0, 3.0, BMW_320I)
    assert state.center(BMW_320I) == pytest.approx((10.0, 5.0))


def test_invalid_parameters_are_rejected() -> None:
    with pytest.raises(VehicleLimitError, match="dimensions"):
        VehicleParameters(0.0, 1.0, 1.0, -1, 1, -1, 1, -1, 1, 1, 1)
