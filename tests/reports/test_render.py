"""Every output from one call: the passing and the failing bundle, parsed back."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from lxml import etree

from reports.evidence import Evidence, EvidenceError, validate
from reports.render import CSP, FILES, figures, render, texts
from tests.data import JUNIT_XSD


def test_render_writes_every_file(tmp_path: Path, passing: Evidence) -> None:
    written = render(passing, tmp_path / "out")
    assert {name for name in written if "/" not in name} == set(FILES)
    figures = {name for name in written if name.startswith("figures/")}
    assert {"figures/graph.svg", "figures/ttc.svg", "figures/thw.svg"} <= figures
    assert "figures/odd-speed_limit-density.svg" in figures
    assert len([n for n in figures if n.startswith("figures/timeline-")]) == len(passing.scenarios) + 1
    assert all(path.stat().st_size > 0 for path in written.values())


def test_rendering_is_byte_identical(tmp_path: Path, failing: Evidence) -> None:
    first = {n: p.read_bytes() for n, p in render(failing, tmp_path / "a").items()}
    again = Evidence.from_dict(json.loads(first["evidence.json"]))
    second = {n: p.read_bytes() for n, p in render(again, tmp_path / "b").items()}
    assert first == second


def test_html_is_self_contained(passing: Evidence) -> None:
    html = texts(passing)["report.html"]
    assert f'<meta http-equiv="Content-Security-Policy" content="{CSP}">' in html
    assert "<svg" in html and "gsn-G1" in html
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)
    assert "<link" not in html
    embedded = re.search(r'<script type="application/json" id="evidence">(.*?)</script>', html, re.S)
    assert embedded is not None
    validate(json.loads(embedded.group(1))["evidence"])


def test_failing_html_shows_counterexample_and_replay(failing: Evidence, passing: Evidence) -> None:
    html = texts(failing)["report.html"]
    assert "no option yields a command at ego.velocity = 3.5" in html
    assert "replay: arbiter verify --graph tests:graph" in html
    assert "arbiter simulate --builtin cut_in --graph tests:graph" in html
    marked = set(re.findall(r'<tr id="goal-(G\d+)">', html))
    assert marked == {"G1", "G3", "G4", "G8", "G9", "G10"}
    assert 'id="goal-' not in texts(passing)["report.html"]


def test_html_escapes_evidence_text() -> None:
    from tests.reports.conftest import passing_data

    data = passing_data()
    data["verification"][0]["explanation"] = "<script>alert(1)</script>"
    html = texts(Evidence.from_dict(data))["report.html"]
    assert "<script>alert(1)</script>" not in html


def test_yaml_parses_with_gsn2x_fields(failing: Evidence) -> None:
    document = yaml.safe_load(texts(failing)["argument.gsn.yaml"])
    assert document["G1"]["text"].startswith("The behavior generation")
    assert set(document["G1"]) <= {"text", "nodeType", "supportedBy", "inContextOf", "undeveloped"}
    for node in document.values():
        for target in node.get("supportedBy", []) + node.get("inContextOf", []):
            assert target in document


def test_junit_counts(failing: Evidence, passing: Evidence) -> None:
    root = ET.fromstring(texts(failing)["junit.xml"])
    proofs, properties = root.findall("testsuite")
    assert (proofs.get("tests"), proofs.get("failures")) == ("2", "1")
    assert [c.get("name") for c in proofs.iter("testcase") if c.find("failure") is not None] == [
        "fallback_reachable"
    ]
    failure = proofs.find("testcase/failure")
    assert failure is not None and "arbiter verify" in (failure.text or "")
    assert (properties.get("tests"), properties.get("failures")) == ("2", "1")
    assert root.get("tests") == "4" and root.get("failures") == "2"
    clean = ET.fromstring(texts(passing)["junit.xml"])
    assert clean.get("failures") == "0"


def test_markdown_lists_the_marked_goals(failing: Evidence) -> None:
    markdown = texts(failing)["report.md"]
    assert "**not supported**" in markdown
    assert "| G10 | stale |" in markdown


def test_yaml_keeps_awkward_text() -> None:
    from reports.gsn import Argument, Node
    from reports.render import yaml_text

    text = "Domain: a: 'b' \"c\" # d\n[e]"
    node = Node("G1", "Goal", text, undeveloped=True)
    assert yaml.safe_load(yaml_text(Argument((node,)))) == {
        "G1": {"text": text, "nodeType": "Goal", "undeveloped": True}
    }


def test_junit_skips_weak_verdicts() -> None:
    from tests.reports.conftest import passing_data

    data = passing_data()
    data["verification"][0]["status"] = "unknown"
    suite = ET.fromstring(texts(Evidence.from_dict(data))["junit.xml"]).find("testsuite")
    assert suite is not None
    assert (suite.get("skipped"), suite.get("failures")) == ("1", "0")


def test_solutions_link_to_evidence_in_the_page(failing: Evidence) -> None:
    html = texts(failing)["report.html"]
    anchors = set(re.findall(r'<a href="#(ev-[\w-]+)">', html))
    assert "ev-verification-1" in anchors and "ev-scenarios-0" in anchors
    for anchor in anchors:
        assert f'id="{anchor}"' in html


def _junit_schema() -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(JUNIT_XSD)))


def test_junit_validates_against_the_jenkins_junit_schema(failing: Evidence, passing: Evidence) -> None:
    schema = _junit_schema()
    for evidence in (failing, passing):
        document = etree.fromstring(texts(evidence)["junit.xml"].encode())
        assert schema.validate(document), schema.error_log


def test_the_junit_schema_rejects_what_ci_servers_reject(passing: Evidence) -> None:
    schema = _junit_schema()
    document = etree.fromstring(texts(passing)["junit.xml"].encode())
    suite = document.find("testsuite")
    assert suite is not None
    suite.set("time", "0.1234567")  # more digits than Surefire's time format allows
    assert not schema.validate(document)
    del suite.attrib["tests"]
    suite.set("time", "1.5")
    assert not schema.validate(document)


def test_markdown_references_figures_that_are_written(failing: Evidence) -> None:
    outputs = texts(failing)
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", outputs["report.md"])
    assert "figures/graph.svg" in linked and "figures/ttc.svg" in linked
    assert any(name.startswith("figures/timeline-") for name in linked)
    assert any(name.startswith("figures/odd-") for name in linked)
    assert all(name in outputs for name in linked)


def test_html_inlines_every_figure(failing: Evidence) -> None:
    outputs = texts(failing)
    html = outputs["report.html"]
    for name, svg in outputs.items():
        if name.startswith("figures/"):
            assert svg in html


def test_figures_are_byte_identical_for_the_same_evidence(failing: Evidence) -> None:
    again = Evidence.from_dict(json.loads(failing.to_json()))
    first, second = figures(failing), figures(again)
    assert first == second
    assert json.dumps(first, sort_keys=True) == json.dumps(second, sort_keys=True)


def test_selections_must_add_up() -> None:
    from tests.reports.conftest import passing_data

    data = passing_data()
    data["selections"]["SafeStop"] += 1
    with pytest.raises(EvidenceError, match="selections"):
        Evidence.from_dict(data)
    data = passing_data()
    data["scenarios"][0]["selections"]["FollowEgoLane"] = 3
    with pytest.raises(EvidenceError, match="cut_in: its selections do not match its timeline"):
        Evidence.from_dict(data)
