"""Writer: exact decimals, atomic replacement, schema-valid output for a model built in code."""

from __future__ import annotations

import math
import os
import signal
import stat
import subprocess
import sys
import threading
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.commonroad import (
    Interval,
    Lanelet,
    LaneletSet,
    Obstacle,
    PlanningProblem,
    Rectangle,
    Scenario,
    ScenarioWriteError,
    State,
    read,
    read_bytes,
    to_bytes,
    write,
)
from scenario_library.commonroad import writer as writer_module
from scenario_library.commonroad.model import PLACEHOLDER_DATE
from scenario_library.commonroad.writer import decimal_text

from .support import assert_round_trip, assert_valid_2020a


def _scenario() -> Scenario:
    lanelet = Lanelet(1, [[0.0, 3.5], [50.0, 3.5]], [[0.0, 0.0], [50.0, 0.0]], lanelet_types=("urban",))
    trajectory = tuple(State(t, (5.0 + t, 1.75), orientation=0.0, velocity=10.0) for t in (1, 2))
    car = Obstacle(2, "dynamic", "car", Rectangle(4.5, 1.8), State(0, (5.0, 1.75), 0.0, 10.0), trajectory)
    problem = PlanningProblem(
        3,
        State(0, (0.0, 1.75), orientation=0.0, velocity=8.0, yaw_rate=0.0, slip_angle=0.0),
        (State(Interval(10, 40), LaneletSet((1,)), velocity=Interval(0.0, 14.0)),),
    )
    return Scenario(
        0.1,
        "ZAM_Written-1_1_T-1",
        lanelets={1: lanelet},
        obstacles={2: car},
        planning_problems={3: problem},
        tags=("urban", "single_lane"),
        date="2024-05-01",
    )


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_decimal_text_is_exact_and_has_no_exponent(value: float) -> None:
    text = decimal_text(value)
    assert "e" not in text.lower()
    assert float(text) == value


def test_decimal_text_refuses_non_finite() -> None:
    for value in (math.nan, math.inf):
        with pytest.raises(ScenarioWriteError):
            decimal_text(value)


def test_model_built_in_code_round_trips_and_validates(tmp_path: Path) -> None:
    again = assert_round_trip(_scenario(), tmp_path)
    assert again.date == "2024-05-01"
    dateless = read_bytes(to_bytes(replace(_scenario(), date="")))
    assert dateless.date == PLACEHOLDER_DATE
    path = tmp_path / "direct.xml"
    write(again, path)
    assert_valid_2020a(path, again)
    assert read(path) == again


