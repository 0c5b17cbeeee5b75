"""The generated argument: statuses follow exactly the evidence that changed."""

from __future__ import annotations

import copy

from reports.evidence import Evidence
from reports.gsn import Argument, argue
from tests.reports.conftest import passing_data


def _by_text(argument: Argument, start: str) -> str:
    found = [n.id for n in argument.nodes if n.text.startswith(start)]
    assert len(found) == 1, (start, found)
    return found[0]


def test_passing_bundle_supports_every_goal(passing: Evidence) -> None:
    argument = argue(passing)
    assert {n.status for n in argument.nodes} == {"supported"}
    assert argument.nodes[0].text.startswith("The behavior generation of graph ROOT")


def test_failing_bundle_marks_exactly_the_affected_goals(failing: Evidence) -> None:
    argument = argue(failing)
    proof = _by_text(argument, "Property 'fallback_reachable'")
    prop = _by_text(argument, "Safety property 'no_collision'")
    cut_in = _by_text(argument, "Scenario cut_in")
    crossing = _by_text(argument, "Scenario pedestrian_crossing")
    builtin = _by_text(argument, "Every built-in scenario")
    assert set(argument.goals("not supported")) == {"G1", proof, prop, cut_in, builtin}
    assert argument.goals("stale") == (crossing,)
    assert argument.goals("weak") == ()
    assert "ego.velocity" in argument.node(proof).detail
    assert "arbiter verify --graph tests:graph" in argument.node(proof).detail
    assert "arbiter simulate --builtin cut_in" in argument.node(cut_in).detail


def test_weak_verdicts_and_missing_coverage() -> None:
    data = copy.deepcopy(passing_data())
    data["verification"][0]["status"] = "bounded"
    data["coverage"]["leaves"]["missing"] = ["EvadeObject"]
    argument = argue(Evidence.from_dict(data))
    weak = _by_text(argument, "Property 'no_undefined_state'")
    leaves = _by_text(argument, "Every behavior was selected")
    assert set(argument.goals("weak")) == {weak, "G1"}
    assert argument.goals("undeveloped") == (leaves,)
    assert argument.node(leaves).undeveloped and not argument.node(leaves).supported_by


def test_changed_graph_makes_proofs_stale(passing: Evidence) -> None:
    argument = argue(passing, graph_sha256="1" * 64)
    stale = {n.id for n in argument.nodes if n.text.startswith("Property '") and n.status == "stale"}
    assert len(stale) == 2


def test_known_unsafe_and_residual_risk() -> None:
    data = copy.deepcopy(passing_data())
    data["known_unsafe"] = [
        {"source": "corpus", "name": "hit", "property": "no_collision", "replay": "arbiter replay x"}
    ]
    argument = argue(Evidence.from_dict(data))
    assert argument.residual_risk["upper"] == 0.3085
    known = _by_text(argument, "Known-unsafe scenarios are identified (1 open)")
    assert argument.node(known).status == "weak"
    assert "arbiter replay x" in argument.node(known).detail


def test_moved_bundle_finds_built_in_scenarios_by_name(passing: Evidence) -> None:
    from reports.gsn import scenario_is_stale

    recorded = passing.scenarios[0].sha256
    assert not scenario_is_stale("/elsewhere/cut_in.xml", recorded, "cut_in")
    assert scenario_is_stale("/elsewhere/cut_in.xml", recorded, "")


def _without_file_run(data: dict[str, object]) -> dict[str, object]:
    from tests.reports.conftest import REAL_FILE

    data = copy.deepcopy(data)
    data["scenarios"] = [s for s in data["scenarios"] if s["source"] != "file"]  # type: ignore[attr-defined]
    del data["configuration"]["scenario_files"][REAL_FILE.name]  # type: ignore[index]
    data["selections"] = {"FollowEgoLane": 1980, "SafeStop": 230}
    return data


def test_no_real_file_leaves_its_goal_undeveloped() -> None:
    argument = argue(Evidence.from_dict(_without_file_run(passing_data())))
    files = _by_text(argument, "Every real CommonRoad scenario")
    assert set(argument.goals("undeveloped")) == {"G1", files}  # the top goal takes the worst below it
    assert "--scenario FILE.xml" in argument.node(files).detail


def test_a_failed_real_file_names_its_path_in_the_replay() -> None:
    from tests.reports.conftest import REAL_FILE

    data = copy.deepcopy(passing_data())
    data["scenarios"][2]["verdicts"][0]["holds"] = False
    argument = argue(Evidence.from_dict(data))
    goal = _by_text(argument, f"Scenario {REAL_FILE.name}")
    group = _by_text(argument, "Every real CommonRoad scenario")
    assert argument.node(goal).status == "not supported" and argument.node(group).status == "not supported"
    assert f"arbiter simulate {REAL_FILE} --graph tests:graph" in argument.node(goal).detail
    assert argument.node(_by_text(argument, "Every built-in scenario")).status == "supported"


def test_campaign_runs_that_do_not_reproduce_weaken_its_goal() -> None:
    data = copy.deepcopy(passing_data())
    data["campaign"]["reproduced"] = 9
    argument = argue(Evidence.from_dict(data))
    goal = _by_text(argument, "Random scenarios in the ODD")
    assert argument.node(goal).status == "weak"
    assert "only 9/10 runs reproduced" in argument.node(goal).detail
