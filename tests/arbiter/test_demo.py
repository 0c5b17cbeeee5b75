"""``arbiter demo``: the paper's experiment graph ticked through its scripted drive."""

from __future__ import annotations

import subprocess
import sys

import pytest

from arbiter.cli import main
from arbiter.demo import SCRIPT, experiment_graph


def test_scripted_drive_follows_the_paper() -> None:
    root = experiment_graph()
    paths = [root.tick(situation).path[-1] for _, situation in SCRIPT]
    assert paths == [
        "FollowEgoLane",
        "ChangeLaneRight",
        "FollowEgoLane",
        "ParkNearGoal",
        "ParkNearGoal",
        "SafeStop",
    ]


def test_point_e_costs() -> None:
    root = experiment_graph()
    root.tick(SCRIPT[0][1])
    trace = root.tick(SCRIPT[1][1]).trace
    assert trace.node("FollowEgoLane").cost == pytest.approx(-15.0 / 3.6)
    assert trace.node("ChangeLaneRight").cost == pytest.approx(-28.4 / 3.6)


def test_demo_prints_every_decision(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert out.count("== ") == len(SCRIPT)
    assert "ChangeLaneRight [behavior, interruptable]" in out


def test_console_script_without_command_prints_help_and_exits_2() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "arbiter.cli"], capture_output=True, text=True, check=False
    )
    assert result.returncode == 2
    assert "demo" in result.stdout
