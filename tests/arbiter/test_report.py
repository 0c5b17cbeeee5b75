"""``arbiter report`` and ``arbiter safety-case`` through main()."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from arbiter.cli import main
from reports.render import FILES
from tests.reports.conftest import failing_data, passing_data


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


def test_safety_case_end_to_end(tmp_path: Path) -> None:
    out = tmp_path / "case"
    code = main(
        [
            "safety-case",
            "--scenario",
            "cut_in",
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
    assert {p.name for p in out.iterdir() if p.is_file()} == set(FILES)
    again = tmp_path / "again"
    assert main(["report", str(out), "-o", str(again)]) == code
    assert (again / "report.html").read_bytes() == (out / "report.html").read_bytes()
