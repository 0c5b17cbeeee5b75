"""``arbiter fuzz --baseline``: two graph versions on the same scenarios, differences kept."""

from __future__ import annotations

from pathlib import Path

import pytest

from arbiter.cli import main
from arbitration import FALSE, Behavior, PriorityArbitrator
from behaviors.graphs import situation
from behaviors.situation import DOMAIN
from property_tests import corpus

__all__ = ["situation", "stuck"]


def test_a_baseline_run_lists_and_keeps_the_differences(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    keep = tmp_path / "differences"
    code = main(
        [
            "fuzz",
            "--graph",
            "behaviors.graphs:paper_experiment",
            "--baseline",
            "behaviors.graphs:automated_driving",
            "--examples",
            "1",
            "--duration",
            "2",
            "--keep",
            str(keep),
            "--quiet",
        ]
    )
    out = capsys.readouterr().out
    assert "1 of 1 runs differ" in out and "behaviors part at t=0.0 s" in out, out
    (entry_file,) = sorted(keep.glob("*.json"))
    assert f"arbiter replay {entry_file}" in out
    entry = corpus.read_entry(entry_file)
    assert entry.graph == "behaviors.graphs:paper_experiment" and entry.duration == 2.0
    assert code == (1 if "FAILS" in out else 0)


@pytest.mark.parametrize(
    "extra",
    [
        ["--baseline", "behaviors.graphs:no_such_graph"],
        ["--baseline", "behaviors.graphs:automated_driving", "--workers", "2"],
    ],
)
def test_bad_baseline_options_exit_two(
    extra: list[str], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code = main(["fuzz", "--examples", "1", "--db", str(tmp_path / "c.sqlite"), "--quiet", *extra])
    assert code == 2
    assert "arbiter fuzz:" in capsys.readouterr().out


def stuck() -> PriorityArbitrator:
    """A graph with nothing to choose: every run ends in an undefined state at its first tick."""
    root = PriorityArbitrator("STUCK", domain=DOMAIN)
    root.add(Behavior("Never", invocation=FALSE, command=lambda context: None))
    return root


def test_a_campaign_keeps_each_failure_shrunk(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    keep = tmp_path / "kept"
    argv = ["fuzz", "--graph", "tests.arbiter.test_fuzz:stuck", "--examples", "3", "--duration", "1"]
    code = main([*argv, "--db", str(tmp_path / "c.sqlite"), "--keep", str(keep), "--quiet"])
    out = capsys.readouterr().out
    assert code == 1
    entries = {corpus.read_entry(p).property: p for p in keep.glob("*.json")}
    assert set(entries) == {"command_every_tick", "goal_or_safe_stop"}, out
    entry = corpus.read_entry(entries["command_every_tick"])
    assert entry.seed == 0 and entry.graph == "tests.arbiter.test_fuzz:stuck"
    smallest = entry.scenario(keep)
    assert not smallest.obstacles and len(smallest.lanelets) == 1, "shrunk to one empty lane"
    assert f"arbiter replay {entries['command_every_tick']}" in out
