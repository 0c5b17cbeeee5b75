"""Fixtures the world tests share."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from scenario_library.commonroad import PlanningProblem, read
from scenario_library.network import RoadNetwork
from tests.scenario_library.commonroad.support import shared_file_params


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


@pytest.fixture(params=shared_file_params(planning_problem=True, lanelets=True))
def mapped_problems(request: pytest.FixtureRequest) -> MappedProblems:
    """Each real file with lanelets and planning problems in turn."""
    path: Path = request.param
    scenario = read(path)
    assert scenario.lanelets and scenario.planning_problems
    net = RoadNetwork.from_scenario(scenario)
    return MappedProblems(path, net, tuple(scenario.planning_problems.values()))
