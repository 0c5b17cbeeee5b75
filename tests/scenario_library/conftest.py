"""Fixtures the world tests share."""

from __future__ import annotations

import pytest

from tests.scenario_library.commonroad.support import shared_file_params
from tests.scenario_library.roads import MappedProblems, mapped_problems


@pytest.fixture(params=shared_file_params(planning_problem=True, lanelets=True))
def mapped_file(request: pytest.FixtureRequest) -> MappedProblems:
    """Each real file with lanelets and planning problems in turn, with its road network."""
    return mapped_problems(request.param)
