"""The tracking controller executes corridor and trajectory commands."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.boxes import box_corners
from scenario_library.commands import (
    CorridorCommand,
    ManeuverVariant,
    PredictedObject,
    TrajectoryCommand,
    VirtualStop,
    corridor_command,
)
from scenario_library.commonroad.model import Lanelet
from scenario_library.corridor import lane_change_corridor
from scenario_library.network import RoadNetwork
from scenario_library.vehicle import BMW_320I, state_from_center, step
from simulation.controller import (
    ACC_IDM,
    TrackingController,
    _interp,
    _Line,
    _point_at,
    _station,
)
from simulation.idm import equilibrium_gap

DT = 0.1


def straight(
    length: float = 2000.0, speed: float = 20.0, open_end: bool = True, stop: float | None = None
) -> CorridorCommand:
    """A straight 3.5 m lane along x, with a virtual stop line at x = ``stop`` if given."""
    xs = np.linspace(0.0, length, 41)
    return CorridorCommand.of(
        left_bound=np.column_stack([xs, np.full_like(xs, 1.75)]),
        right_bound=np.column_stack([xs, np.full_like(xs, -1.75)]),
        reference=np.column_stack([xs, np.zeros_like(xs)]),
        velocities=np.full_like(xs, speed),
        stops=() if stop is None else (VirtualStop(stop, "stop line"),),
        open_end=open_end,
    )


def with_objects(command: CorridorCommand, *objects: PredictedObject) -> CorridorCommand:
    return CorridorCommand.of(
        command.left_bound,
        command.right_bound,
        command.reference,
        command.velocities,
        objects=objects,
        open_end=command.open_end,
    )


def leader(x: float, v: float) -> PredictedObject:
    times = np.arange(0.0, 3.0, 0.5)
    return PredictedObject.of(
        7,
        "car",
        4.5,
        1.8,
        times,
        np.column_stack([x + v * times, np.zeros_like(times)]),
        np.zeros_like(times),
        np.full_like(times, v),
        role="leading",
        acc=True,
    )


def test_speed_objective_is_reached_and_held() -> None:
    controller = TrackingController()
    state = state_from_center(0.0, 0.8, 0.05, 5.0, BMW_320I)
    command = straight(speed=20.0)
    for _ in range(300):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT, reverse=c.reverse)
    assert state.velocity == pytest.approx(20.0, abs=0.05)
    assert state.y == pytest.approx(0.0, abs=0.05)
    assert state.heading == pytest.approx(0.0, abs=0.01)


def _stepped(low_from: float, low_to: float, high: float, low: float) -> CorridorCommand:
    """A straight lane at ``high`` m/s with ``low`` m/s objectives on ``[low_from, low_to]`` (x)."""
    xs = np.linspace(0.0, 1000.0, 201)
    speeds = np.where((xs >= low_from) & (xs <= low_to), low, high)
    return CorridorCommand.of(
        left_bound=np.column_stack([xs, np.full_like(xs, 1.75)]),
        right_bound=np.column_stack([xs, np.full_like(xs, -1.75)]),
        reference=np.column_stack([xs, np.zeros_like(xs)]),
        velocities=speeds,
        open_end=True,
    )


def _drive(command: CorridorCommand, v0: float, seconds: float) -> list[tuple[float, float, float]]:
    """(rear x, front x, speed) each tick of a straight drive from x = 0 at ``v0``."""
    controller = TrackingController()
    state = state_from_center(0.0, 0.0, 0.0, v0, BMW_320I)
    rows = []
    for _ in range(int(seconds / DT)):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT, reverse=c.reverse)
        x = state.x + 0.5 * BMW_320I.wheelbase  # the centre of the box
        rows.append((x - 0.5 * BMW_320I.length, x + 0.5 * BMW_320I.length, state.velocity))
    return rows


@pytest.mark.parametrize("high", [15.0, 25.0, 36.0])
def test_a_lower_objective_ahead_is_reached_by_the_front_in_time(high: float) -> None:
    """The braking curve is fed forward: a proportional loop alone arrives 2 m/s too fast."""
    rows = _drive(_stepped(600.0, 1000.0, high, 8.0), high, 60.0)
    over = max(v - 8.0 for _, front, v in rows if front >= 600.0)
    assert over <= 0.6, "half the speed-limit property's tolerance"


def test_a_limit_is_kept_until_the_rear_has_left_it() -> None:
    rows = _drive(_stepped(0.0, 100.0, 14.0, 8.0), 8.0, 20.0)
    inside = [v for rear, _, v in rows if rear <= 100.0]
    assert inside and max(inside) <= 8.0 + 0.05
    assert rows[-1][2] == pytest.approx(14.0, abs=0.1)


def test_acc_holds_the_idm_gap_to_a_slower_leader() -> None:
    controller = TrackingController()
    state = state_from_center(0.0, 0.0, 0.0, 20.0, BMW_320I)
    lead_x, lead_v = 80.0, 12.0
    for _ in range(900):
        command = with_objects(straight(speed=20.0), leader(lead_x, lead_v))
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT)
        lead_x += lead_v * DT
    gap = lead_x - state.center(BMW_320I)[0] - 0.5 * (BMW_320I.length + 4.5)
    assert state.velocity == pytest.approx(lead_v, abs=0.05)
    assert gap == pytest.approx(equilibrium_gap(lead_v, 20.0, ACC_IDM), rel=0.02)


@pytest.mark.parametrize("v0", [5.0, 14.0, 25.0])
def test_a_virtual_stop_is_not_passed(v0: float) -> None:
    controller = TrackingController()
    stop_at = 120.0
    command = straight(speed=v0, stop=stop_at)
    state = state_from_center(0.0, 0.0, 0.0, v0, BMW_320I)
    for _ in range(600):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT)
        front = state.center(BMW_320I)[0] + 0.5 * BMW_320I.length
        assert front <= stop_at + 1e-9
    assert state.velocity == pytest.approx(0.0, abs=1e-6)
    assert front > stop_at - 3.0


def test_corridor_end_is_a_stop() -> None:
    controller = TrackingController()
    command = straight(length=100.0, speed=15.0, open_end=False)
    state = state_from_center(0.0, 0.0, 0.0, 15.0, BMW_320I)
    for _ in range(400):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT)
    assert state.velocity == pytest.approx(0.0, abs=1e-6)
    assert state.center(BMW_320I)[0] + 0.5 * BMW_320I.length <= 100.0


def three_lanes() -> RoadNetwork:
    lanelets = {}
    for k in range(3):
        lanelets[k + 1] = Lanelet(
            k + 1,
            [[0.0, 3.5 * (k + 1)], [1000.0, 3.5 * (k + 1)]],
            [[0.0, 3.5 * k], [1000.0, 3.5 * k]],
            adjacent_left=k + 2 if k < 2 else None,
            adjacent_left_same_direction=True if k < 2 else None,
            adjacent_right=k if k > 0 else None,
            adjacent_right_same_direction=True if k > 0 else None,
            speed_limit=25.0,
        )
    return RoadNetwork(lanelets)


def test_lane_change_ends_with_the_full_ego_shape_in_the_target_lane() -> None:
    network = three_lanes()
    controller = TrackingController()
    state = state_from_center(50.0, 1.75, 0.0, 20.0, BMW_320I)
    where = network.locate(*state.center(BMW_320I), heading=0.0)
    corridor = lane_change_corridor(network, where, "left", d_max_lane_change=80.0)
    command = corridor_command(corridor, variant=ManeuverVariant("change_left", target_lanelets=(2,)))
    inside = False
    for _ in range(80):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT)
        cx, cy = state.center(BMW_320I)
        ego = shapely.Polygon(box_corners(cx, cy, state.heading, BMW_320I.length, BMW_320I.width))
        assert network.is_covered(ego, [1, 2])
        inside = network.is_covered(ego, [2])
        if inside and abs(state.heading) < 0.02:
            break
    assert inside
    assert cx - 50.0 < 80.0


def test_trajectory_is_followed_backwards_into_a_spot() -> None:
    controller = TrackingController()
    # Reverse along a straight line with a gentle arc: centre poses, negative velocities.
    s = np.linspace(0.0, 12.0, 25)
    heading = 0.0
    positions = np.column_stack([-s, 0.02 * s**2])
    headings = np.full_like(s, heading) - np.arctan(0.04 * s)
    velocities = np.full_like(s, -1.5)
    command = TrajectoryCommand.of(positions, headings, velocities)
    state = state_from_center(0.0, 0.0, 0.0, 0.0, BMW_320I)
    assert command.reverse
    for _ in range(300):
        c = controller.control(state, command, DT)
        assert c.reverse
        state = step(state, c.acceleration, c.steering_rate, DT, reverse=c.reverse)
    cx, cy = state.center(BMW_320I)
    assert state.velocity == pytest.approx(0.0, abs=1e-6)
    assert math.hypot(cx - positions[-1, 0], cy - positions[-1, 1]) < 0.5
    assert state.heading == pytest.approx(headings[-1], abs=0.1)


def test_trajectory_forward_then_stop() -> None:
    controller = TrackingController()
    s = np.linspace(0.0, 15.0, 16)
    command = TrajectoryCommand.of(
        np.column_stack([s, np.zeros_like(s)]), np.zeros_like(s), np.full_like(s, 2.0)
    )
    state = state_from_center(0.0, 0.3, 0.0, 0.0, BMW_320I)
    for _ in range(200):
        c = controller.control(state, command, DT)
        assert not c.reverse
        state = step(state, c.acceleration, c.steering_rate, DT)
    cx, cy = state.center(BMW_320I)
    assert state.velocity == pytest.approx(0.0, abs=1e-6)
    assert cx == pytest.approx(15.0, abs=0.3)
    assert cy == pytest.approx(0.0, abs=0.1)


@given(v0=st.floats(0.0, 30.0), margin=st.floats(0.5, 150.0))
def test_a_reachable_virtual_stop_is_never_passed(v0: float, margin: float) -> None:
    """From any speed, a stop at least the full-braking distance (plus a margin) ahead holds."""
    controller = TrackingController()
    front0 = 0.5 * BMW_320I.length
    distance = v0 * v0 / (2.0 * 8.0) + margin
    stop = front0 + distance
    command = straight(speed=max(v0, 1.0), stop=stop)
    state = state_from_center(0.0, 0.0, 0.0, v0, BMW_320I)
    for _ in range(int(10.0 / DT) + int(distance / max(v0, 1.0) / DT) + 50):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT)
        assert state.center(BMW_320I)[0] + 0.5 * BMW_320I.length <= stop + 1e-9
        if state.velocity == 0.0 and c.acceleration <= 0.0:
            break


def test_a_curve_is_tracked_closely() -> None:
    radius, speed = 50.0, 12.0
    angle = np.linspace(0.0, math.pi, 181)
    centre = np.column_stack([radius * np.sin(angle), radius - radius * np.cos(angle)])
    normal = np.column_stack([-np.sin(angle), np.cos(angle)])
    command = CorridorCommand.of(
        centre + 1.75 * normal, centre - 1.75 * normal, centre, np.full(len(angle), speed), open_end=True
    )
    controller = TrackingController()
    state = state_from_center(0.0, 0.0, 0.0, speed, BMW_320I)
    worst = 0.0
    for k in range(int(math.pi * radius / speed / DT) - 10):
        c = controller.control(state, command, DT)
        state = step(state, c.acceleration, c.steering_rate, DT)
        cx, cy = state.center(BMW_320I)
        if k > 20:
            worst = max(worst, abs(math.hypot(cx, cy - radius) - radius))
    assert worst < 0.1, worst


@given(
    st.lists(st.floats(0.01, 30.0), min_size=1, max_size=12),
    st.lists(st.floats(-40.0, 40.0), min_size=13, max_size=13),
    st.floats(-20.0, 400.0),
)
def test_interpolation_in_plain_floats_is_numpys(steps: list[float], values: list[float], x: float) -> None:
    xp = np.concatenate([[0.0], np.cumsum(steps)])
    fp = np.array(values[: len(xp)])
    for at in (x, float(xp[len(xp) // 2])):
        assert _interp(at, xp.tolist(), fp.tolist()) == float(np.interp(at, xp, fp))


def test_the_line_in_plain_floats_agrees_with_the_array_functions() -> None:
    reference = np.array([[0.0, 0.0], [10.0, 1.0], [25.0, 4.0], [40.0, 4.5]])
    shift = np.array([0.0, 2.0])
    command = CorridorCommand.of(reference + shift, reference - shift, reference, np.full(4, 10.0))
    line = _Line.of(command)
    for station in (-5.0, 0.0, 12.3, 25.0, 60.0):
        assert line.point_at(station) == tuple(_point_at(reference, command.stations, station).tolist())
    for point in ((-3.0, 0.5), (12.0, 3.0), (50.0, 4.0)):
        assert line.station(*point) == _station(reference, command.stations, np.array(point))


def test_the_limit_under_the_ego_caps_the_objective() -> None:
    command = straight(speed=14.0).derive(occupied_limit=8.0)
    rows = _drive(command, 8.0, 10.0)
    assert max(v for _, _, v in rows) <= 8.0 + 0.05
