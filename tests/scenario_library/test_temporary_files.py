"""Temporary files a killed writer left are removed by the next write; a live writer's are kept."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from scenario_library.commonroad import write
from scenario_library.library import load
from scenario_library.temporary_files import remove_stale, temporary_beside


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_a_killed_writers_temporary_goes_a_live_writers_stays(tmp_path: Path) -> None:
    target = tmp_path / "s.xml"
    dead = tmp_path / f".s.xml.{_dead_pid()}.0a1b2c3d.tmp"
    with subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"]) as live_writer:
        try:
            live = tmp_path / f".s.xml.{live_writer.pid}.0a1b2c3d.tmp"
            other = tmp_path / ".other.xml.1.0a1b2c3d.tmp"
            for path in (dead, live, other):
                path.write_bytes(b"half a file")
            write(load("cut_in"), target)
            assert not dead.exists(), "left by a process that no longer runs"
            assert live.exists() and other.exists()
            assert target.read_bytes().startswith(b"<?xml")
        finally:
            live_writer.kill()


def test_a_temporary_name_carries_the_process_id_and_lies_beside_the_target(tmp_path: Path) -> None:
    name = temporary_beside(tmp_path / "t.jsonl")
    assert name.parent == tmp_path and name.name.startswith(".t.jsonl.") and name.suffix == ".tmp"
    assert not name.exists()
    remove_stale(tmp_path / "missing" / "t.jsonl")  # no such directory: nothing to do
