"""Road networks shared by the network, routing and corridor tests: small ones drawn by `tests.worlds`,
and the real files' maps with their planning problems."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from scenario_library.commonroad import PlanningProblem, read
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


@dataclass(frozen=True)
class MappedProblems:
    """A real CommonRoad file with a map and planning problems, read and made a road network."""

    path: Path
    net: RoadNetwork
    problems: tuple[PlanningProblem, ...]

    @property
    def off_map(self) -> bool:
        """Whether the file's problem is synthetic and starts off its map (commonroad-io's test of
        intersection traffic signs)."""
        return "intersection_traffic_sign" in self.path.name


def mapped_problems(path: Path) -> MappedProblems:
    """The file at ``path``, which must have lanelets and planning problems, with its network."""
    scenario = read(path)
    assert scenario.lanelets and scenario.planning_problems
    net = RoadNetwork.from_scenario(scenario)
    return MappedProblems(path, net, tuple(scenario.planning_problems.values()))
