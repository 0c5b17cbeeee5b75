"""The ODD's coverage grid: scenario-level axes only, and a cell count that includes "absent"."""

from __future__ import annotations

import itertools

from property_tests.odd import DEFAULT_ODD, OperationalDesignDomain, Range
from property_tests.strategies import seeded_scenario


def test_per_vehicle_ranges_are_no_axes_of_the_grid() -> None:
    names = [name for name, _, _ in DEFAULT_ODD.axes()]
    assert {"traffic_speed", "time_headway", "hard_braking"}.isdisjoint(names)
    assert names[:2] == ["lanes", "road_length"]


def test_every_axis_of_a_generated_cell_is_filled_unless_the_axis_is_optional() -> None:
    optional = {name for name, _, is_optional in DEFAULT_ODD.axes() if is_optional}
    names = [name for name, _, _ in DEFAULT_ODD.axes()]
    for seed in range(40):
        cell = DEFAULT_ODD.cell(seeded_scenario(seed, DEFAULT_ODD).parameters)
        assert len(cell) == len(names)
        assert {n for n, c in zip(names, cell, strict=True) if c < 0} <= optional


SMALL = OperationalDesignDomain(
    lanes=Range(1, 2, "lanes", 2),
    road_length=Range(300.0, 600.0, "m", 1),
    speed_limit=Range(30.0, 60.0, "km/h", 1),
    density=Range(0.0, 1.0, "", 1),
    ego_speed=Range(0.5, 1.0, "", 1),
    curve_radius=Range(200.0, 400.0, "m", 2),
    emerging_vehicles=0,
    on_ramps=0,
    junctions=0,
    parking_lots=0,
    garage_starts=0,
)
"""A grid small enough to enumerate: two lane counts, a bend of two bins or none, no features."""


def test_the_cell_count_is_the_number_of_distinct_cells() -> None:
    per_axis = []
    for name, r, optional in SMALL.axes():
        values = [r.low + (k + 0.5) * (r.high - r.low) / r.bins for k in range(r.bins)]
        per_axis.append((name, [*values, None] if optional else values))
    cells = set()
    for choice in itertools.product(*(values for _, values in per_axis)):
        parameters = {name: v for (name, _), v in zip(per_axis, choice, strict=True) if v is not None}
        cells.add(SMALL.cell(parameters))
    # Forbidden features keep only their -1; curves give 2 bins plus a straight road.
    assert SMALL.cell_count() == 2 * 1 * 3 * 1 * 1 * 1 == 6
    assert len({c for c in cells if all(c[i] == -1 for i in range(6, len(c)))}) == 6


def test_ego_speed_may_be_absent_only_where_garage_starts_are_allowed() -> None:
    optional = {name: is_optional for name, _, is_optional in DEFAULT_ODD.axes()}
    assert optional["ego_speed"], "a garage start has no ego speed"
    without = {name: o for name, _, o in OperationalDesignDomain(garage_starts=0).axes()}
    assert not without["ego_speed"]
    assert dict(OperationalDesignDomain(garage_starts=0).values())["ego_speed"] == (0, 1, 2)


def test_the_default_grid_counts_the_absent_value_of_each_optional_axis() -> None:
    expected = 1
    for _, r, optional in DEFAULT_ODD.axes():
        expected *= r.bins + (1 if optional else 0)
    assert DEFAULT_ODD.cell_count() == expected


def test_every_pair_a_generated_scenario_shows_is_one_the_odd_calls_compatible() -> None:
    values = DEFAULT_ODD.values()
    for seed in range(150):
        cell = DEFAULT_ODD.cell(seeded_scenario(seed, DEFAULT_ODD).parameters)
        for (i, (x, xs)), (j, (y, ys)) in itertools.combinations(enumerate(values), 2):
            assert cell[i] in xs and cell[j] in ys, (seed, x, y)
            assert DEFAULT_ODD.compatible(x, cell[i], y, cell[j]), (seed, x, cell[i], y, cell[j])


def test_pairs_no_road_can_show_are_not_counted() -> None:
    assert not DEFAULT_ODD.compatible("on_ramp_length", 0, "junction_distance", 1)
    assert DEFAULT_ODD.compatible("on_ramp_length", 0, "junction_distance", -1)
    highway_bin = DEFAULT_ODD.speed_limit.cell(100.0)
    assert not DEFAULT_ODD.compatible("speed_limit", highway_bin, "parking_speed_limit", 0)
    assert DEFAULT_ODD.compatible("speed_limit", highway_bin, "parking_speed_limit", -1)
    assert DEFAULT_ODD.compatible("speed_limit", 0, "junction_distance", 0)
    # a garage start (no ego speed) is on an urban road with no other feature
    assert not DEFAULT_ODD.compatible("ego_speed", -1, "speed_limit", highway_bin)
    assert DEFAULT_ODD.compatible("ego_speed", -1, "speed_limit", 0)
    assert not DEFAULT_ODD.compatible("junction_distance", 0, "ego_speed", -1)
    assert not DEFAULT_ODD.compatible("ego_speed", -1, "parking_speed_limit", 1)
    assert DEFAULT_ODD.compatible("ego_speed", -1, "parking_speed_limit", -1)
    assert DEFAULT_ODD.compatible("ego_speed", 0, "parking_speed_limit", 1)
    every = sum(len(xs) * len(ys) for (_, xs), (_, ys) in itertools.combinations(DEFAULT_ODD.values(), 2))
    assert 0 < DEFAULT_ODD.pair_count() < every
    plain = OperationalDesignDomain(on_ramps=0, junctions=0, parking_lots=0, garage_starts=0)
    plain_every = sum(len(xs) * len(ys) for (_, xs), (_, ys) in itertools.combinations(plain.values(), 2))
    assert plain.pair_count() == plain_every, "without features every pair is possible"
