"""Oracle: ``commonroad-io`` reads every shared file to the same content as our reader.

Both sides are reduced to plain values (floats, tuples, sets) and compared to 1e-9. Where the two
readers legitimately differ, the test says why: ``commonroad-io`` fills absent initial-state
quantities with 0.0, gives 2018b speed limits one sign per lanelet under fresh ids, keeps a
reference to an undefined sign (ours drops it with a warning), knows no sign ids outside the file's
country (and maps a maximum-speed sign to the country's own id), reports every sign as not virtual
with an invented position, resets the yaw rate and slip angle of a planning problem's initial state
to 0.0, and (from 2025 on) keeps no offset of an obstacle's rectangle or circle from its
reference point.
"""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from scenario_library.commonroad import (
    Circle,
    Interval,
    LaneletSet,
    Polygon,
    Rectangle,
    Scenario,
    ScenarioFormatError,
    ShapeGroup,
    State,
    read,
)
from scenario_library.commonroad.model import MAX_SPEED_SIGN_IDS

from .support import shared_file_params

commonroad_reader = pytest.importorskip(
    "commonroad.common.file_reader", reason="commonroad-io (test extra) is not installed"
)

TOLERANCE = 1e-9


@pytest.fixture(autouse=True)
def _quiet_commonroad_io() -> Iterator[None]:
    logging.disable(logging.CRITICAL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield
    logging.disable(logging.NOTSET)


# --- reduction to plain values ------------------------------------------------------------


def _enum(value: Any) -> Any:
    return getattr(value, "value", value)


def _number(value: Any) -> Any:
    if isinstance(value, Interval) or (hasattr(value, "start") and hasattr(value, "end")):
        return ("interval", float(value.start), float(value.end))
    return float(value)


def _ours_shape(shape: Any) -> Any:
    if isinstance(shape, Rectangle):
        return ("rect", shape.length, shape.width, *shape.center, shape.orientation)
    if isinstance(shape, Circle):
        return ("circle", shape.radius, *shape.center)
    if isinstance(shape, Polygon):
        return ("polygon", _open_ring(shape.vertices))
    if isinstance(shape, ShapeGroup):
        return ("group", tuple(_ours_shape(s) for s in shape.shapes))
    raise AssertionError(f"unexpected shape {shape!r}")


def _open_ring(vertices: Any) -> np.ndarray:
    array = np.asarray(vertices, dtype=float)[:, :2]
    if len(array) > 1 and np.allclose(array[0], array[-1]):
        array = array[:-1]
    return array


def _theirs_occupancy(shape: Any) -> Any:
    name = type(shape).__name__
    if name == "RectOccupancy":
        center = shape.rect_center
        return ("rect", shape.length, shape.width, center.x, center.y, shape.orientation)
    if name == "CircleOccupancy":
        center = shape.circle_center
        return ("circle", shape.radius, center.x, center.y)
    if name == "PolygonOccupancy":
        return ("polygon", _open_ring(shape.vertices))
    if name in ("OccupancyGroup", "ShapeGroup"):
        parts = getattr(shape, "occupancies", None) or getattr(shape, "shapes", ())
        return ("group", tuple(_theirs_occupancy(s) for s in parts))
    if name == "Rectangle":
        return ("rect", shape.length, shape.width, *shape.center[:2], shape.orientation)
    if name == "Circle":
        return ("circle", shape.radius, *shape.center[:2])
    if name == "Polygon":
        return ("polygon", _open_ring(shape.vertices))
    raise AssertionError(f"unexpected commonroad-io shape {name}")


def _theirs_obstacle_shape(shape: Any) -> Any:
    name = type(shape).__name__
    if name == "RectObstacleShape":
        return ("rect", shape.length, shape.width)
    if name == "CircleObstacleShape":
        return ("circle", shape.radius)
    if name == "PolygonObstacleShape":
        return ("polygon", _open_ring(shape.vertices))
    return _theirs_occupancy(shape)


def _ours_obstacle_shape(shape: Any) -> Any:
    """Our obstacle shape as far as commonroad-io keeps it: it drops a rectangle's or a circle's
    offset from the obstacle's reference point (its ``center`` and ``orientation``)."""
    reduced = _ours_shape(shape)
    if reduced[0] == "rect":
        return reduced[:3]
    if reduced[0] == "circle":
        return reduced[:2]
    return reduced


def _ours_position(position: Any) -> Any:
    if isinstance(position, np.ndarray):
        return ("point", float(position[0]), float(position[1]))
    return _ours_shape(position)


def _theirs_position(position: Any) -> Any:
    if isinstance(position, np.ndarray):
        return ("point", float(position[0]), float(position[1]))
    return _theirs_occupancy(position)


def _assert_close(ours: Any, theirs: Any, where: str) -> None:
    if isinstance(ours, np.ndarray) or isinstance(theirs, np.ndarray):
        a, b = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
        assert a.shape == b.shape, f"{where}: shape {a.shape} != {b.shape}"
        assert np.allclose(a, b, rtol=0, atol=TOLERANCE), f"{where}: {a} != {b}"
    elif isinstance(ours, tuple) and isinstance(theirs, tuple):
        assert len(ours) == len(theirs), f"{where}: {ours} != {theirs}"
        for index, (a, b) in enumerate(zip(ours, theirs, strict=True)):
            _assert_close(a, b, f"{where}[{index}]")
    elif isinstance(ours, float | int) and isinstance(theirs, float | int):
        assert math.isclose(ours, theirs, rel_tol=0, abs_tol=TOLERANCE), f"{where}: {ours} != {theirs}"
    else:
        assert ours == theirs, f"{where}: {ours!r} != {theirs!r}"


def _assert_state(
    ours: State,
    theirs: Any,
    where: str,
    *,
    defaults_allowed: bool,
    reset_by_them: tuple[str, ...] = (),
) -> None:
    assert ours.time_step == (
        theirs.time_step
        if isinstance(theirs.time_step, int)
        else Interval(theirs.time_step.start, theirs.time_step.end)
    ), f"{where}: time step"
    if ours.position is not None:
        _assert_close(_ours_position(ours.position), _theirs_position(theirs.position), f"{where}.position")
    mine = {
        name: getattr(ours, name)
        for name in (
            "orientation",
            "velocity",
            "acceleration",
            "yaw_rate",
            "slip_angle",
            "steering_angle",
            "velocity_y",
            "jerk",
        )
        if getattr(ours, name) is not None
    }
    for name, value in mine.items():
        if name in reset_by_them and getattr(theirs, name) == 0.0:
            continue
        _assert_close(_number(value), _number(getattr(theirs, name)), f"{where}.{name}")
    for name in theirs.attributes:
        if name in ("time_step", "position") or name in mine:
            continue
        value = getattr(theirs, name)
        assert defaults_allowed and value == 0.0, f"{where}: commonroad-io has {name}={value!r}"


# --- the comparison -----------------------------------------------------------------------


def _is_max_speed(sign_id: Any) -> bool:
    return getattr(sign_id, "name", None) == "MAX_SPEED" or _enum(sign_id) in MAX_SPEED_SIGN_IDS


def _speed_limit(sign_ids: set[int], signs: dict[int, Any]) -> float | None:
    limits = []
    for ref in sign_ids:
        for element in signs[ref].traffic_sign_elements if ref in signs else ():
            if _is_max_speed(element.traffic_sign_element_id) and element.additional_values:
                limits.append(float(element.additional_values[0]))
    return min(limits) if limits else None


def _compare_lanelets(ours: Scenario, network: Any) -> None:
    theirs = {lanelet.lanelet_id: lanelet for lanelet in network.lanelets}
    assert set(ours.lanelets) == set(theirs)
    their_signs = {s.traffic_sign_id: s for s in network.traffic_signs}
    dangling = {
        int(w.message.split()[4]) for w in ours.warnings if "reference to undefined trafficSign" in w.message
    }
    for lanelet_id, mine in ours.lanelets.items():
        other = theirs[lanelet_id]
        where = f"lanelet {lanelet_id}"
        for side in ("left_vertices", "right_vertices", "center_vertices"):
            _assert_close(getattr(mine, side), np.asarray(getattr(other, side))[:, :2], f"{where}.{side}")
        assert set(mine.successors) == set(other.successor), where
        assert set(mine.predecessors) == set(other.predecessor), where
        assert mine.adjacent_left == other.adj_left, where
        assert mine.adjacent_right == other.adj_right, where
        if mine.adjacent_left is not None:
            assert mine.adjacent_left_same_direction == other.adj_left_same_direction, where
        if mine.adjacent_right is not None:
            assert mine.adjacent_right_same_direction == other.adj_right_same_direction, where
        their_types = {_enum(t) for t in other.lanelet_type} or {"unknown"}
        assert set(mine.lanelet_types) == their_types, where
        assert set(mine.user_one_way) == {_enum(u) for u in other.user_one_way}, where
        assert set(mine.user_bidirectional) == {_enum(u) for u in other.user_bidirectional}, where
        for side in ("line_marking_left_vertices", "line_marking_right_vertices"):
            their_marking = _enum(getattr(other, side))
            assert getattr(mine, side) in (their_marking, None), f"{where}.{side}"
            if getattr(mine, side) is None:
                assert their_marking in (None, "unknown", "no_marking"), f"{where}.{side}"
        if ours.version == "2018b":
            their_limit = _speed_limit(set(other.traffic_signs), their_signs)
            if their_limit is not None or not _unknown_to_them(mine.traffic_signs, their_signs):
                assert mine.speed_limit == their_limit, where
        else:
            assert set(mine.traffic_signs) | dangling >= set(other.traffic_signs), where
            assert set(mine.traffic_signs) <= set(other.traffic_signs), where
            their_limit = _speed_limit(set(mine.traffic_signs), their_signs)
            if their_limit is not None or not _unknown_to_them(mine.traffic_signs, their_signs):
                assert mine.speed_limit == their_limit, where
        assert set(mine.traffic_lights) == set(other.traffic_lights), where
        if mine.stop_line is None:
            assert other.stop_line is None, where
        else:
            stop = other.stop_line
            if mine.stop_line.start is not None:
                _assert_close(mine.stop_line.start, np.asarray(stop.start)[:2], where)
                _assert_close(mine.stop_line.end, np.asarray(stop.end)[:2], where)
            assert mine.stop_line.line_marking == _enum(stop.line_marking), where
            assert set(mine.stop_line.traffic_light_refs) == set(stop.traffic_light_ref or ()), where


def _unknown_to_them(refs: tuple[int, ...], signs: dict[int, Any]) -> bool:
    """Whether commonroad-io knows one of the signs only as ``UNKNOWN`` (a sign id foreign to the
    file's country, such as the US ``R2-1`` in a Zamunda file)."""
    return any(
        _enum(e.traffic_sign_element_id) == ""
        for r in refs
        if r in signs
        for e in signs[r].traffic_sign_elements
    )


def _compare_signs_and_lights(ours: Scenario, network: Any) -> None:
    theirs = {s.traffic_sign_id: s for s in network.traffic_signs}
    synthesised = {i for i, s in ours.traffic_signs.items() if ours.version == "2018b" and i not in theirs}
    for sign_id, mine in ours.traffic_signs.items():
        if sign_id in synthesised:
            assert mine.virtual and mine.max_speed is not None
            continue
        other = theirs[sign_id]
        for element, their in zip(mine.traffic_sign_elements, other.traffic_sign_elements, strict=True):
            their_id = their.traffic_sign_element_id
            assert _enum(their_id) in (element.traffic_sign_element_id, "") or (
                _is_max_speed(their_id) and element.traffic_sign_element_id in MAX_SPEED_SIGN_IDS
            ), f"sign {sign_id}: {element.traffic_sign_element_id} / {their_id}"
            assert list(element.additional_values) == list(their.additional_values), sign_id
        if mine.position is not None:
            _assert_close(mine.position, np.asarray(other.position)[:2], f"sign {sign_id}")
    if ours.version != "2018b":
        assert set(ours.traffic_signs) == set(theirs)
    lights = {light.traffic_light_id: light for light in network.traffic_lights}
    assert set(ours.traffic_lights) == set(lights)
    for light_id, mine in ours.traffic_lights.items():
        other = lights[light_id]
        cycle = other.traffic_light_cycle
        assert [(c.state, c.duration) for c in mine.cycle] == [
            (_enum(c.state), c.duration) for c in cycle.cycle_elements
        ], f"light {light_id}"
        assert mine.time_offset == (cycle.time_offset or 0), f"light {light_id}"
        assert mine.direction == _enum(other.direction), f"light {light_id}"
        assert mine.active == bool(other.active), f"light {light_id}"
        if mine.position is not None:
            _assert_close(mine.position, np.asarray(other.position)[:2], f"light {light_id}")


def _compare_intersections(ours: Scenario, network: Any) -> None:
    theirs = {i.intersection_id: i for i in network.intersections}
    assert set(ours.intersections) == set(theirs)
    for intersection_id, mine in ours.intersections.items():
        other = theirs[intersection_id]
        incomings = {i.incoming_id: i for i in other.incomings}
        assert {i.incoming_id for i in mine.incomings} == set(incomings)
        for incoming in mine.incomings:
            their = incomings[incoming.incoming_id]
            assert set(incoming.incoming_lanelets) == set(their.incoming_lanelets)
            assert set(incoming.successors_right) == _outgoing(their, "right")
            assert set(incoming.successors_straight) == _outgoing(their, "straight")
            assert set(incoming.successors_left) == _outgoing(their, "left")
        their_crossings = {
            lanelet
            for group in other.crossings or ()
            # commonroad-io 2025 and later group crossings; 2024.3 lists their lanelet ids
            for lanelet in (group.crossing_lanelets if hasattr(group, "crossing_lanelets") else (group,))
        }
        assert set(mine.crossings) == their_crossings


def _outgoing(incoming: Any, direction: str) -> set[int]:
    """An incoming's successors in one direction: ``outgoing_*`` from commonroad-io 2025 on,
    ``successors_*`` in 2024.3 (which commonroad-crime pins)."""
    found = getattr(incoming, f"outgoing_{direction}", None)
    if found is None and not hasattr(incoming, f"outgoing_{direction}"):
        found = getattr(incoming, f"successors_{direction}")
    return set(found or ())


def _occupancies(prediction: Any) -> dict[Any, Any]:
    if prediction is None:
        return {}
    # ``occupancies`` from commonroad-io 2025 on, ``occupancy_set`` in 2024.3
    occupancies = prediction.occupancies if hasattr(prediction, "occupancies") else prediction.occupancy_set
    if isinstance(occupancies, dict):
        return occupancies
    return {o.time_step: o.shape for o in occupancies}


def _compare_obstacles(ours: Scenario, scenario: Any) -> None:
    groups = {
        "static": scenario.static_obstacles,
        "dynamic": scenario.dynamic_obstacles,
        "environment": scenario.environment_obstacle,
        "phantom": scenario.phantom_obstacle,
    }
    for kind, their_list in groups.items():
        theirs = {o.obstacle_id: o for o in their_list}
        mine = {i: o for i, o in ours.obstacles.items() if o.kind == kind}
        assert set(mine) == set(theirs), kind
        for obstacle_id, obstacle in mine.items():
            other = theirs[obstacle_id]
            where = f"{kind} obstacle {obstacle_id}"
            if kind != "phantom":
                assert obstacle.obstacle_type == _enum(other.obstacle_type), where
            if kind in ("static", "dynamic"):
                # commonroad-io 2025 and later keep no offset (``*ObstacleShape``); earlier ones (2024.3,
                # which commonroad-crime pins) keep the plain shape, offset included.
                dropped = type(other.obstacle_shape).__name__.endswith("ObstacleShape")
                _assert_close(
                    _ours_obstacle_shape(obstacle.shape) if dropped else _ours_shape(obstacle.shape),
                    _theirs_obstacle_shape(other.obstacle_shape),
                    f"{where}.shape",
                )
                assert obstacle.initial_state is not None
                _assert_state(obstacle.initial_state, other.initial_state, where, defaults_allowed=True)
            if kind == "environment":
                # ``occupancy`` from commonroad-io 2025 on, ``obstacle_shape`` in 2024.3
                shape = other.occupancy if hasattr(other, "occupancy") else other.obstacle_shape
                _assert_close(_ours_shape(obstacle.shape), _theirs_occupancy(shape), where)
            prediction = getattr(other, "prediction", None)
            if obstacle.trajectory:
                states = prediction.trajectory.state_list
                assert len(obstacle.trajectory) == len(states), where
                for index, (state, their_state) in enumerate(zip(obstacle.trajectory, states, strict=True)):
                    _assert_state(state, their_state, f"{where} state {index}", defaults_allowed=False)
            if obstacle.occupancy_set:
                occupancies = _occupancies(prediction)
                assert [o.time_step for o in obstacle.occupancy_set] == list(occupancies), where
                for occupancy in obstacle.occupancy_set:
                    _assert_close(
                        _ours_shape(occupancy.shape),
                        _theirs_occupancy(occupancies[occupancy.time_step]),
                        f"{where} occupancy {occupancy.time_step}",
                    )
            if not obstacle.trajectory and not obstacle.occupancy_set and kind == "dynamic":
                assert prediction is None or not _occupancies(prediction), where
            if kind in ("static", "dynamic"):
                _compare_signals(obstacle, other, where)


def _compare_signals(obstacle: Any, other: Any, where: str) -> None:
    names = (
        "horn",
        "indicator_left",
        "indicator_right",
        "braking_lights",
        "hazard_warning_lights",
        "flashing_blue_lights",
    )
    pairs = []
    if obstacle.initial_signal_state is not None:
        pairs.append((obstacle.initial_signal_state, other.initial_signal_state))
    pairs.extend(zip(obstacle.signal_series, other.signal_series or (), strict=True))
    for mine, theirs in pairs:
        assert mine.time_step == theirs.time_step, where
        for name in names:
            if getattr(mine, name) is not None:
                assert getattr(mine, name) == getattr(theirs, name), f"{where}.{name}"


def _compare_planning_problems(ours: Scenario, problems: Any) -> None:
    theirs = problems.planning_problem_dict
    assert set(ours.planning_problems) == set(theirs)
    for problem_id, mine in ours.planning_problems.items():
        other = theirs[problem_id]
        where = f"planning problem {problem_id}"
        _assert_state(
            mine.initial_state,
            other.initial_state,
            where,
            defaults_allowed=True,
            reset_by_them=("yaw_rate", "slip_angle"),
        )
        goals = other.goal.state_list
        assert len(mine.goal_states) == len(goals), where
        lanelet_goals = other.goal.lanelets_of_goal_position or {}
        for index, (goal, their_goal) in enumerate(zip(mine.goal_states, goals, strict=True)):
            goal_where = f"{where} goal {index}"
            if isinstance(goal.position, LaneletSet):
                assert set(goal.position.lanelet_ids) == set(lanelet_goals[index]), goal_where
                goal = State(goal.time_step, None, goal.orientation, goal.velocity)
            _assert_state(goal, their_goal, goal_where, defaults_allowed=False)


@pytest.mark.parametrize("path", shared_file_params())
def test_same_content_as_commonroad_io(path: Path) -> None:
    try:
        scenario, problems = commonroad_reader.CommonRoadFileReader(str(path)).open()
    except Exception as error:  # commonroad-io failing is allowed; ours must then be clear
        try:
            read(path)
        except ScenarioFormatError as ours:
            assert ours.path == str(path) and ours.reason
        pytest.skip(f"commonroad-io cannot read {path.name}: {type(error).__name__}")
    ours = read(path)
    assert ours.time_step == pytest.approx(scenario.dt)
    network = scenario.lanelet_network
    _compare_lanelets(ours, network)
    _compare_signs_and_lights(ours, network)
    _compare_intersections(ours, network)
    _compare_obstacles(ours, scenario)
    _compare_planning_problems(ours, problems)
