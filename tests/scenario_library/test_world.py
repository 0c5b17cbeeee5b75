"""The environment model: ego, objects with constant-velocity prediction, map and route."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely

from scenario_library.world import EgoState, Objects, TurnSignal


def objects() -> Objects:
    return Objects(
        ids=np.array([4, 9]),
        kinds=("agent", "static"),
        obstacle_types=("car", "parkedVehicle"),
        x=np.array([10.0, 50.0]),
        y=np.array([0.0, 3.5]),
        heading=np.array([math.pi / 2, 0.0]),
        velocity=np.array([2.0, 0.0]),
        length=np.array([4.5, 4.0]),
        width=np.array([1.8, 1.7]),
    )


def test_constant_velocity_prediction() -> None:
    predicted = objects().predict(horizon=2.0, step=0.5)
    assert predicted.shape == (2, 5, 2)
    assert predicted[0, -1].tolist() == pytest.approx([10.0, 4.0])
    assert predicted[1, -1].tolist() == pytest.approx([50.0, 3.5])


def test_one_object_becomes_a_command_object() -> None:
    obj = objects().predicted(0, acc=True, horizon=1.0, step=0.5)
    assert obj.object_id == 4 and obj.acc and obj.role == "leading"
    assert obj.times.tolist() == [0.0, 0.5, 1.0]
    assert obj.positions[-1].tolist() == pytest.approx([10.0, 2.0])


def test_objects_inside_an_area() -> None:
    area = shapely.box(0.0, -2.0, 20.0, 2.0)
    assert objects().inside(area).tolist() == [True, False]
    assert Objects.empty().inside(area).tolist() == []


def test_lookup_by_id() -> None:
    assert objects()[objects().index_of(9)].obstacle_type == "parkedVehicle"
    with pytest.raises(KeyError, match="17"):
        objects().index_of(17)


def test_ego_polygon_is_its_box() -> None:
    ego = EgoState(1.0, 2.0, 0.3, 5.0, length=4.0, width=2.0)
    assert ego.polygon().area == pytest.approx(8.0)
    assert ego.polygon().centroid.coords[0] == pytest.approx((1.0, 2.0))


@dataclasses.dataclass
class _Counter:
    seen: int = 0


def test_a_slot_is_one_typed_instance_per_world_and_tick() -> None:
    from tests.behaviors.planning.emergency_worlds import straight_road, world

    w = world(straight_road(1), (10.0, 1.75, 0.0, 5.0), [])
    w.slot(_Counter).seen += 1
    w.slot(_Counter).seen += 1
    assert w.slot(_Counter).seen == 2
    derived = dataclasses.replace(w, time=w.time + 0.1)
    assert derived.slot(_Counter).seen == 0, "a derived world starts with slots of its own"


def test_the_ego_outline_is_built_from_its_values_and_the_state_stays_immutable() -> None:
    ego = EgoState(1.0, 2.0, 0.3, 4.0)
    assert ego.polygon() is EgoState(1.0, 2.0, 0.3, 4.0).polygon()
    with pytest.raises(dataclasses.FrozenInstanceError):
        ego.x = 3.0  # type: ignore[misc]


def test_the_turn_signal_counts_how_long_it_has_flashed_on_one_side() -> None:
    on = TurnSignal().after("left", 0.1).after("left", 0.1)
    assert on.side == "left" and on.duration == pytest.approx(0.2)
    assert on.time_on("left") == pytest.approx(0.2) and on.time_on("right") == 0.0
    assert on.after("right", 0.1) == TurnSignal("right", 0.1)  # the other side starts afresh
    assert on.after(None, 0.1) == TurnSignal() and TurnSignal().time_on("left") == 0.0


def test_the_ego_lanelets_are_those_its_outline_overlaps_looked_up_once() -> None:
    from tests.behaviors.planning.emergency_worlds import straight_road, world

    w = world(straight_road(2), (10.0, 3.5, 0.0, 5.0), [])  # on the line between the two lanes
    found = w.ego_lanelets()
    assert found == w.network.lanelets_intersecting(w.ego.polygon())
    assert len(found) == 2
    assert w.ego_lanelets() is found
