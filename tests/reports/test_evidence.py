"""The evidence bundle: schema, round trip, fingerprints."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, real
from reports.evidence import Evidence, EvidenceError, graph_fingerprint, load, odd_pairs, schema, validate
from tests.reports.conftest import passing_data


def test_schema_is_a_valid_json_schema() -> None:
    import jsonschema

    jsonschema.Draft202012Validator.check_schema(schema())


def test_round_trip_is_identical(passing: Evidence) -> None:
    again = Evidence.from_dict(json.loads(passing.to_json()))
    assert again.to_json() == passing.to_json()


def test_broken_bundle_names_the_element() -> None:
    data = passing_data()
    data["verification"][0]["status"] = "probably"
    with pytest.raises(EvidenceError, match="verification/0/status"):
        validate(data)


def test_load_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "e.json"
    path.write_text("[1]")
    with pytest.raises(EvidenceError, match=str(path)):
        load(path)


def _graph(limit: float) -> PriorityArbitrator:
    v = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
    root = PriorityArbitrator("ROOT", domain=Domain([v]))
    root.add(Behavior("Follow", v > limit, command=lambda c: "follow"))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    return root


def test_fingerprint_follows_conditions() -> None:
    assert graph_fingerprint(_graph(1.0)) == graph_fingerprint(_graph(1.0))
    assert graph_fingerprint(_graph(1.0)) != graph_fingerprint(_graph(2.0))


def test_collect_builds_a_valid_bundle() -> None:
    from arbiter.simulate import load_experiment
    from reports.evidence import collect

    evidence = collect(
        "behaviors.graphs:automated_driving",
        load_experiment,
        scenarios=["cut_in"],
        examples=1,
        duration=3.0,
        k=None,
        timeout_s=20.0,
    )
    data = json.loads(evidence.to_json())
    validate(data)
    assert [s["name"] for s in data["scenarios"]] == ["cut_in"]
    assert data["campaign"]["runs"] == 1
    assert {r["name"] for r in data["verification"]} >= {"no_undefined_state", "fallback_reachable"}
    assert data["indicators"]["ticks"] > 0


def test_command_failure_rate_counts_only_traced_ticks() -> None:
    from reports.evidence import ScenarioRun, indicators

    run = ScenarioRun(
        "s", "f", "0" * 64, "goal", "", [], {"ticks": 10.0, "command_failure_ticks": 2.0}, {"X": 2}, []
    )
    campaign = {
        "ticks": 90.0,
        "domain_violations": 9.0,
        "fallback_time": 1.0,
        "min_ttc": 1.0,
        "min_headway": None,
    }
    found = indicators([run], campaign)
    assert found["command_failure_rate"] == 0.2
    assert found["domain_violation_rate"] == 0.09
    assert found["ticks"] == 100.0 and found["min_ttc"] == 1.0 and found["min_headway"] is None


def test_pairwise_odd_coverage_counts_each_pair_of_values_once() -> None:
    from tests.property_tests.test_odd import SMALL as odd

    sizes = [len(values) for _, values in odd.values()]
    total = sum(a * b for i, a in enumerate(sizes) for b in sizes[i + 1 :])
    assert odd_pairs([], odd) == {"reached": 0, "total": total}
    base = {"road_length": 400.0, "speed_limit": 40.0, "density": 0.5, "ego_speed": 0.7}
    cell = odd.cell({"lanes": 1, **base})
    one = odd_pairs([cell], odd)
    n = len(cell)
    assert one == {"reached": n * (n - 1) // 2, "total": total}
    other = odd.cell({"lanes": 2, **base})
    # The second cell differs on one axis: it adds the pairs of that axis's new value only.
    assert odd_pairs([cell, other], odd)["reached"] == one["reached"] + (n - 1)
