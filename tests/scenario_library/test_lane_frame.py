"""The global lane axis: chains, poses, locating and neighbours."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.commonroad.model import Lanelet
from scenario_library.lane_frame import LaneFrame, LaneFrameError
from tests.simulation.roads import lanes


def chained() -> dict[int, Lanelet]:
    a = Lanelet(1, np.array([[0, 3.5], [100, 3.5]]), np.array([[0.0, 0], [100, 0]]), successors=(2,))
    b = Lanelet(
        2, np.array([[100, 3.5], [150, 53.5]]), np.array([[100, 0], [152.47, 51.03]]), predecessors=(1,)
    )
    return {1: a, 2: b}


def test_successors_form_one_lane() -> None:
    frame = LaneFrame(chained())
    assert frame.lane_count == 1
    assert frame.lanelet_start.tolist() == [0.0, 100.0]


@given(st.floats(0.0, 990.0), st.floats(-1.7, 1.7), st.integers(0, 2))
def test_pose_and_locate_round_trip(x: float, d: float, lane: int) -> None:
    frame = LaneFrame(lanes())
    station = frame.lane_start[lane] + x
    px, py, heading = frame.pose(np.array([station]), np.array([lane]), np.array([d]))
    assert heading[0] == pytest.approx(0.0)
    found = frame.locate(px, py)
    mine = found.lane == lane
    assert mine.any()
    assert found.station[mine][0] == pytest.approx(station, abs=1e-6)
    assert found.offset[mine][0] == pytest.approx(d, abs=1e-6)


def test_a_point_between_lanes_lies_on_both_with_reach() -> None:
    frame = LaneFrame(lanes())
    found = frame.locate([50.0], [3.4], reach=0.9)
    assert sorted(found.lane.tolist()) == [0, 1]


def test_neighbours_keep_the_fraction_along_the_lanelet() -> None:
    frame = LaneFrame(lanes())
    lane, station = frame.adjacent_station(np.array([frame.lane_start[0] + 40.0]), side=1)
    assert lane.tolist() == [1]
    assert station[0] == pytest.approx(frame.lane_start[1] + 40.0)
    lane, _ = frame.adjacent_station(np.array([frame.lane_start[0] + 40.0]), side=-1)
    assert lane.tolist() == [-1]


@given(st.lists(st.tuples(st.floats(-20.0, 1020.0), st.floats(-3.0, 14.0)), min_size=1, max_size=6))
def test_locating_a_few_points_in_floats_matches_numpy(points: list[tuple[float, float]]) -> None:
    frame = LaneFrame(lanes(count=3, length=1000.0))
    x, y = np.array(points).T
    few = frame.locate(x, y, reach=0.8)
    # Past the few-point bound the same points go through numpy (repeated far away, off every lane).
    many = frame.locate(np.concatenate([x, np.full(10, -1e4)]), np.concatenate([y, np.zeros(10)]), 0.8)
    for name in ("point", "lane", "station", "offset", "heading"):
        assert getattr(few, name).tolist() == getattr(many, name).tolist()


@given(st.floats(-50.0, 3100.0), st.sampled_from([1, -1]))
def test_neighbour_of_one_station_as_of_many(station: float, side: int) -> None:
    frame = LaneFrame(lanes())
    stations = np.array([station, 0.0])
    lane, target = frame.adjacent_station(stations[:1], side)
    lanes_many, targets_many = frame.adjacent_station(stations, side)
    assert (lane[0], target[0]) == (lanes_many[0], targets_many[0])


def test_no_lanelets_is_an_error() -> None:
    with pytest.raises(LaneFrameError, match="no lanelets"):
        LaneFrame({})


def _brute_force(frame: LaneFrame, x: np.ndarray, y: np.ndarray, reach: float) -> object:
    """The reference: every point against every segment, no index."""
    n_seg = len(frame._seg_index)
    pp = np.repeat(np.arange(len(x)), n_seg)
    col = np.tile(np.arange(n_seg), len(x))
    return frame._locate_pairs(x, y, np.full(len(x), reach), pp, col)


def _typo_lanes() -> dict[int, Lanelet]:
    """Three lanes of which one vertex of the middle lane's left bound is 40 km off (a typo)."""
    road = lanes(count=3, length=400.0)
    middle = road[2]
    left = np.array(middle.left_vertices, dtype=float)
    left[5, 1] = 40000.0
    road[2] = Lanelet(
        2,
        left,
        middle.right_vertices,
        adjacent_left=3,
        adjacent_left_same_direction=True,
        adjacent_right=1,
        adjacent_right_same_direction=True,
        speed_limit=30.0,
    )
    return road


