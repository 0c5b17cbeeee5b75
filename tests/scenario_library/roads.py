"""Small hand-made road networks shared by the network, routing and corridor tests."""

from __future__ import annotations

from scenario_library.commonroad.model import Lanelet
from scenario_library.network import RoadNetwork

W = 3.5


def straight_lane(lanelet_id: int, x0: float, x1: float, lane: int, **links: object) -> Lanelet:
    """A straight eastbound lanelet between x0 and x1 in lane ``lane`` (0 = rightmost, y from 0)."""
    return Lanelet(
        lanelet_id,
        [[x0, (lane + 1) * W], [(x0 + x1) / 2, (lane + 1) * W], [x1, (lane + 1) * W]],
        [[x0, lane * W], [(x0 + x1) / 2, lane * W], [x1, lane * W]],
        **links,  # type: ignore[arg-type]
    )


def same(left: int | None = None, right: int | None = None) -> dict[str, object]:
    """Adjacency keywords for same-direction neighbours."""
    links: dict[str, object] = {}
    if left is not None:
        links.update(adjacent_left=left, adjacent_left_same_direction=True)
    if right is not None:
        links.update(adjacent_right=right, adjacent_right_same_direction=True)
    return links


def exit_lane_network() -> RoadNetwork:
    """Two lanes for 100 m, then three lanes for 60 m where a left exit lane (5) opens; 5 -> 6.

    From the right lane two lane changes reach the exit lane: the paper's double lane change.
    """
    lanelets = [
        straight_lane(1, 0, 100, 0, successors=(3,), **same(left=2)),
        straight_lane(2, 0, 100, 1, successors=(4,), **same(right=1)),
        straight_lane(3, 100, 160, 0, predecessors=(1,), **same(left=4)),
        straight_lane(4, 100, 160, 1, predecessors=(2,), **same(left=5, right=3)),
        straight_lane(5, 100, 160, 2, successors=(6,), **same(right=4)),
        straight_lane(6, 160, 200, 2, predecessors=(5,)),
    ]
    return RoadNetwork({lanelet.lanelet_id: lanelet for lanelet in lanelets})
