"""``arbiter report`` and ``arbiter safety-case`` through main()."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from lxml import etree

from arbiter.cli import main
from reports.render import FILES
from reports.runs import file_sha256
from reports.worst_cases import replay_name
from tests.data import JUNIT_XSD
from tests.reports.conftest import REAL_FILE, failing_data, passing_data


def _bundle(tmp_path: Path, data: dict[str, object]) -> Path:
    path = tmp_path / "evidence.json"
    path.write_text(json.dumps(data))
    return path


def test_report_of_passing_bundle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["report", str(_bundle(tmp_path, passing_data())), "-o", str(out)]) == 0
    assert {p.name for p in out.iterdir() if p.is_file()} == set(FILES)
    assert "top goal: supported" in capsys.readouterr().out


def test_report_of_failing_bundle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["report", str(_bundle(tmp_path, failing_data())), "-o", str(out)]) == 1
    assert "top goal: not supported" in capsys.readouterr().out
    assert ET.parse(out / "junit.xml").getroot().get("failures") == "2"


def test_report_of_invalid_bundle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = passing_data()
    del data["indicators"]
    path = _bundle(tmp_path, data)
    assert main(["report", str(path), "-o", str(tmp_path / "out")]) == 2
    assert str(path) in capsys.readouterr().out
    assert not (tmp_path / "out").exists()


def test_report_against_a_changed_graph_is_stale(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    path = _bundle(tmp_path, passing_data())
    assert main(["report", str(path), "-o", str(out), "--graph", "behaviors.graphs:automated_driving"]) == 1
    assert "top goal: stale" in capsys.readouterr().out


def test_safety_case_rejects_unknown_scenario(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["safety-case", "--scenario", "nowhere", "-o", str(tmp_path)]) == 2
    assert "--scenario nowhere" in capsys.readouterr().out


def test_safety_case_rejects_a_broken_file_before_proving(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = tmp_path / "broken.xml"
    broken.write_text("<commonRoad>")
    assert main(["safety-case", "--scenario", str(broken), "-o", str(tmp_path / "out")]) == 2
    out = capsys.readouterr()
    assert f"--scenario {broken}" in out.out and "verifying" not in out.err


def test_safety_case_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    real = tmp_path / REAL_FILE.name
    shutil.copyfile(REAL_FILE, real)
    out = tmp_path / "case"
    code = main(
        [
            "safety-case",
            "--scenario",
            "cut_in",
            "--scenario",
            str(real),
            "--examples",
            "1",
            "--duration",
            "3",
            "--timeout",
            "20",
            "-o",
            str(out),
        ]
    )
    assert code in (0, 1)
    assert "[" in capsys.readouterr().err  # progress with elapsed seconds
    assert {p.name for p in out.iterdir() if p.is_file()} == set(FILES)
    evidence = json.loads((out / "evidence.json").read_text())
    runs = {r["name"]: r for r in evidence["scenarios"]}
    assert runs[real.name]["source"] == "file" and runs["cut_in"]["source"] == "builtin"
    assert evidence["configuration"]["scenario_files"][real.name] == file_sha256(real)
    assert sum(evidence["selections"].values()) == sum(
        sum(t for _, t in r["timeline"]) for r in evidence["scenarios"]
    ) + sum(evidence["campaign"]["selections"].values())
    assert evidence["campaign"]["reproduced"] == 1
    schema = etree.XMLSchema(etree.parse(str(JUNIT_XSD)))
    assert schema.validate(etree.parse(str(out / "junit.xml"))), schema.error_log
    assert (out / "figures" / "graph.svg").is_file() and (out / replay_name(0)).is_file()
    again = tmp_path / "again"
    assert main(["report", str(out), "-o", str(again)]) == code
    for name in ("report.html", "report.md", "junit.xml", "figures/graph.svg", replay_name(0)):
        assert (again / name).read_bytes() == (out / name).read_bytes()
    # the real file changes: its evidence is stale
    real.write_bytes(real.read_bytes() + b"<!-- edited -->\n")
    assert main(["report", str(out), "-o", str(tmp_path / "stale")]) == 1
    argument = yaml.safe_load((tmp_path / "stale" / "argument.gsn.yaml").read_text())
    html = (tmp_path / "stale" / "report.html").read_text()
    stale = json.loads(html.split('id="evidence">')[1].split("</script>")[0])
    goal = next(
        n for n in stale["argument"]["nodes"] if n["text"] == f"Scenario {real.name} is passed safely"
    )
    assert all(v["holds"] for v in runs[real.name]["verdicts"])  # so nothing but the edit marks it
    assert goal["status"] == "stale" and goal["id"] in argument