@given(
    st.lists(st.tuples(st.floats(-30.0, 430.0), st.floats(-5.0, 40010.0)), min_size=1, max_size=12),
    st.sampled_from([0.0, 0.9, 2.5]),
)
def test_locating_agrees_with_testing_every_segment(points: list[tuple[float, float]], reach: float) -> None:
    for frame in (LaneFrame(lanes(count=3, length=400.0)), LaneFrame(_typo_lanes())):
        x, y = (np.array(column, dtype=float) for column in zip(*points, strict=True))
        expected = _brute_force(frame, x, y, reach)
        for found in (
            frame.locate(x, y, reach),
            frame.locate_floats(x.tolist(), y.tolist(), [reach] * len(x)),
        ):
            for name in ("point", "lane", "station", "offset", "heading"):
                assert getattr(found, name).tolist() == pytest.approx(getattr(expected, name).tolist())


@given(
    st.lists(
        st.tuples(st.floats(-30.0, 430.0), st.floats(-5.0, 15.0), st.sampled_from([0.0, 0.8, 2.5, np.nan])),
        min_size=9,
        max_size=24,
    )
)
def test_crowded_cells_are_located_as_every_candidate_pair_says(
    points: list[tuple[float, float, float]],
) -> None:
    # Many candidate pairs (more than `_locate_few` takes at once) are cut down by the segments'
    # boxes first; the result must be exactly the exact test's on all of the grid's pairs.
    frame = LaneFrame(lanes(count=3, length=400.0))
    xs, ys, reach = (list(column) for column in zip(*points, strict=True))
    pairs, cols = frame._grid_pairs(xs, ys)
    expected = frame._locate_pairs(
        np.array(xs), np.array(ys), np.array(reach), np.array(pairs, dtype=np.int64), np.array(cols)
    )
    found = frame.locate_floats(xs, ys, reach)
    for name in ("point", "lane", "station", "offset", "heading"):
        assert getattr(found, name).tolist() == getattr(expected, name).tolist()


def test_crowded_cells_take_the_box_filter() -> None:
    frame = LaneFrame(lanes(count=3, length=400.0))
    xs, ys = [float(x) for x in np.linspace(0.0, 30.0, 12)], [1.75] * 12
    pairs, cols = frame._grid_pairs(xs, ys)
    kept, _ = frame._boxed_pairs(xs, ys, [0.0] * 12, pairs, cols)
    assert len(pairs) > 48 >= len(kept) > 0


@pytest.mark.parametrize("far", [4.0e4, 1.0e15, 1.0e300])
def test_one_absurd_vertex_costs_no_grid_walk(far: float) -> None:
    road = _typo_lanes()
    left = np.array(road[2].left_vertices, dtype=float)
    left[5, 1] = far
    road[2] = Lanelet(2, left, road[2].right_vertices)
    frame = LaneFrame(road)
    # The index holds a bounded number of cells per segment; the long ones sit in the tree.
    assert sum(len(v) for v in frame._grid.values()) <= 64 * len(frame._seg_index)
    assert len(frame._long) >= 1
    found = frame.locate([100.0], [1.75])
    assert found.lane.tolist() == [0]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_vertex_is_refused_by_name(bad: float) -> None:
    road = lanes(count=1, length=100.0)
    left = np.array(road[1].left_vertices, dtype=float)
    left[2, 0] = bad
    with pytest.raises(LaneFrameError, match="lanelet 1: left_vertices contains non-finite"):
        LaneFrame({1: Lanelet(1, left, road[1].right_vertices)})


def test_points_at_infinity_lie_on_no_lane() -> None:
    frame = LaneFrame(lanes(count=3, length=1000.0))
    for x, y in ((np.inf, 1.0), (np.nan, 1.0), (1.0, -np.inf)):
        assert len(frame.locate_floats([x], [y], [0.0]).point) == 0
        assert len(frame.locate(np.full(10, x), np.full(10, y)).point) == 0
