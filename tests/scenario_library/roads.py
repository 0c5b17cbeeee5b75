"""Small road networks shared by the network, routing and corridor tests, drawn by `tests.worlds`."""

from __future__ import annotations

import dataclasses

from scenario_library.commonroad.model import Lanelet
from scenario_library.network import RoadNetwork
from tests import worlds

W = worlds.LANE_WIDTH


def straight_lane(lanelet_id: int, x0: float, x1: float, lane: int, **links: object) -> Lanelet:
    """A straight eastbound lanelet between x0 and x1 in lane ``lane`` (0 = rightmost, y from 0)."""
    return dataclasses.replace(worlds.lane_piece(lanelet_id, x0, x1, lane), **links)  # type: ignore[arg-type]


def exit_lane_network() -> RoadNetwork:
    """Two lanes for 100 m, then three lanes for 60 m where a left exit lane (5) opens; 5 -> 6.

    From the right lane two lane changes reach the exit lane: the paper's double lane change.
    """
    return RoadNetwork(worlds.exit_lane_road().lanelets)
