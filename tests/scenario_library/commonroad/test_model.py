"""Model: value semantics with numpy arrays, immutability, derived geometry and lookups."""

from __future__ import annotations

import pickle
from dataclasses import fields
from itertools import repeat
from pathlib import Path

import numpy as np
import pytest

from scenario_library.commonroad import (
    Circle,
    Interval,
    Lanelet,
    Obstacle,
    Polygon,
    Rectangle,
    Scenario,
    ShapeGroup,
    State,
    TrafficLight,
    TrafficLightCycleElement,
    TrafficSign,
    TrafficSignElement,
    read,
)
from scenario_library.commonroad.model import (
    STATE_QUANTITIES,
    FrozenMap,
    lanelet_polygons,
    polygon_geometries,
    unchecked,
    unchecked_one,
)

from .support import shared_file_params


def _lanelet(lanelet_id: int = 1, shift: float = 0.0) -> Lanelet:
    return Lanelet(lanelet_id, [[0, 3 + shift], [10, 3]], [[0, 0], [10, 0]], successors=(2,))


def test_equality_and_hash_compare_arrays_by_value() -> None:
    assert _lanelet() == _lanelet()
    assert hash(_lanelet()) == hash(_lanelet())
    assert _lanelet() != _lanelet(shift=1e-12)
    assert _lanelet() != _lanelet(lanelet_id=2)
    assert State(1, np.array([1.0, 2.0])) == State(1, (1.0, 2.0))
    assert State(1, np.array([1.0, 2.0])) != State(1, Circle(1.0))
    assert len({_lanelet(), _lanelet(), _lanelet(2)}) == 2


def test_arrays_and_tables_are_read_only() -> None:
    source = np.array([[0.0, 3.0], [10.0, 3.0]])
    lanelet = Lanelet(1, source, [[0, 0], [10, 0]])
    source[0, 0] = 99.0
    assert lanelet.left_vertices[0, 0] == 0.0
    with pytest.raises(ValueError):
        lanelet.left_vertices[0, 0] = 1.0
    with pytest.raises(AttributeError):
        lanelet.lanelet_id = 3  # type: ignore[misc]
    scenario = Scenario(0.1, lanelets={1: lanelet})
    assert isinstance(scenario.lanelets, FrozenMap)
    with pytest.raises(TypeError):
        scenario.lanelets[2] = lanelet  # type: ignore[index]


def test_lanelet_derives_center_and_polygon() -> None:
    lanelet = _lanelet()
    assert lanelet.center_vertices.tolist() == [[0.0, 1.5], [10.0, 1.5]]
    assert lanelet.polygon.area == pytest.approx(30.0)
    assert lanelet.polygon is lanelet.polygon


def test_lanelet_refuses_bounds_of_different_length() -> None:
    with pytest.raises(ValueError, match="left bound has 3 points, right 2"):
        Lanelet(1, [[0, 3], [5, 3], [10, 3]], [[0, 0], [10, 0]])
    with pytest.raises(ValueError, match="vertices need shape"):
        Lanelet(1, [0, 3], [0, 0])


def test_interval_checks_order_and_contains() -> None:
    interval = Interval(1.0, 2.0)
    assert interval.contains(1.0) and interval.contains(2.0) and not interval.contains(2.1)
    assert interval.length == 1.0 and interval.midpoint == 1.5
    with pytest.raises(ValueError):
        Interval(2.0, 1.0)


def test_shapes_give_shapely_geometry() -> None:
    rectangle = Rectangle(4.0, 2.0, np.array([1.0, 1.0]), np.pi / 2)
    assert rectangle.geometry().area == pytest.approx(8.0)
    assert rectangle.vertices[:, 1].max() == pytest.approx(3.0)
    assert Circle(1.0).geometry().area == pytest.approx(np.pi, rel=1e-2)
    triangle = Polygon(np.array([[0, 0], [1, 0], [0, 1]]))
    assert triangle.geometry().area == pytest.approx(0.5)
    assert ShapeGroup((triangle, Rectangle(1.0, 1.0, (5.0, 5.0)))).geometry().area == (pytest.approx(1.5))


def test_scenario_pickles_and_ignores_warnings_in_equality() -> None:
    scenario = Scenario(0.1, lanelets={1: _lanelet(), 2: _lanelet(2)}, tags=("urban",))
    assert pickle.loads(pickle.dumps(scenario)) == scenario
    assert Scenario(0.1, version="2018b") == Scenario(0.1)


def test_unchecked_equals_checked_constructors() -> None:
    points = np.array([[1.0, 2.0], [3.0, 4.0]])
    points.flags.writeable = False
    states = unchecked(
        State, 2, [3, 4], points, [0.5, 0.25], *([repeat(None)] * (len(STATE_QUANTITIES) - 1)), repeat(())
    )
    assert states == [State(3, points[0], orientation=0.5), State(4, points[1], orientation=0.25)]
    assert unchecked(Interval, 2, [0.0, 1.0], [1.0, 2.0]) == [Interval(0.0, 1.0), Interval(1.0, 2.0)]
    assert unchecked(Interval, 0, [], []) == []


