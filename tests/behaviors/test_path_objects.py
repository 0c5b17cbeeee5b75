"""The objects a path meets: the swept-box fast path agrees with the plain reference, call for call."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import behaviors.maneuvers as maneuvers
from behaviors import path_objects
from behaviors.graphs import automated_driving, situation
from behaviors.path_objects import PathObject, objects_on_path, objects_on_path_reference
from scenario_library import library
from scenario_library.world import EgoState, Objects, World
from simulation import simulate
from tests.behaviors.planning import emergency_worlds as ew

EGO = (20.0, 1.75, 0.0, 15.0)


def _base() -> World:
    return ew.world(ew.straight_road(2), EGO)


def _line(bend: float, frozen: bool) -> np.ndarray:
    s = np.linspace(0.0, 120.0, 25)
    line = np.column_stack([20.0 + s, 1.75 + bend * s * s])
    line.flags.writeable = not frozen
    return line


coordinate = st.floats(-40.0, 160.0)
lateral = st.floats(-12.0, 12.0)
special = st.sampled_from([math.nan, math.inf, -math.inf])


@st.composite
def objects(draw: st.DrawFn) -> Objects:
    """A few boxes near the road, moving any way (backwards too), some with non-finite values."""
    n = draw(st.integers(0, 7))
    rows = [
        (
            draw(coordinate),
            draw(lateral),
            draw(st.floats(-math.pi, math.pi)),
            draw(st.one_of(st.floats(-5.0, 40.0), st.just(0.0))),
            draw(st.floats(0.3, 12.0)),
            draw(st.floats(0.3, 3.0)),
        )
        for _ in range(n)
    ]
    table = np.array(rows, dtype=float).reshape(n, 6)
    if n and draw(st.integers(0, 9)) == 0:
        table[draw(st.integers(0, n - 1)), draw(st.integers(0, 5))] = draw(special)
    return Objects(
        np.arange(100, 100 + n, dtype=np.int64),
        ("agent",) * n,
        ("car",) * n,
        *(np.ascontiguousarray(table[:, k]) for k in range(6)),
    )


@given(
    objects(),
    st.floats(-0.004, 0.004),
    st.booleans(),
    st.floats(0.5, 2.5),
    st.sampled_from([3.0, 2.9, 5.0, 0.1, 10.0]),
    st.floats(-0.3, 0.3),
    st.data(),
)
def test_the_fast_path_agrees_with_the_reference(
    found: Objects,
    bend: float,
    frozen: bool,
    half_width: float,
    horizon: float,
    yaw: float,
    data: st.DataObject,
) -> None:
    world = dataclasses.replace(_base(), objects=found, ego=EgoState(20.0, 1.75, yaw, 15.0))
    skip = np.array(data.draw(st.lists(st.booleans(), min_size=len(found), max_size=len(found))), dtype=bool)
    reference = _line(bend, frozen)
    for marks in (None, skip):
        with np.errstate(invalid="ignore", over="ignore"):
            fast = _outcome(objects_on_path, world, reference, half_width, horizon, marks)
            plain = _outcome(objects_on_path_reference, world, reference, half_width, horizon, marks)
        assert fast == plain


def test_a_box_grazing_the_band_is_found_by_both() -> None:
    """A car beside the lane that drifts in within the horizon, and one that stays a hair outside."""
    base = _base()
    reference = _line(0.0, True)
    half_width = 1.2
    y_in = 1.75 + half_width + 0.9 - 1e-3  # its side reaches the band's edge just inside
    y_out = 1.75 + half_width + 0.9 + 1e-3
    found = Objects(
        np.array([1, 2, 3], dtype=np.int64),
        ("agent",) * 3,
        ("car",) * 3,
        np.array([60.0, 80.0, 100.0]),
        np.array([y_in, y_out, 6.0]),
        np.array([0.0, 0.0, -0.3]),
        np.array([10.0, 10.0, 8.0]),
        np.array([4.5, 4.5, 4.5]),
        np.array([1.8, 1.8, 1.8]),
    )
    world = dataclasses.replace(base, objects=found)
    fast = objects_on_path(world, reference, half_width, 3.0)
    assert fast == objects_on_path_reference(world, reference, half_width, 3.0)
    assert [o.object_id for o in fast] == [1, 3]


def test_the_paths_agree_on_every_call_of_a_closed_loop_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every call the full graph makes on built-in scenarios, answered both ways."""
    calls: list[int] = []

    def checked(
        world: World, reference: np.ndarray, half_width: float, horizon: float, *, skip: np.ndarray
    ) -> list[PathObject]:
        fast = objects_on_path(world, reference, half_width, horizon, skip=skip)
        assert fast == objects_on_path_reference(world, reference, half_width, horizon, skip=skip)
        calls.append(len(fast))
        return fast

    monkeypatch.setattr(maneuvers, "objects_on_path", checked)
    for name in ("cut_in", "urban_overtake", "pedestrian_crossing"):
        simulate(library.load(name), automated_driving(), situation, duration=8.0, record_objects=False)
    assert len(calls) > 100 and any(calls), "the runs must meet objects on their paths"
    assert path_objects.SWEEP_MARGIN > 0


