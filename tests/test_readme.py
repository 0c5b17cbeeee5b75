"""The README stays true: its example runs and its set-up commands name what exists."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_python_examples_run() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks
    namespaces = []
    for block in blocks:
        namespace: dict[str, object] = {}
        exec(block, namespace)
        namespaces.append(namespace)
    decision = next(n["decision"] for n in namespaces if "decision" in n)
    assert decision.path == ("AUTOMATED_DRIVING", "URBAN_DRIVING", "FollowEgoLane")  # type: ignore[attr-defined]


def test_setup_commands_match_ci() -> None:
    text = README.read_text(encoding="utf-8")
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert 'pip install -e ".[test]" && python -m pytest' in text
    assert "python -m pytest" in ci


def test_vocabulary_table_is_current() -> None:
    from behaviors.situation import variable_table

    assert variable_table() in README.read_text(encoding="utf-8")


def test_main_job_is_the_safety_case_on_the_defaults() -> None:
    """The first set-up command ends in the safety case; its defaults are the ones the README states
    (the run itself is `tests/arbiter/test_report.py`'s end-to-end test, on a smaller budget)."""
    from arbiter.cli import build_parser
    from arbiter.safety_case import DEFAULT_EXAMPLES

    text = README.read_text(encoding="utf-8")
    assert "pip install -e . && arbiter safety-case -o case/" in text
    assert f"a campaign of {DEFAULT_EXAMPLES} generated" in text
    args = build_parser().parse_args(["safety-case", "-o", "case/"])
    assert args.graph == "behaviors.graphs:automated_driving" and args.scenario is None
    assert args.examples == DEFAULT_EXAMPLES


def test_paper_route_example_runs() -> None:
    from arbiter.cli import main

    assert "\n    arbiter simulate paper_route\n" in README.read_text(encoding="utf-8")
    assert main(["simulate", "paper_route", "--quiet"]) == 0
