"""``arbiter simulate``: runs, traces, plots and the exit code 2 for what does not exist."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from arbiter.cli import main
from arbiter.simulate import DEFAULT_GRAPH, load_experiment
from simulation.closed_loop import Experiment
from tests.data import commonroad_file


def test_run_writes_trace_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace, plot = tmp_path / "run.jsonl", tmp_path / "run.png"
    lane_keeping = "behaviors.lane_keeping:lane_keeping_graph"
    code = main(
        [
            "simulate",
            "highway_dense",
            "--graph",
            lane_keeping,
            "--duration",
            "2",
            "--trace",
            str(trace),
            "--plot",
            str(plot),
        ]
    )
    assert code == 0
    out = capsys.readouterr()
    assert "duration" in out.out and "FollowLane" in out.out
    assert "[" in out.err  # progress bar
    lines = [json.loads(line) for line in trace.read_text().splitlines()]
    assert len(lines) == 21
    assert lines[0]["t"] == 0.0 and lines[-1]["t"] == pytest.approx(2.0)
    assert lines[0]["path"] == ["LANE_KEEPING", "FollowLane"]
    assert {"collision", "ttc", "headway", "lead_distance", "over_limit", "lanelets"} <= set(lines[0])
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("*.tmp"))


def test_paper_route_runs_under_the_default_graph(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace = tmp_path / "paper.jsonl"
    assert (
        main(
            [
                "simulate",
                "paper_route",
                "--graph",
                "behaviors.graphs:paper_experiment",
                "--trace",
                str(trace),
                "--quiet",
            ]
        )
        == 0
    )
    lines = [json.loads(line) for line in trace.read_text().splitlines()]
    assert {"t", "path"} <= set(lines[0])
    assert lines[0]["path"] == ["AUTOMATED_DRIVING", "URBAN_DRIVING", "FollowEgoLane"]
    assert lines[-1]["path"][-1] == "ParkNearGoal"
    assert "goal reached" in capsys.readouterr().out


def test_a_commonroad_file_runs(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["simulate", str(commonroad_file("USA_US101-3_3_T-1.xml")), "--duration", "1", "--quiet"])
    assert code == 0
    assert "USA_US101" in capsys.readouterr().out


def test_unknown_scenario_lists_the_built_in_ones(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "no_such_scenario"]) == 2
    err = capsys.readouterr().err
    assert "no_such_scenario" in err and "highway_dense" in err and "paper_route" in err


def test_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", str(tmp_path / "absent.xml")]) == 2
    assert "absent.xml" in capsys.readouterr().err


@pytest.mark.parametrize(
    "graph",
    ["no_such_module:graph", "behaviors.lane_keeping:nothing", "nocolon"],
)
def test_graphs_that_fail_to_import_exit_2(graph: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "highway_dense", "--graph", graph, "--quiet"]) == 2
    assert DEFAULT_GRAPH in capsys.readouterr().err


def test_graph_specs_resolve_to_experiments() -> None:
    assert isinstance(load_experiment(DEFAULT_GRAPH), Experiment)
    direct = load_experiment("behaviors.lane_keeping:lane_keeping_graph")
    assert direct.graph.name == "LANE_KEEPING"
