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


def test_main_job_runs_the_paper_route() -> None:
    from arbiter.cli import main

    assert "&& arbiter simulate paper_route" in README.read_text(encoding="utf-8")
    assert main(["simulate", "paper_route", "--quiet"]) == 0