def test_followers_at_the_heading_threshold_agree() -> None:
    """Objects behind the ego heading exactly `FOLLOWER_HEADING` off it, and a bit either side: the
    plain-float follower test decides as the reference's array cosine does, and so do the paths."""
    limit = path_objects.FOLLOWER_HEADING
    headings = [
        sign * angle
        for sign in (1.0, -1.0)
        for angle in (
            limit,
            math.nextafter(limit, 0.0),
            math.nextafter(limit, 4.0),
            limit - 1e-9,
            limit + 1e-9,
        )
    ]
    for ego_heading in (0.0, 0.3, -2.9):
        for offset in headings:
            heading = ego_heading + offset
            expected = bool(np.cos(np.array([heading]) - ego_heading)[0] > math.cos(limit))
            assert path_objects._same_way(heading, ego_heading) == expected
    n = len(headings)
    found = Objects(
        np.arange(1, n + 1, dtype=np.int64),
        ("agent",) * n,
        ("car",) * n,
        np.full(n, 12.0),  # behind the ego at 20 m
        np.full(n, -12.0),  # on its right: heading up to the left, they cross its path ahead
        np.array(headings),
        np.full(n, 30.0),  # fast enough to reach the ego's path within the horizon
        np.full(n, 4.5),
        np.full(n, 1.8),
    )
    world = dataclasses.replace(_base(), objects=found)
    reference = _line(0.0, True)
    fast = objects_on_path(world, reference, 1.2, 3.0)
    assert fast == objects_on_path_reference(world, reference, 1.2, 3.0)
    assert fast, "objects that are no followers must meet the path"


def test_a_box_at_the_bounds_is_kept_by_the_pre_filter() -> None:
    """A box whose reach ends exactly at the line's bounding box (the tie the reference keeps) and
    ones a hair beyond: both paths answer alike (the swept box, tighter, rules all of them out)."""
    base = _base()
    reference = _line(0.0, True)
    half_width, length, width = 1.2, 4.0, 3.0
    reach = 0.5 * math.hypot(length, width) + half_width
    band = path_objects._band(reference, half_width)
    top = band.bounds[3]
    ys = [top + reach, math.nextafter(top + reach, 99.0), top + reach + 1e-6]
    found = Objects(
        np.arange(1, 4, dtype=np.int64),
        ("agent",) * 3,
        ("car",) * 3,
        np.full(3, 60.0),
        np.array(ys),
        np.zeros(3),
        np.zeros(3),
        np.full(3, length),
        np.full(3, width),
    )
    world = dataclasses.replace(base, objects=found)
    assert path_objects._in_bounds(world, band, half_width, 3.0, None).tolist() == [0]
    assert objects_on_path(world, reference, half_width, 3.0) == objects_on_path_reference(
        world, reference, half_width, 3.0
    )


def test_absurdly_fast_and_far_objects_agree() -> None:
    """Speeds and distances where the last bit of a position is far above a nanometre: the
    pre-filter's margin grows with them, so both paths still answer alike."""
    rows = [
        (-3.0e7, 1.75, 0.0, 1.0e7),  # from far behind, through the band within the horizon
        (60.0, 1.0e9, -math.pi / 2, 4.0e8),  # from far to the left, across the band
        (60.0, 1.0e9, math.pi / 2, 4.0e8),  # away from it
        (2.0e8, 9.0, math.pi, 6.0e7),  # oncoming, passing just beside the band
    ]
    table = np.array([(x, y, h, v, 4.5, 1.8) for x, y, h, v in rows])
    found = Objects(
        np.arange(1, len(rows) + 1, dtype=np.int64),
        ("agent",) * len(rows),
        ("car",) * len(rows),
        *(np.ascontiguousarray(table[:, k]) for k in range(6)),
    )
    world = dataclasses.replace(_base(), objects=found)
    for horizon in (3.0, 10.0):
        fast = objects_on_path(world, _line(0.0, True), 1.2, horizon)
        assert fast == objects_on_path_reference(world, _line(0.0, True), 1.2, horizon)


def test_non_finite_objects_take_the_reference_path() -> None:
    """A box of infinite length or speed passes the bounds test; the fast path hands it over whole."""
    reference = _line(0.0, True)
    for column, value in ((4, math.inf), (3, math.inf), (2, math.nan)):
        table = np.array([[60.0, 5.0, 0.0, 10.0, 4.5, 1.8], [90.0, 1.75, 0.0, 5.0, 4.5, 1.8]])
        table[0, column] = value
        found = Objects(
            np.array([1, 2], dtype=np.int64),
            ("agent",) * 2,
            ("car",) * 2,
            *(np.ascontiguousarray(table[:, k]) for k in range(6)),
        )
        world = dataclasses.replace(_base(), objects=found)
        with np.errstate(invalid="ignore"):
            fast = _outcome(objects_on_path, world, reference, 1.2, 3.0)
            assert fast == _outcome(objects_on_path_reference, world, reference, 1.2, 3.0)
        assert isinstance(fast, str) or 2 in [o.object_id for o in fast]


def _outcome(
    function: object,
    world: World,
    reference: np.ndarray,
    half_width: float,
    horizon: float,
    skip: np.ndarray | None = None,
) -> list[PathObject] | str:
    """What a call returns, or the name of what it raised (a box of infinite size has no polygon)."""
    try:
        return function(world, reference, half_width, horizon, skip=skip)  # type: ignore[operator,no-any-return]
    except Exception as error:
        return type(error).__name__