def test_write_replaces_atomically(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "scenario.xml"
    path.write_bytes(b"old content")

    def interrupted(source: str, target: object) -> None:
        raise OSError("power failure")

    monkeypatch.setattr(writer_module.os, "replace", interrupted)
    with pytest.raises(OSError, match="power failure"):
        write(_scenario(), path)
    assert path.read_bytes() == b"old content"
    assert os.listdir(tmp_path) == ["scenario.xml"]
    monkeypatch.undo()
    write(_scenario(), path)
    assert read(path) == _scenario()
    assert os.listdir(tmp_path) == ["scenario.xml"]


def test_unwritable_model_is_a_write_error() -> None:
    bad = Scenario(0.1, obstacles={1: Obstacle(1, "static", "unknown")})
    with pytest.raises(ScenarioWriteError, match="obstacle 1"):
        to_bytes(bad)
    with pytest.raises(ScenarioWriteError):
        to_bytes(Scenario(math.inf))


def test_written_numbers_are_plain_decimals() -> None:
    lanelet = Lanelet(1, [[1e-7, 1e20], [2.0, 3.0]], [[0.0, 0.0], [1.0, 0.0]])
    data = to_bytes(Scenario(0.1, lanelets={1: lanelet}))
    assert b"<x>0.0000001</x>" in data and b"<y>100000000000000000000.0</y>" in data
    assert np.asarray(lanelet.left_vertices).tolist() == [[1e-7, 1e20], [2.0, 3.0]]


# --- what cannot be written is a ScenarioWriteError naming the element ----------------------


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda s: replace(s, author="a\x01b"), "scenario author holds the character U+0001"),
        (lambda s: replace(s, benchmark_id="X\ud800"), "scenario benchmarkID holds the character U+D800"),
        (lambda s: replace(s, source="\ufffe"), "scenario source holds the character U+FFFE"),
        (
            lambda s: replace(s, lanelets={1: replace(s.lanelets[1], lanelet_types=("urban\x0b",))}),
            "lanelet 1: <laneletType> holds the character U+000B",
        ),
        (lambda s: replace(s, time_step=0.0), "the time step size must be positive, not 0.0"),
        (lambda s: replace(s, time_step=-0.1), "the time step size must be positive, not -0.1"),
        (lambda s: replace(s, time_step=math.nan), "the time step size must be positive, not nan"),
        (
            lambda s: replace(
                s, lanelets={1: Lanelet(1, [[0.0, math.inf], [1.0, 3.0]], [[0.0, 0.0], [1.0, 0.0]])}
            ),
            "lanelet 1: <y>: cannot write the non-finite number inf",
        ),
        (
            lambda s: replace(
                s, obstacles={2: replace(s.obstacles[2], trajectory=(State(-1, (0.0, 0.0), 0.0, 1.0),))}
            ),
            "obstacle 2: a time step must be a non-negative integer, not -1",
        ),
        (lambda s: replace(s, tags=("not a name",)), "scenario tag 'not a name' is not an XML element name"),
    ],
    ids=[
        "control character",
        "lone surrogate",
        "non-character",
        "control character in a lanelet",
        "zero time step",
        "negative time step",
        "NaN time step",
        "infinite coordinate",
        "negative state time step",
        "bad tag",
    ],
)
def test_what_xml_or_commonroad_cannot_hold_is_a_write_error(
    change: object, message: str, tmp_path: Path
) -> None:
    bad = change(_scenario())  # type: ignore[operator]
    path = tmp_path / "scenario.xml"
    path.write_bytes(b"old content")
    with pytest.raises(ScenarioWriteError) as info:
        write(bad, path)
    assert message in str(info.value)
    assert path.read_bytes() == b"old content"
    assert os.listdir(tmp_path) == ["scenario.xml"]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda s: replace(s, obstacles={2: replace(s.obstacles[2], shape=Rectangle(-4.5, 1.8))}),
            "<length>: must be positive",
        ),
        (
            lambda s: replace(s, lanelets={1: replace(s.lanelets[1], successors=(42,))}),
            "reference to undefined lanelet 42",
        ),
        (
            lambda s: replace(s, lanelets={1: replace(s.lanelets[1], lanelet_id=7)}),
            "reference to undefined lanelet 1",
        ),
    ],
    ids=["negative size", "dangling successor", "key and id differ"],
)
def test_the_writer_never_writes_what_the_reader_refuses(change: object, message: str) -> None:
    bad = change(_scenario())  # type: ignore[operator]
    with pytest.raises(ScenarioWriteError, match="the reader would refuse what would be written") as info:
        to_bytes(bad)
    assert message in str(info.value)


@given(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-3, 3),
)
def test_whatever_is_written_reads_back(coordinate: float, size: float, step: int) -> None:
    scenario = _scenario()
    car = scenario.obstacles[2]
    try:
        changed = replace(
            scenario,
            lanelets={1: Lanelet(1, [[0.0, 3.5], [coordinate, 3.5]], [[0.0, 0.0], [50.0, 0.0]])},
            obstacles={2: replace(car, shape=Rectangle(size, 1.8), trajectory=(State(step, (1.0, 2.0)),))},
        )
    except ValueError:
        return  # the model itself refuses the value
    try:
        data = to_bytes(changed)
    except ScenarioWriteError:
        return
    read_bytes(data)


# --- targets: regular files keep their mode, links are followed, the rest written directly ----


def test_a_new_file_gets_the_default_mode_of_the_umask(tmp_path: Path) -> None:
    previous = os.umask(0o022)
    try:
        write(_scenario(), tmp_path / "new.xml")
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "new.xml").stat().st_mode) == 0o644