def test_unchecked_needs_one_column_per_field() -> None:
    with pytest.raises(TypeError, match="Interval has 2 fields, got 1 columns"):
        unchecked(Interval, 1, [0.0])


def test_unchecked_one_equals_checked_constructors() -> None:
    point = np.array([1.0, 2.0])
    point.flags.writeable = False
    nones = [None] * (len(STATE_QUANTITIES) - 1)
    assert unchecked_one(State, 3, point, 0.5, *nones, ()) == State(3, point, orientation=0.5)
    assert unchecked_one(Interval, 0.0, 1.0) == Interval(0.0, 1.0)
    assert repr(unchecked_one(Rectangle, 4.0, 2.0, point, 0.1)) == repr(Rectangle(4.0, 2.0, point, 0.1))
    with pytest.raises(TypeError, match="Interval has 2 fields, got 1 values"):
        unchecked_one(Interval, 0.0)


def test_obstacle_state_lookup() -> None:
    states = tuple(State(t, (float(t), 0.0)) for t in range(1, 6))
    obstacle = Obstacle(1, "dynamic", "car", Rectangle(4, 2), State(0, (0.0, 0.0)), states)
    assert obstacle.state_at_time(0) is obstacle.initial_state
    assert obstacle.state_at_time(3) is states[2]
    assert obstacle.state_at_time(9) is None
    assert obstacle.final_time_step == 5


def test_traffic_light_cycle_and_sign_speed() -> None:
    light = TrafficLight(
        1,
        (TrafficLightCycleElement("red", 10), TrafficLightCycleElement("green", 5)),
        time_offset=3,
    )
    assert [light.state_at(t) for t in (0, 6, 7, 11, 12)] == ["red", "red", "green", "green", "red"]
    assert TrafficLight(2, light.cycle, active=False).state_at(0) == "inactive"
    sign = TrafficSign(1, (TrafficSignElement("274", ("13.89",)),))
    assert sign.max_speed == 13.89
    assert TrafficSign(2, (TrafficSignElement("206"),)).max_speed is None


def test_state_quantities_follow_the_state_fields() -> None:
    names = [f.name for f in fields(State)]
    assert names[2 : 2 + len(STATE_QUANTITIES)] == [name for name, _ in STATE_QUANTITIES]
    assert names[2 + len(STATE_QUANTITIES) :] == ["extra"]


@pytest.mark.parametrize("path", shared_file_params())
def test_polygon_geometries_at_once_equal_each_polygons_geometry(path: Path) -> None:
    scenario = read(path)
    polygons = [
        part
        for obstacle in scenario.obstacles.values()
        for shape in (obstacle.shape, *(occupancy.shape for occupancy in obstacle.occupancy_set))
        for part in (shape.shapes if isinstance(shape, ShapeGroup) else (shape,))
        if isinstance(part, Polygon)
    ]
    built = polygon_geometries(polygons)
    assert len(built) == len(polygons)
    for fast, polygon in zip(built, polygons, strict=True):
        assert fast.equals_exact(polygon.geometry(), 0.0)


def test_polygon_geometries_close_the_ring_once() -> None:
    closed = Polygon([[0, 0], [2, 0], [0, 2], [0, 0]])
    open_ = Polygon([[0, 0], [2, 0], [0, 2]])
    assert [p.wkt for p in polygon_geometries([closed, open_])] == [
        closed.geometry().wkt,
        open_.geometry().wkt,
    ]
    assert polygon_geometries([]) == []


@pytest.mark.parametrize("path", shared_file_params(lanelets=True))
def test_lanelet_polygons_at_once_equal_each_lanelets_polygon(path: Path) -> None:
    bulk, each = read(path), read(path)
    built = lanelet_polygons(bulk.lanelets.values())
    reference = [lanelet.polygon for lanelet in each.lanelets.values()]
    assert len(built) == len(reference)
    for fast, slow in zip(built, reference, strict=True):
        assert fast.geom_type == slow.geom_type and fast.equals_exact(slow, 0.0)
    assert all(
        lanelet.polygon is polygon for lanelet, polygon in zip(bulk.lanelets.values(), built, strict=True)
    )


def test_lanelet_polygons_make_invalid_outlines_valid_as_polygon_does() -> None:
    crossing = Lanelet(1, [[0, 3], [10, 3]], [[0, 0], [10, 6]])
    (built,) = lanelet_polygons([crossing])
    reference = Lanelet(1, [[0, 3], [10, 3]], [[0, 0], [10, 6]]).polygon
    assert built.is_valid and built.equals_exact(reference, 0.0)
    assert lanelet_polygons([]) == []


def test_centre_line_of_bounds_near_the_largest_float_is_finite() -> None:
    lanelet = Lanelet(1, [[0, 1e308], [1, 1e308]], [[0, 1.5e308], [1, 1.5e308]])
    assert np.isfinite(lanelet.center_vertices).all()
    assert lanelet.center_vertices[0, 1] == 1.25e308
