"""Output targets: files replaced atomically with their mode, streams written directly, inputs refused.

Only files, FIFOs and links in ``tmp_path``: never a real device node.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from arbiter import output
from arbiter.errors import UsageError
from arbiter.output import (
    OutputError,
    atomic_output,
    check_output,
    check_outputs,
    streaming_output,
    write_text,
)


def _write(target: Path, text: str) -> None:
    with atomic_output(check_output(str(target), "--out")) as handle:
        handle.write(text)


def _reader(fifo: Path, into: list[bytes]) -> threading.Thread:
    thread = threading.Thread(target=lambda: into.append(fifo.read_bytes()), daemon=True)
    thread.start()
    return thread


def test_a_new_file_gets_the_umask_mode_and_no_temporary_is_left(tmp_path: Path) -> None:
    target = tmp_path / "report.json"
    _write(target, "{}")
    umask = os.umask(0)
    os.umask(umask)
    assert target.read_text() == "{}"
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_an_existing_file_keeps_its_mode(tmp_path: Path) -> None:
    target = tmp_path / "report.json"
    target.write_text("old")
    target.chmod(0o664)
    _write(target, "new")
    assert target.read_text() == "new" and stat.S_IMODE(target.stat().st_mode) == 0o664


def test_a_symlink_is_followed_and_stays(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    _write(link, "new")
    assert link.is_symlink() and real.read_text() == "new"


def test_a_hard_link_stays_one_file(tmp_path: Path) -> None:
    first = tmp_path / "a.json"
    first.write_text("old")
    second = tmp_path / "b.json"
    os.link(first, second)
    _write(second, "new")
    assert first.read_text() == "new" and first.stat().st_ino == second.stat().st_ino


def test_a_fifo_is_written_directly_and_stays_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    thread = _reader(fifo, got)
    target = check_output(str(fifo), "--out")
    assert target.kind == "stream"
    with atomic_output(target) as handle:
        handle.write("line\n")
    thread.join(10)
    assert got == [b"line\n"] and stat.S_ISFIFO(fifo.stat().st_mode)


def test_a_fifo_without_a_reader_fails_instead_of_hanging(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(output, "FIFO_WAIT", 0.1)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with (
        pytest.raises(OutputError, match=r"--out .*pipe.*no process reads this FIFO"),
        streaming_output(check_output(str(fifo), "--out")),
    ):
        pass


def test_an_exception_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "report.json"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_output(check_output(str(target), "--out")) as handle:
        handle.write("half")
        raise RuntimeError("broken")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_temporaries_of_dead_writers_are_removed_and_live_ones_kept(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead = int(done.stdout)
    target = tmp_path / "report.json"
    stale = tmp_path / f".report.json.{dead}.00000000.tmp"
    alive = tmp_path / f".report.json.{os.getppid()}.00000000.tmp"
    other = tmp_path / f".other.json.{dead}.00000000.tmp"
    for leftover in (stale, alive, other):
        leftover.write_text("partial")
    _write(target, "{}")
    assert not stale.exists() and alive.exists() and other.exists()


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("missing/out.json", "directory .* does not exist"),
        ("folder", "is a directory"),
        ("out.txt", "unknown extension '.txt'; use one of .json, .jsonl"),
        ("out", "unknown extension '\\(none\\)'"),
        ("", "empty path"),
    ],
)
def test_unusable_paths_are_usage_errors_naming_option_and_path(
    tmp_path: Path, name: str, message: str
) -> None:
    (tmp_path / "folder").mkdir()
    given = str(tmp_path / name) if name else ""
    with pytest.raises(UsageError, match=message) as caught:
        check_output(given, "--trace", suffixes={".json", ".jsonl"})
    assert "\n" not in str(caught.value) and "--trace" in str(caught.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any directory")
def test_an_unwritable_directory_is_refused(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(OutputError, match="not writable"):
        check_output(str(locked / "out.json"), "--out")


def test_an_input_is_refused_by_name_link_and_hard_link(tmp_path: Path) -> None:
    scenario = tmp_path / "x.xml"
    scenario.write_text("<commonRoad/>")
    link = tmp_path / "link.xml"
    link.symlink_to(scenario)
    hard = tmp_path / "hard.xml"
    os.link(scenario, hard)
    for given in (scenario, link, hard, tmp_path / "." / "x.xml"):
        with pytest.raises(OutputError, match=r"is the input .*x.xml.*refusing to overwrite it"):
            check_output(str(given), "--trace", inputs=[scenario])
    assert scenario.read_text() == "<commonRoad/>"


def test_two_outputs_on_one_file_are_refused(tmp_path: Path) -> None:
    first = check_output(str(tmp_path / "a.json"), "--trace")
    second = check_output(str(tmp_path / "a.json"), "--json")
    with pytest.raises(OutputError, match=r"--json .* is also --trace"):
        check_outputs([first, second])
    check_outputs([check_output("-", "--trace"), check_output("-", "--json")])


def test_dash_is_stdout_unless_refused() -> None:
    assert check_output("-", "--trace").kind == "stdout"
    with pytest.raises(OutputError, match="--plot '-': this output cannot go to standard output"):
        check_output("-", "--plot", allow_stdout=False)


def test_write_text_checks_then_writes(tmp_path: Path) -> None:
    target = tmp_path / "report.json"
    assert write_text(str(target), "--json", "{}\n").kind == "file"
    assert target.read_text() == "{}\n"
    with pytest.raises(OutputError, match=r"--json .*is a directory"):
        write_text(str(tmp_path), "--json", "{}\n")
