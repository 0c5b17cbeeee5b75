"""``python -m arbiter`` is the same command line as the ``arbiter`` script."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_python_dash_m_arbiter_prints_the_help() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "arbiter", "--help"], capture_output=True, text=True, cwd=REPO, check=False
    )
    assert done.returncode == 0, done.stderr
    assert "usage: arbiter" in done.stdout
    for command in ("verify", "simulate"):
        assert command in done.stdout


def test_no_command_prints_the_help_and_exits_2() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "arbiter"], capture_output=True, text=True, cwd=REPO, check=False
    )
    assert done.returncode == 2
    assert "usage: arbiter" in done.stdout
