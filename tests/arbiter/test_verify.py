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


def test_the_driving_graph_prints_what_each_verdict_rests_on(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["--graph", "behaviors.graphs:automated_driving", "--k", "0", "--timeout", "inf"]) == 0
    printed = capsys.readouterr().out
    assert "domain: the domain of 'AUTOMATED_DRIVING', monitored every tick" in printed
    assert "holds because 'SafeStop' is always invocable and its command is assumed to succeed" in printed
    assert "  rests on: commands of SafeStop succeed" in printed
    assert "only if their cost estimator ranks them lowest" in printed


def test_a_domain_other_than_the_roots_own_exits_two(capsys: pytest.CaptureFixture[str]) -> None:
    here = "tests.arbiter.test_verify"
    code = _run(["--graph", f"{here}:guarded", "--domain", f"{here}:narrower"])
    assert code == 2
    error = capsys.readouterr().err
    assert "monitors its own domain" in error and len(error.strip().splitlines()) == 1


def test_each_status_has_its_own_exit_code(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["--graph", "tests.arbiter.test_verify:empty_domain"]) == 5
    assert "overall: vacuous" in capsys.readouterr().out
    assert _run(["--graph", "tests.arbiter.test_verify:cubes", "--k", "0", "--timeout", "0.001"]) == 3
    assert "overall: unknown" in capsys.readouterr().out


def test_the_help_documents_the_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        _run(["--help"])
    printed = " ".join(capsys.readouterr().out.split())
    for words in ("0 all proved", "1 a counterexample", "2 bad input", "3 unknown", "4 bounded", "5 vacuous"):
        assert words in printed


@pytest.mark.parametrize(
    ("source", "message"),
    [
        ("def broken(:\n", "has a syntax error"),
        ("raise RuntimeError('no world')\n", "raised RuntimeError: no world"),
        ("def root():\n    raise ValueError('bad graph')\n", "raised ValueError: bad graph"),
    ],
)
def test_a_module_or_factory_that_fails_exits_two_with_one_line(
    source: str,
    message: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    name = f"graph_under_test_{abs(hash(source))}"
    (tmp_path / f"{name}.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert _run(["--graph", f"{name}:root"]) == 2
    error = capsys.readouterr().err
    assert message in error and len(error.strip().splitlines()) == 1


@pytest.mark.parametrize("timeout", ["0", "-1", "nan"])
def test_a_timeout_must_be_positive(timeout: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["--timeout", timeout]) == 2


def guarded() -> object:
    from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, real

    v = real("v", low=0.0, high=10.0)
    root = PriorityArbitrator("GUARDED", domain=Domain([v]))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    return root


def narrower() -> object:
    from arbitration import Domain, real

    v = real("v", low=0.0, high=10.0)
    return Domain([v], assumptions=[v < 5.0])


def empty_domain() -> object:
    from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, real

    v = real("v", low=0.0, high=10.0)
    root = PriorityArbitrator("EMPTY", domain=Domain([v], assumptions=[v > 20.0]))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    return root


def cubes() -> object:
    from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, integer

    x, y, z = (integer(name, low=1, high=10**6) for name in ("x", "y", "z"))
    root = PriorityArbitrator("CUBES")
    root.add(Behavior("Cube", (x * x * x + y * y * y).eq(z * z * z), command=lambda c: "cube"))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    return root, Domain([x, y, z])


def test_an_unusable_json_path_is_refused_before_the_proofs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from arbiter.cli import main

    missing = tmp_path / "no_such_dir" / "out.json"
    assert main(["verify", "--json", str(missing)]) == 2
    captured = capsys.readouterr()
    assert "--json" in captured.err
    assert "no_undefined_state" not in captured.out, "no proof ran"
