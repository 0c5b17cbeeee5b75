"""The README stays true: its example runs and its set-up commands name what exists."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_python_examples_run() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks
    for block in blocks:
        namespace: dict[str, object] = {}
        exec(block, namespace)
    decision = namespace["decision"]
    assert decision.path == ("AUTOMATED_DRIVING", "URBAN_DRIVING", "FollowEgoLane")  # type: ignore[attr-defined]


def test_setup_commands_match_ci() -> None:
    text = README.read_text(encoding="utf-8")
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert 'pip install -e ".[test]" && python -m pytest' in text
    assert "python -m pytest" in ci
