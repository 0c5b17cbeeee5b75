"""Driving commands: validation, stations and objectives, derived commands, map corridors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_library.commands import (
    CommandError,
    CorridorCommand,
    ManeuverVariant,
    PredictedObject,
    TrajectoryCommand,
    VirtualStop,
    corridor_command,
)
from scenario_library.commonroad.model import Lanelet
from scenario_library.corridor import lane_corridor
from scenario_library.network import RoadNetwork


def corridor(**kwargs: object) -> CorridorCommand:
    xs = np.array([0.0, 50.0, 100.0])
    return CorridorCommand.of(
        left_bound=np.column_stack([xs, np.full(3, 1.75)]),
        right_bound=np.column_stack([xs, np.full(3, -1.75)]),
        reference=np.column_stack([xs, np.zeros(3)]),
        velocities=np.array([10.0, 20.0, 20.0]),
        **kwargs,  # type: ignore[arg-type]
    )


def test_stations_and_velocity_objectives() -> None:
    command = corridor()
    assert command.length == 100.0
    assert command.stations.tolist() == [0.0, 50.0, 100.0]
    assert command.velocity_at([25.0, 200.0]).tolist() == [15.0, 20.0]
    assert not command.reference.flags.writeable


def test_corridor_end_is_a_virtual_stop_unless_open() -> None:
    stops = corridor(stops=(VirtualStop(60.0, "red light"),)).all_stops()
    assert [(s.station, s.reason) for s in stops] == [(60.0, "red light"), (100.0, "corridor end")]
    assert corridor(open_end=True).all_stops() == ()


def test_acc_flags_select_objects() -> None:
    times = np.array([0.0, 1.0])
    lead = PredictedObject.of(
        3, "car", 4.5, 1.8, times, [[30.0, 0.0], [40.0, 0.0]], [0.0, 0.0], [10.0, 10.0], acc=True
    )
    other = PredictedObject.of(
        4, "car", 4.5, 1.8, times, [[30.0, 3.5], [40.0, 3.5]], [0.0, 0.0], [10.0, 10.0]
    )
    command = corridor(objects=(lead, other))
    assert command.acc_objects == (lead,)
    assert lead.velocity == 10.0 and lead.position.tolist() == [30.0, 0.0]


def test_derive_shares_the_geometry() -> None:
    command = corridor()
    derived = command.derive(variant=ManeuverVariant("change_left", target_lanelets=(2,)))
    assert derived.reference is command.reference
    assert derived.variant.is_lane_change and derived.variant.target_lanelets == (2,)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"velocities": np.array([1.0, 2.0])}, "velocities"),
        ({"velocities": np.array([1.0, -2.0, 1.0])}, "velocities"),
        ({"reference": np.array([[0.0, 0.0]])}, "reference"),
        ({"left_bound": np.array([[0.0, np.nan], [1.0, 1.0]])}, "left_bound"),
        ({"max_deceleration": 0.0}, "max_deceleration"),
    ],
)
def test_invalid_corridors_name_the_field(change: dict[str, object], field: str) -> None:
    xs = np.array([0.0, 50.0, 100.0])
    values: dict[str, object] = {
        "left_bound": np.column_stack([xs, np.full(3, 1.75)]),
        "right_bound": np.column_stack([xs, np.full(3, -1.75)]),
        "reference": np.column_stack([xs, np.zeros(3)]),
        "velocities": np.array([10.0, 20.0, 20.0]),
    }
    values.update(change)
    with pytest.raises(CommandError, match=field):
        CorridorCommand.of(**values)  # type: ignore[arg-type]


def test_trajectory_commands_know_their_direction() -> None:
    forward = TrajectoryCommand.of([[0.0, 0.0], [5.0, 0.0]], [0.0, 0.0], [1.0, 0.0])
    backward = TrajectoryCommand.of([[0.0, 0.0], [-5.0, 0.0]], [0.0, 0.0], [-1.0, 0.0])
    assert not forward.reverse and backward.reverse
    assert backward.length == 5.0
    with pytest.raises(CommandError, match="headings"):
        TrajectoryCommand.of([[0.0, 0.0], [5.0, 0.0]], [0.0], [1.0, 0.0])


def test_predictions_must_move_forward_in_time() -> None:
    with pytest.raises(CommandError, match="object 3"):
        PredictedObject.of(3, "car", 4.5, 1.8, [1.0, 0.5], [[0, 0], [1, 0]], [0, 0], [1, 1])


def test_a_map_corridor_becomes_a_command() -> None:
    network = RoadNetwork({1: Lanelet(1, [[0, 3.5], [100, 3.5]], [[0, 0], [100, 0]], speed_limit=13.9)})
    command = corridor_command(lane_corridor(network, [1], start_s=10.0, length=50.0))
    assert command.length == pytest.approx(50.0)
    assert command.lanelet_ids == (1,)
    assert np.all(command.velocities == 13.9)


def test_of_freezes_copies_and_the_constructor_takes_only_frozen_arrays() -> None:
    reference = np.column_stack([np.array([0.0, 50.0, 100.0]), np.zeros(3)])
    command = CorridorCommand.of(
        reference + np.array([0.0, 1.75]), reference - np.array([0.0, 1.75]), reference, [10.0, 20.0, 20.0]
    )
    assert command.reference is not reference and not command.reference.flags.writeable
    assert not command.velocities.flags.writeable and command.velocities.dtype == np.float64
    rebuilt = CorridorCommand(
        command.left_bound,
        command.right_bound,
        command.reference,
        command.velocities,
        _stations=command.stations,
    )
    assert rebuilt.length == command.length
    with pytest.raises(CommandError, match="reference: needs a read-only float64 array"):
        CorridorCommand(command.left_bound, command.right_bound, reference, command.velocities)
    with pytest.raises(CommandError, match="stations"):
        CorridorCommand(command.left_bound, command.right_bound, command.reference, command.velocities)
    with pytest.raises(CommandError, match="positions: needs a read-only float64 array"):
        TrajectoryCommand([[0.0, 0.0], [5.0, 0.0]], [0.0, 0.0], [1.0, 0.0])  # type: ignore[arg-type]
    times = np.array([0.0, 0.5])
    with pytest.raises(CommandError, match="object 3 times"):
        PredictedObject(3, "car", 4.5, 1.8, times, times, times, times)


def test_derive_changes_only_what_it_is_given() -> None:
    stop = VirtualStop(40.0, "red light")
    command = corridor(stops=(stop,), variant=ManeuverVariant("stop"))
    derived = command.derive(objects=())
    assert derived.stops == (stop,) and derived.variant == ManeuverVariant("stop")
    assert derived.stations is command.stations and derived.left_bound is command.left_bound
    assert command.derive(stops=()).stops == () and command.stops == (stop,)


def test_derived_velocities_are_checked_as_of_checks_them_and_keep_the_geometry() -> None:
    command = corridor()
    slower = command.derive(velocities=np.minimum(command.velocities, 15.0))
    assert slower.velocities.tolist() == [10.0, 15.0, 15.0] and not slower.velocities.flags.writeable
    assert slower.stations is command.stations and slower.reference is command.reference
    with pytest.raises(CommandError, match="velocities: velocity objectives must not be negative"):
        command.derive(velocities=[10.0, -1.0, 5.0])
    with pytest.raises(CommandError, match="velocities: expected shape"):
        command.derive(velocities=[10.0, 5.0])


@pytest.mark.parametrize(
    ("name", "side"),
    [
        ("indicate_left", "left"),
        ("change_left", "left"),
        ("indicate_right", "right"),
        ("change_right", "right"),
        ("follow_lane", None),
        ("approach_gap_left", None),
        ("evade_left", None),
        ("safe_stop", None),
    ],
)
def test_a_maneuver_says_which_turn_signal_it_sets(name: str, side: str | None) -> None:
    assert ManeuverVariant(name).signal == side


@pytest.mark.parametrize("bad", [-1.0, math.nan])
def test_an_occupied_limit_must_be_a_speed(bad: float) -> None:
    command = CorridorCommand.of([[0, 1], [10, 1]], [[0, -1], [10, -1]], [[0, 0], [10, 0]], [5.0, 5.0])
    assert command.occupied_limit == math.inf
    assert command.derive(occupied_limit=7.0).occupied_limit == 7.0
    assert command.derive(occupied_limit=7.0).derive(objects=()).occupied_limit == 7.0
    with pytest.raises(CommandError, match="occupied_limit"):
        command.derive(occupied_limit=bad)