def test_replacing_a_file_keeps_its_mode(tmp_path: Path) -> None:
    path = tmp_path / "scenario.xml"
    path.write_bytes(b"old")
    path.chmod(0o664)
    write(_scenario(), path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o664
    assert read(path) == _scenario()


def test_a_symlink_is_followed_and_stays(tmp_path: Path) -> None:
    real = tmp_path / "real.xml"
    real.write_bytes(b"old")
    link = tmp_path / "link.xml"
    link.symlink_to(real)
    write(_scenario(), link)
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert read(real) == _scenario()


def test_a_file_with_hard_links_is_rewritten_in_place(tmp_path: Path) -> None:
    first = tmp_path / "first.xml"
    first.write_bytes(b"old content that is longer than nothing")
    second = tmp_path / "second.xml"
    os.link(first, second)
    inode = first.stat().st_ino
    write(_scenario(), second)
    assert first.stat().st_ino == second.stat().st_ino == inode
    assert read(first) == read(second) == _scenario()


def test_a_fifo_is_written_directly_and_stays_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "out.xml"
    os.mkfifo(fifo)
    received: list[bytes] = []

    def drain() -> None:
        with open(fifo, "rb") as handle:
            received.append(handle.read())

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    write(_scenario(), fifo)
    reader.join(timeout=30)
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert received and read_bytes(received[0]) == _scenario()
    assert os.listdir(tmp_path) == ["out.xml"]


def test_a_descriptor_path_is_written_through_the_descriptor() -> None:
    out, into = os.pipe()
    received: list[bytes] = []

    def drain() -> None:
        with os.fdopen(out, "rb") as handle:
            received.append(handle.read())

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    try:
        write(_scenario(), f"/dev/fd/{into}")
    finally:
        os.close(into)
    reader.join(timeout=30)
    assert received and read_bytes(received[0]) == _scenario()


def test_a_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(IsADirectoryError, match="directory"):
        write(_scenario(), tmp_path)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize(
    "failure",
    [OSError(28, "No space left on device"), KeyboardInterrupt()],
    ids=["disk full", "interrupt"],
)
@pytest.mark.parametrize("existing", [True, False], ids=["replacing", "new"])
def test_a_failed_or_interrupted_write_leaves_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: BaseException, existing: bool
) -> None:
    path = tmp_path / "scenario.xml"
    if existing:
        path.write_bytes(b"old content")

    def fail(descriptor: int) -> None:
        raise failure

    monkeypatch.setattr(writer_module.os, "fsync", fail)
    with pytest.raises(type(failure)):
        write(_scenario(), path)
    monkeypatch.undo()
    assert os.listdir(tmp_path) == (["scenario.xml"] if existing else [])
    assert not existing or path.read_bytes() == b"old content"


def _nameless_files_can_be_linked(directory: Path) -> bool:
    """Whether this system lets a nameless (``O_TMPFILE``) file be given a name via ``/proc``."""
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None:
        return False
    descriptor = os.open(directory, flag | os.O_WRONLY, 0o600)
    try:
        os.link(f"/proc/self/fd/{descriptor}", directory / "probe", follow_symlinks=True)
    except OSError:
        return False
    finally:
        os.close(descriptor)
    (directory / "probe").unlink()
    return True


def test_a_write_killed_with_sigkill_leaves_no_temporary_file(tmp_path: Path) -> None:
    if not _nameless_files_can_be_linked(tmp_path):
        pytest.skip("this system refuses to link a nameless O_TMPFILE file (the named fallback is used)")
    program = (
        "import os, sys, time\n"
        "from scenario_library.commonroad import Scenario, write\n"
        "from scenario_library.commonroad import writer\n"
        "def stall(descriptor):\n"
        "    print('writing', flush=True)\n"
        "    time.sleep(60)\n"
        "writer.os.fsync = stall\n"
        "write(Scenario(0.1, 'ZAM_Killed-1_1_T-1'), sys.argv[1])\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", program, str(tmp_path / "scenario.xml")],
        stdout=subprocess.PIPE,
        cwd=Path(__file__).resolve().parents[3],
    )
    assert child.stdout is not None and child.stdout.readline() == b"writing\n"
    child.send_signal(signal.SIGKILL)
    child.wait(timeout=30)
    assert os.listdir(tmp_path) == []
