"""``arbiter simulate``: runs, traces, plots, and nothing lost to bad paths, signals or pipes.

Outputs go to files, FIFOs and links in ``tmp_path`` only, never to a real device node.
"""

from __future__ import annotations

import dataclasses
import errno
import json
import math
import os
import shutil
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from arbiter.cli import main
from arbiter.simulate import DEFAULT_GRAPH, load_experiment
from scenario_library import library
from scenario_library.commonroad import write
from simulation.closed_loop import Experiment
from tests.data import commonroad_file
from tests.simulation.roads import scenario as road_scenario

ROOT = Path(__file__).resolve().parents[2]


def arbiter(*args: str, **options: object) -> subprocess.Popen[str]:
    """``python -m arbiter ARGS`` in a child process, this checkout first on the path."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(  # type: ignore[call-overload, no-any-return]
        [sys.executable, "-m", "arbiter", *args], env=env, text=True, **options
    )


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


def test_paper_route_runs_under_the_paper_graph(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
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


def long_run(trace: str) -> subprocess.Popen[str]:
    """A ten-minute run of ``highway_dense`` tracing to ``trace``, its output piped back."""
    return arbiter(
        *("simulate", "highway_dense", "--duration", "600", "--ignore-goal", "--trace", trace, "--quiet"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def _trace_lines(path: Path) -> list[dict[str, object]]:
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_keeps_the_summary_and_every_tick(tmp_path: Path, signum: int, code: int) -> None:
    trace = tmp_path / "t.jsonl"
    child = long_run(str(trace))
    try:
        deadline = time.monotonic() + 120
        while (not trace.exists() or trace.read_text().count("\n") < 3) and time.monotonic() < deadline:
            assert child.poll() is None, child.communicate()
            time.sleep(0.05)
        # Every line on disk is whole while the run goes on.
        assert all(isinstance(line, dict) for line in _trace_lines(trace))
        child.send_signal(signum)
        out, err = child.communicate(timeout=120)
    finally:
        child.kill()
    assert child.returncode == code, err
    assert "Traceback" not in err
    assert "interrupted after" in out
    lines = _trace_lines(trace)
    assert f"trace: {trace} ({len(lines)} ticks)" in out
    assert [line["step"] for line in lines] == list(range(len(lines)))


def test_a_reader_that_closes_the_trace_pipe_ends_the_run_quietly() -> None:
    child = long_run("-")
    try:
        assert child.stdout is not None
        first = json.loads(child.stdout.readline())
        child.stdout.close()
        _, err = child.communicate(timeout=120)
    finally:
        child.kill()
    assert first["step"] == 0
    assert child.returncode == 141 and "Traceback" not in err and "Broken pipe" not in err


@pytest.mark.parametrize("command", [["simulate", "cut_in", "--duration", "1", "--quiet"], ["verify"]])
def test_a_closed_stdout_ends_any_command_quietly(command: list[str]) -> None:
    read_end, write_end = os.pipe()
    os.close(read_end)  # nobody will ever read what the command prints
    child = arbiter(*command, stdout=write_end, stderr=subprocess.PIPE)
    os.close(write_end)
    _, err = child.communicate(timeout=120)
    assert child.returncode == 141, err
    assert "Traceback" not in err and "BrokenPipeError" not in err


@pytest.mark.parametrize("stdout_kind", ["file", "pipe"])
def test_trace_to_dev_stdout_keeps_the_summary(stdout_kind: str, tmp_path: Path) -> None:
    captured = tmp_path / "out.txt"
    with captured.open("w") as into_file:
        child = arbiter(
            *("simulate", "cut_in", "--duration", "1", "--quiet", "--trace", "/dev/stdout"),
            stdout=into_file if stdout_kind == "file" else subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        out, err = child.communicate(timeout=120)
    assert child.returncode == 0, err
    text = captured.read_text() if stdout_kind == "file" else out
    assert len([json.loads(line) for line in text.splitlines()]) == 11
    assert "duration after 1.0 s" in err  # the summary, on stderr beside a trace on stdout


def test_trace_into_a_fifo_streams_whole_lines(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fifo = tmp_path / "trace"
    os.mkfifo(fifo)
    got: list[str] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()), daemon=True)
    reader.start()
    assert main(["simulate", "cut_in", "--duration", "1", "--quiet", "--trace", str(fifo)]) == 0
    reader.join(30)
    assert len([json.loads(line) for line in got[0].splitlines()]) == 11
    assert stat.S_ISFIFO(fifo.stat().st_mode)


def test_an_existing_trace_keeps_its_mode(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace = tmp_path / "t.jsonl"
    trace.write_text("old\n")
    trace.chmod(0o664)
    assert main(["simulate", "cut_in", "--duration", "0.5", "--quiet", "--trace", str(trace)]) == 0
    assert stat.S_IMODE(trace.stat().st_mode) == 0o664 and len(_trace_lines(trace)) == 6


@pytest.mark.parametrize(
    ("option", "name", "message"),
    [
        ("--trace", "missing/t.jsonl", "does not exist"),
        ("--trace", "folder", "is a directory"),
        ("--trace", "t.txt", "unknown extension '.txt'"),
        ("--plot", "missing/p.png", "does not exist"),
        ("--plot", "folder", "is a directory"),
        ("--plot", "p.docx", "unknown extension '.docx'"),
        ("--plot", "-", "cannot go to standard output"),
    ],
)
def test_bad_output_paths_exit_2_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: str, name: str, message: str
) -> None:
    (tmp_path / "folder").mkdir()
    given = name if name == "-" else str(tmp_path / name)
    assert main(["simulate", "cut_in", "--quiet", option, given]) == 2
    out, err = capsys.readouterr()
    assert out == "" and message in err and option in err and err.count("\n") == 1


def test_an_output_that_is_the_input_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = tmp_path / "x.xml"
    shutil.copyfile(library.path("cut_in"), source)
    hard = tmp_path / "hard.jsonl"
    os.link(source, hard)
    link = tmp_path / "link.png"
    link.symlink_to(source)
    before = source.read_bytes()
    for option, given in (("--trace", source), ("--trace", hard), ("--plot", link), ("--plot", source)):
        assert main(["simulate", str(source), "--quiet", option, str(given)]) == 2
        out, err = capsys.readouterr()
        assert out == "" and "is the input" in err
    assert main(["simulate", "cut_in", "--quiet", "--trace", str(library.path("cut_in"))]) == 2
    assert source.read_bytes() == before and stat.S_ISLNK(link.lstat().st_mode)


@pytest.mark.parametrize(
    ("option", "value"),
    [("--duration", v) for v in ("-5", "0", "nan", "inf", "-inf", "x")]
    + [("--seed", "-1"), ("--seed", "1.5")],
)
def test_durations_and_seeds_are_validated(
    option: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exited:
        main(["simulate", "cut_in", option, value])
    assert exited.value.code == 2
    assert option in capsys.readouterr().err


def test_built_in_names_are_never_shadowed_by_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cut_in").mkdir()
    (tmp_path / "highway_dense").write_text("not a scenario")
    for name in ("cut_in", "highway_dense"):
        assert main(["simulate", name, "--duration", "0.2", "--quiet"]) == 0
        assert f"scenario: built-in {library.path(name)}" in capsys.readouterr().out
    assert main(["simulate", "--builtin", "cut_in", "--duration", "0.2", "--quiet"]) == 0
    capsys.readouterr()
    assert main(["simulate", "./cut_in", "--quiet"]) == 2
    assert "scenario file './cut_in' is a directory" in capsys.readouterr().err
    (tmp_path / "mine").write_text("x")
    assert main(["simulate", "mine", "--quiet"]) == 2
    assert "no built-in scenario 'mine'; to read the file 'mine', write ./mine" in capsys.readouterr().err
    assert main(["simulate", "cut_in", "--builtin", "cut_in"]) == 2
    assert main(["simulate"]) == 2
    assert main(["simulate", "--builtin", "./cut_in"]) == 2
    assert "--builtin: no built-in scenario './cut_in'" in capsys.readouterr().err


@pytest.mark.parametrize("name", library.names())
def test_the_default_graph_drives_every_built_in(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    trace = tmp_path / "t.jsonl"
    assert main(["simulate", name, "--duration", "4", "--quiet", "--trace", str(trace)]) == 0
    assert DEFAULT_GRAPH == "behaviors.graphs:automated_driving"
    stops = [line for line in _trace_lines(trace) if line["behavior"] == "SafeStop"]
    if name == "lost_route":  # the scenario made for the fallback: the ego leaves its route at once
        assert stops
    else:
        assert stops == []


def test_an_ego_off_the_road_is_warned_about_on_stderr(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "off.xml"
    write(road_scenario(ego=(20.0, 40.0, 0.0)), path)
    main(["simulate", str(path), "--duration", "0.5", "--quiet"])
    assert "warning: the ego starts off the road at (20.0, 40.0)" in capsys.readouterr().err


@pytest.mark.parametrize("absurd", ["coordinate", "time_step"])
def test_absurd_worlds_end_as_a_clear_error(
    absurd: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    world = (
        road_scenario(ego=(1e308, 1.75, 10.0))
        if absurd == "coordinate"
        else dataclasses.replace(road_scenario(), time_step=1e300)
    )
    path = tmp_path / "absurd.xml"
    write(world, path)
    code = main(["simulate", str(path), "--duration", "1", "--quiet"])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    # Refused by the reader (exit 2) or by the simulator's set-up (exit 1), always with a reason.
    assert (code == 1 and "not a plausible world" in out) or (code == 2 and "absurd.xml" in err)


def test_a_trace_that_cannot_be_written_stops_the_run_and_keeps_the_rest(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import arbiter.simulate as command

    lines: list[str] = []
    real = command.trace_line

    def filling_up(record: object) -> str:
        if len(lines) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        lines.append(real(record))
        return lines[-1]

    monkeypatch.setattr(command, "trace_line", filling_up)
    trace = tmp_path / "t.jsonl"
    assert main(["simulate", "cut_in", "--duration", "5", "--quiet", "--trace", str(trace)]) == 1
    out, err = capsys.readouterr()
    assert f"--trace {str(trace)!r}: No space left on device" in err
    assert "(3 ticks)" in out and len(_trace_lines(trace)) == 3


def test_a_trace_line_is_json_whatever_the_values() -> None:
    import enum

    import numpy as np

    from arbiter.simulate import trace_line

    class Side(enum.Enum):
        LEFT = 1

    class Record:
        def to_dict(self) -> dict[str, object]:
            return {"a": math.inf, "b": [math.nan, np.float64(-np.inf)], "c": Side.LEFT, "d": np.int64(3)}

    assert json.loads(trace_line(Record())) == {"a": "inf", "b": ["nan", "-inf"], "c": "Side.LEFT", "d": 3.0}
