"""The one atomic writer: each kind of target, modes, temporaries (a dead writer's go, a live one's stay)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from scenario_library import temporary_files
from scenario_library.commonroad import write
from scenario_library.library import load
from scenario_library.temporary_files import remove_stale, replace_atomically, temporary_beside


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


@pytest.mark.parametrize("nameless", [True, False], ids=["nameless first", "named"])
def test_a_replaced_file_keeps_its_mode_and_leaves_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, nameless: bool
) -> None:
    # A nameless (O_TMPFILE) file that the system refuses to name is copied into a named one.
    monkeypatch.setitem(temporary_files._ANONYMOUS, "works", nameless and hasattr(os, "O_TMPFILE"))
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    target.chmod(0o640)
    with replace_atomically(target) as handle:
        handle.write(b"new " * 100_000)
    assert target.read_bytes() == b"new " * 100_000
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert os.listdir(tmp_path) == ["out.bin"]


def test_a_given_mode_wins_over_the_umask_and_the_old_file(tmp_path: Path) -> None:
    old, new = tmp_path / "old.json", tmp_path / "new.json"
    old.write_text("{}")
    old.chmod(0o600)
    previous = os.umask(0o077)
    try:
        for target in (old, new):
            with replace_atomically(target, mode=0o644, encoding="utf-8") as handle:
                handle.write("[]")
    finally:
        os.umask(previous)
    for target in (old, new):
        assert target.read_text() == "[]" and stat.S_IMODE(target.stat().st_mode) == 0o644


def test_a_hard_linked_file_is_rewritten_only_once_the_content_is_complete(tmp_path: Path) -> None:
    first, second = tmp_path / "a.txt", tmp_path / "b.txt"
    first.write_text("old")
    os.link(first, second)
    with pytest.raises(RuntimeError), replace_atomically(second, encoding="utf-8") as handle:
        handle.write("half")
        raise RuntimeError("broken")
    assert first.read_text() == "old"
    with replace_atomically(second, encoding="utf-8") as handle:
        handle.write("new")
    assert first.read_text() == "new" and first.stat().st_ino == second.stat().st_ino
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "b.txt"]


def test_a_fifo_is_written_directly_and_a_directory_refused(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()), daemon=True)
    reader.start()
    with replace_atomically(fifo) as handle:
        handle.write(b"line\n")
    reader.join(timeout=30)
    assert received == [b"line\n"] and stat.S_ISFIFO(fifo.stat().st_mode)
    with pytest.raises(IsADirectoryError, match="cannot write to a directory"), replace_atomically(tmp_path):
        pass
    assert os.listdir(tmp_path) == ["pipe"]
