"""``arbiter verify``: table, JSON, exit codes, and bad input."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from arbiter import verify


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="arbiter")
    verify.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["verify", *argv])
    code: int = args.func(args)
    return code


def test_default_graph_is_proved(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "report.json"
    assert _run(["--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "no_undefined_state" in printed and "overall: proved" in printed
    data = json.loads(out.read_text())
    assert data["status"] == "proved"
    assert not list(tmp_path.glob(".*.tmp"))


def test_counterexample_exits_one_and_is_readable(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["--graph", "verification.examples:blocking_parking", "--k", "0"]) == 1
    printed = capsys.readouterr().out
    assert "active before: AUTOMATED_DRIVING -> PARKING, PARKING -> ParkNearGoal" in printed
    assert "reproduced by the runtime: yes" in printed


def test_root_and_derived_domain(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["--graph", "tests.arbiter.test_verify:lonely_root", "--k", "0"]) == 1
    assert "no option of 'LONELY' yields a command" in capsys.readouterr().out


def test_steps_option_feeds_bounded_properties(capsys: pytest.CaptureFixture[str]) -> None:
    code = _run(["--graph", "verification.examples:damped_cost", "--step", "ego_lane.cost=5", "--k", "3"])
    assert code == 1
    assert "bounded no_oscillation" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["--graph", "no_such_module_here:root"],
        ["--graph", "verification.examples:no_such_graph"],
        ["--graph", "verification.examples"],
        ["--graph", "verification.examples:velocity"],
        ["--step", "oops"],
    ],
)
def test_bad_input_exits_two(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(argv) == 2
    assert "arbiter verify:" in capsys.readouterr().err


def test_through_the_dispatcher(capsys: pytest.CaptureFixture[str]) -> None:
    from arbiter.cli import main

    assert main(["verify", "--graph", "verification.examples:shadowed_behavior", "--k", "0"]) == 1
    assert "ChangeLane" in capsys.readouterr().out


def lonely_root() -> object:
    from arbitration import Behavior, PriorityArbitrator, real

    v = real("v", low=0.0, high=10.0)
    root = PriorityArbitrator("LONELY")
    root.add(Behavior("Fast", v > 5.0, command=lambda c: "fast"))
    return root
