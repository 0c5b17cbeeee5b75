"""Hand-made evidence bundles: one where everything holds and its failing variant."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest

from arbitration import PriorityArbitrator
from reports.evidence import Evidence, structure
from reports.runs import file_sha256
from scenario_library import library
from tests.reports.support import leaf

SHA = "0" * 64
REAL_FILE = Path(__file__).resolve().parents[1] / "data" / "commonroad" / "USA_US101-3_3_T-1.xml"


def _proof(
    name: str, status: str = "proved", counterexamples: list[dict[str, Any]] | None = None
) -> dict[str, Any]:
    return {
        "name": name,
        "status": status,
        "seconds": 0.5,
        "explanation": f"{name}: unsat under the domain",
        "domain": "domain of ROOT",
        "commands": ["SafeStop"],
        "assumptions": ["ego.velocity >= 0"],
        "details": {},
        "counterexamples": counterexamples or [],
        "rests_on": "commands of SafeStop succeed; ego.velocity >= 0",
    }


def _run(name: str, path: Path, holds: bool = True, source: str = "builtin") -> dict[str, Any]:
    return {
        "name": name,
        "source": source,
        "dt": 0.1,
        "timeline": [["FollowEgoLane", 90], ["SafeStop", 10]],
        "selections": {"FollowEgoLane": 90, "SafeStop": 10},
        "file": str(path),
        "sha256": file_sha256(path),
        "outcome": "goal" if holds else "collision",
        "message": "",
        "verdicts": [
            {
                "property": "no_collision",
                "holds": holds,
                "expected": "no collision",
                "actual": 0.0,
                "acceptable": "0",
                "unit": "",
                "tick": None if holds else 12,
                "time": None,
                "message": "",
            },
            {
                "property": "speed_limit",
                "holds": True,
                "expected": "",
                "actual": 0.0,
                "acceptable": "0",
                "unit": "m/s",
                "tick": None,
                "time": None,
                "message": "",
            },
        ],
        "metrics": {
            "ticks": 100.0,
            "min_ttc": 3.0,
            "min_headway": 1.5,
            "fallback_time": 0.0,
            "domain_violations": 0.0,
            "command_failure_ticks": 0.0,
        },
        "command_failures": {},
        "behaviors": ["FollowEgoLane"],
    }


def passing_data() -> dict[str, Any]:
    """A bundle where every proof is proved, every property holds and coverage is complete."""
    cut_in, crossing = library.path("cut_in"), library.path("pedestrian_crossing")
    return {
        "schema_version": "2",
        "structure": structure(
            PriorityArbitrator("ROOT")
            .add(leaf("FollowEgoLane"), interruptable=True)
            .add(leaf("SafeStop"), interruptable=True, fallback=True)
        ),
        "configuration": {
            "graph": "ROOT",
            "spec": "tests:graph",
            "git_revision": "abc",
            "packages": {"z3-solver": "4.13"},
            "graph_sha256": SHA,
            "domain_sha256": SHA,
            "domain": "domain of ROOT",
            "seeds": [0],
            "scenario_files": {
                "cut_in": file_sha256(cut_in),
                "pedestrian_crossing": file_sha256(crossing),
                REAL_FILE.name: file_sha256(REAL_FILE),
            },
            "odd": {"speed": [0, 30]},
        },
        "verification": [_proof("no_undefined_state"), _proof("fallback_reachable")],
        "scenarios": [
            _run("cut_in", cut_in),
            _run("pedestrian_crossing", crossing),
            _run(REAL_FILE.name, REAL_FILE, source="file"),
        ],
        "campaign": {
            "runs": 10,
            "infrastructure": 0,
            "failures": {"no_collision": 0, "speed_limit": 0},
            "failure_bound": {"failed_runs": 0, "low": 0.0, "high": 0.3085, "confidence": 0.95},
            "axes": [
                {"name": "speed_limit", "low": 30.0, "high": 130.0, "unit": "km/h", "bins": 4},
                {
                    "name": "density",
                    "low": 0.0,
                    "high": 3.0,
                    "unit": "vehicles per lane and 100 m",
                    "bins": 3,
                },
            ],
            "cells": [
                {"cell": [0, 0], "runs": 6, "failed": 0, "low": 0.0, "high": 0.46},
                {"cell": [3, 2], "runs": 4, "failed": 0, "low": 0.0, "high": 0.6},
            ],
            "margins": [
                {"index": i, "seed": i, "min_ttc": 2.5 + i, "min_headway": 0.8 + 0.1 * i} for i in range(10)
            ],
            "worst": [
                {
                    "index": 3,
                    "seed": 3,
                    "failed": [],
                    "min_ttc": 2.5,
                    "min_headway": 1.1,
                    "outcome": "duration",
                    "cell": [0, 0],
                    "replay": "arbiter replay --seed 3 --graph tests:graph",
                    "dt": 0.1,
                    "timeline": [["FollowEgoLane", 150], ["SafeStop", 51]],
                    "reproduced": True,
                    "scenario_sha256": SHA,
                }
            ],
            "selections": {"FollowEgoLane": 1800, "SafeStop": 210},
            "reproduced": 10,
        },
        "coverage": {
            "leaves": {"covered": ["FollowEgoLane", "SafeStop"], "missing": []},
            "switches": 1,
            "atoms": {"total": 2, "both_ways": 2},
            "mcdc": {"total": 2, "shown": 2},
            "odd_cells": {"reached": 2, "total": 2},
        },
        "indicators": {
            "ticks": 200.0,
            "domain_violation_rate": 0.0,
            "command_failure_rate": 0.0,
            "min_ttc": 3.0,
            "min_headway": 1.5,
            "fallback_time": 0.0,
        },
        "known_unsafe": [],
        "preconditions": {"FollowEgoLane": "lane.exists", "SafeStop": "True"},
        "selections": {"FollowEgoLane": 2070, "SafeStop": 240},
    }


def failing_data() -> dict[str, Any]:
    """The passing bundle with a counterexample, a failed property and a stale scenario hash."""
    data = copy.deepcopy(passing_data())
    witness = {
        "summary": "no option yields a command at ego.velocity = 3.5",
        "reproduced": True,
        "ticks": [{"situation": {"ego.velocity": 3.5}, "active": {}, "expected": None}],
    }
    data["verification"][1] = _proof("fallback_reachable", "counterexample", [witness])
    data["scenarios"][0]["verdicts"][0].update(holds=False, tick=12)
    data["configuration"]["scenario_files"]["pedestrian_crossing"] = "f" * 64
    data["scenarios"][1]["sha256"] = "f" * 64
    return data


@pytest.fixture
def passing() -> Evidence:
    return Evidence.from_dict(passing_data())


@pytest.fixture
def failing() -> Evidence:
    return Evidence.from_dict(failing_data())
