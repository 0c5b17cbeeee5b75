"""Per-step metrics: where the ego's shape lies, speed over the limit, JSON form."""

from __future__ import annotations

import math

import pytest

from scenario_library.network import RoadNetwork
from scenario_library.world import EgoState, Lead
from simulation.metrics import measure

from .roads import lanes

NETWORK = RoadNetwork(lanes(speed_limit=20.0))


def test_inside_one_lanelet() -> None:
    m = measure(NETWORK, EgoState(50.0, 1.75, 0.0, 25.0), (), None)
    assert m.lanelets == (1,) and m.within_lanelet == 1 and m.on_road
    assert m.over_limit == pytest.approx(5.0)
    assert m.speed_limit == 20.0


def test_straddling_two_lanes_is_on_the_road_but_in_no_single_lanelet() -> None:
    m = measure(NETWORK, EgoState(50.0, 3.5, 0.0, 10.0), (), None)
    assert m.lanelets == (1, 2) and m.within_lanelet is None and m.on_road
    assert m.over_limit == 0.0


def test_off_the_road() -> None:
    m = measure(NETWORK, EgoState(50.0, -1.0, 0.0, 10.0), (4,), None)
    assert not m.on_road and m.collided


def test_json_form_has_no_infinities() -> None:
    m = measure(NETWORK, EgoState(50.0, 1.75, 0.0, 10.0), (), Lead(3, 20.0, 10.0, math.inf, 2.0))
    data = m.to_dict()
    assert data["ttc"] is None and data["lead_distance"] == 20.0 and data["lead_id"] == 3


def test_passing_from_a_lanelet_to_its_successor_is_within_one_lane() -> None:
    """Found on highway_dense: at a section boundary the ego's outline overlaps a lanelet and its
    successor, which the properties took for straddling two lanes (a lane change without one)."""
    from scenario_library.commonroad.model import Lanelet

    first = Lanelet(1, [[0.0, 3.5], [50.0, 3.5]], [[0.0, 0.0], [50.0, 0.0]], successors=(2,))
    then = Lanelet(2, [[50.0, 3.5], [90.0, 3.5]], [[50.0, 0.0], [90.0, 0.0]], predecessors=(1,))
    beside = Lanelet(3, [[0.0, 7.0], [90.0, 7.0]], [[0.0, 3.5], [90.0, 3.5]])
    network = RoadNetwork({1: first, 2: then, 3: beside})
    across_the_boundary = measure(network, EgoState(50.0, 1.75, 0.0, 10.0), (), None)
    assert across_the_boundary.within_lanelet is None and across_the_boundary.within_lane in (1, 2)
    straddling = measure(network, EgoState(30.0, 3.5, 0.0, 10.0), (), None)
    assert straddling.within_lanelet is None and straddling.within_lane is None and straddling.on_road
    assert straddling.to_dict()["within_lane"] is None
