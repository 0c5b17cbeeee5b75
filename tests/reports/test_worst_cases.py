"""The worst-cases table: failures first, then low TTC; replay files only for the scenario that ran."""

from __future__ import annotations

import hashlib
from pathlib import Path

from property_tests import DEFAULT_ODD
from property_tests.strategies import seeded_scenario
from reports.evidence import Evidence
from reports.render import render, texts
from reports.runs import jsonable
from reports.worst_cases import replay_files, replay_name, worst_cases
from scenario_library.commonroad import to_bytes
from tests.reports.conftest import failing_data, passing_data


def test_failed_runs_come_first_then_the_lowest_ttc(failing: Evidence) -> None:
    cases = worst_cases(failing, {})
    assert cases[0].run == "scenario cut_in" and cases[0].failed == ("no_collision",)
    assert cases[0].command == "arbiter simulate --builtin cut_in --graph tests:graph"
    ttcs = [c.min_ttc for c in cases[1:]]
    assert ttcs == sorted(ttcs, key=lambda t: (t is None, t or 0.0))
    assert any(
        c.run == "campaign run 3 (seed 3)" and c.command.startswith("arbiter replay --seed 3") for c in cases
    )


def test_a_file_run_replays_with_its_path(passing: Evidence) -> None:
    case = next(c for c in worst_cases(passing, {}) if c.source == "file")
    assert case.command == f"arbiter simulate {case.file} --graph tests:graph"
    assert case.href.startswith("file:///")


def _with_real_odd(sha: str | None = None) -> Evidence:
    data = passing_data()
    data["configuration"]["odd"] = jsonable(DEFAULT_ODD.to_dict())
    scenario = to_bytes(seeded_scenario(3, DEFAULT_ODD).scenario)
    data["campaign"]["worst"][0]["scenario_sha256"] = sha or hashlib.sha256(scenario).hexdigest()
    return Evidence.from_dict(data)


def test_replay_file_is_the_scenario_the_campaign_ran(tmp_path: Path) -> None:
    evidence = _with_real_odd()
    files, missing = replay_files(evidence)
    assert missing == {} and list(files) == [replay_name(3)]
    written = render(evidence, tmp_path / "out")
    from scenario_library.commonroad import read

    assert read(written[replay_name(3)]) == seeded_scenario(3, DEFAULT_ODD).scenario
    assert f'<a href="{replay_name(3)}">' in texts(evidence)["report.html"]


def test_a_changed_generator_writes_no_replay_file() -> None:
    evidence = _with_real_odd("e" * 64)
    files, missing = replay_files(evidence)
    assert files == {} and "stale" in missing[3]
    html = texts(evidence)["report.html"]
    assert replay_name(3) not in html and "this version generates another scenario" in html


def test_a_bundle_without_a_usable_odd_has_commands_only() -> None:
    evidence = Evidence.from_dict(failing_data())
    files, missing = replay_files(evidence)
    assert files == {} and "ODD" in missing[3]
    case = next(c for c in worst_cases(evidence, missing) if c.source == "campaign")
    assert case.file == "" and case.command.startswith("arbiter replay --seed 3")
