"""Shared test helpers: where the shared files are, the 2020a schema, the round-trip check.

``assert_round_trip`` is meant for every test that owns CommonRoad files (the built-in library too):
it writes a scenario, reads it back, demands an equal model and validates the written XML against
the official 2020a schema, allowing only the schema errors that the scenario's own breaches of the
format make unavoidable.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable
from pathlib import Path

import pytest
from lxml import etree

from scenario_library.commonroad import Scenario, read, write
from tests.data import COMMONROAD_DIR, XSD_2020A, commonroad_files

SCENARIO_DIR = COMMONROAD_DIR


def shared_scenario_files() -> list[Path]:
    """The real CommonRoad files kept in the repository's test data."""
    return commonroad_files()


def shared_file_params(*, planning_problem: bool = False, lanelets: bool = False) -> list[object]:
    """``pytest.param`` per real CommonRoad file of the test data (optionally only those with ...)."""
    files = commonroad_files(planning_problem=planning_problem, lanelets=lanelets)
    return [pytest.param(path, id=path.name) for path in files]


@functools.cache
def _schema(path: Path) -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(path)))


def schema_2020a() -> etree.XMLSchema:
    """The official 2020a schema, kept in the test data."""
    return _schema(XSD_2020A)


# Schema errors a scenario's own breaches make unavoidable, each with the condition that allows it.
_NO_LANELETS = re.compile(r"Expected is \( lanelet \)|Expected is one of \( lanelet")
_NO_PROBLEMS = re.compile(r"'commonRoad': Missing child element\(s\)\. Expected is .*planningProblem")
_NO_PREDICTION = re.compile(
    r"'dynamicObstacle': Missing child element\(s\)\. Expected is one of .*trajectory, occupancySet"
)
_DUPLICATE_ID = re.compile(r"Duplicate key-sequence \['-?\d+'\] in key identity-constraint 'id'")
_NON_POSITIVE_ID = re.compile(
    r"attribute 'id': .*xs:positiveInteger|No precomputed value available"
    r"|Not all fields of key identity-constraint 'id' evaluate to a node"
)
_TIME_ZERO = re.compile(r"Element 'exact': '0' is not a valid value of the atomic type 'xs:positiveInteger'")
_NO_GOAL = re.compile(r"'planningProblem': Missing child element\(s\)\. Expected is \( goalState \)")


def allowed_schema_errors(scenario: Scenario) -> list[re.Pattern[str]]:
    """The schema errors that ``scenario``'s own content makes unavoidable in 2020a."""
    allowed = []
    if not scenario.lanelets:
        allowed.append(_NO_LANELETS)
    if not scenario.planning_problems:
        allowed.append(_NO_PROBLEMS)
    if any(
        o.kind == "dynamic" and not o.trajectory and not o.occupancy_set for o in scenario.obstacles.values()
    ):
        allowed.append(_NO_PREDICTION)
    ids = _all_ids(scenario)
    if len(ids) != len(set(ids)):
        allowed.append(_DUPLICATE_ID)
    if any(i <= 0 for i in ids):
        allowed.append(_NON_POSITIVE_ID)
    if any(s.time_step == 0 for o in scenario.obstacles.values() for s in o.trajectory):
        allowed.append(_TIME_ZERO)
    if any(not p.goal_states for p in scenario.planning_problems.values()):
        allowed.append(_NO_GOAL)
    return allowed


def _all_ids(scenario: Scenario) -> list[int]:
    tables: Iterable[Iterable[int]] = (
        scenario.lanelets,
        scenario.traffic_signs,
        scenario.traffic_lights,
        scenario.intersections,
        scenario.obstacles,
        scenario.planning_problems,
        (i.incoming_id for x in scenario.intersections.values() for i in x.incomings),
    )
    return [identifier for table in tables for identifier in table]


def assert_valid_2020a(path: Path, scenario: Scenario) -> None:
    """``path`` validates against the 2020a schema, up to the errors ``scenario`` forces."""
    schema = schema_2020a()
    document = etree.parse(str(path))
    if schema.validate(document):
        return
    allowed = allowed_schema_errors(scenario)
    unexplained = [
        f"line {e.line}: {e.message}"
        for e in schema.error_log
        if not any(pattern.search(e.message) for pattern in allowed)
    ]
    assert not unexplained, f"{path.name} breaks the 2020a schema:\n" + "\n".join(unexplained)


def assert_round_trip(source: Path | Scenario, directory: Path) -> Scenario:
    """Write ``source`` (a file or a scenario) to ``directory``, read it back and compare.

    Returns the scenario read back. Fails if the models differ or the written file breaks the 2020a
    schema beyond what the scenario's own breaches force.
    """
    original = read(source) if isinstance(source, Path) else source
    name = source.name if isinstance(source, Path) else f"{original.benchmark_id or 'scenario'}.xml"
    target = directory / f"round_trip_{name}"
    write(original, target)
    again = read(target)
    assert again == original, f"{name}: the model read back differs from the one written"
    assert again.version == "2020a"
    assert_valid_2020a(target, again)
    return again
