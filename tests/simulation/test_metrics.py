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
