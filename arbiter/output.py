"""Output paths of the command line: checked before a run, written without clobbering the target.

A target is one of three kinds:

- ``stdout``: ``-``, or a path that is the process's own standard output (``/dev/stdout``, or the
  file stdout is redirected to). It is written through ``sys.stdout`` and never reopened, so it
  never truncates what was already printed.
- ``stream``: an existing non-regular file (a FIFO, a terminal). It is opened and written directly;
  a FIFO without a reader is an error, not a hang.
- ``file``: a regular file or a new name. `atomic_output` writes it with
  `scenario_library.temporary_files.replace_atomically`, the project's one atomic writer: a
  temporary file in the same directory, synced and renamed over the target, so readers never see
  half a file; an existing file keeps its mode, a new one gets ``0o666`` less the umask; a file
  with several hard links is rewritten in place once complete, so that every name keeps seeing one
  file. `streaming_output` writes in place like the shell's ``>``: every flushed line is on disk at
  once (a trace survives any interruption).

A symlink is followed, so the link stays and its target is written. A target that is the same file
(the same inode: the path, a hard link or a symlink to it) as an input of the run is refused. Every
check raises `OutputError`, a `UsageError` (exit code 2) whose one line names the option and path.

Temporary files are nameless while written where the system allows, else named
``.NAME.PID.RANDOM.tmp`` and removed in a ``finally`` after any exception or handled signal; the
next write to the same target removes those a killed process left.
"""

from __future__ import annotations

import errno
import os
import stat
import sys
import time
from collections.abc import Collection, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Literal, cast, overload

from arbiter.errors import UsageError
from scenario_library.temporary_files import replace_atomically

__all__ = [
    "FIFO_WAIT",
    "Kind",
    "OutputError",
    "OutputTarget",
    "atomic_output",
    "check_output",
    "check_outputs",
    "silence_stdout",
    "streaming_output",
    "write_text",
]

Kind = Literal["stdout", "stream", "file"]

FIFO_WAIT = 5.0
"""Seconds a FIFO output waits for a reader to open it before the command gives up."""


class OutputError(UsageError):
    """An output path that cannot be written, or that names an input of the run."""


@dataclass(frozen=True, slots=True)
class OutputTarget:
    """A checked output: the option it came from, the path as given, its kind and the real path."""

    option: str
    given: str
    kind: Kind
    path: Path

    @property
    def suffix(self) -> str:
        """The lower-case extension of the path as given (``""`` for stdout)."""
        return "" if self.kind == "stdout" else Path(self.given).suffix.lower()


def _identity(path: Path | str | int) -> tuple[int, int] | None:
    try:
        info = os.fstat(path) if isinstance(path, int) else os.stat(path)
    except (OSError, ValueError):
        return None
    return info.st_dev, info.st_ino


def _is_stdout(path: Path) -> bool:
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return False
    own = _identity(fd)
    return own is not None and own == _identity(path)


def check_output(
    given: str,
    option: str,
    *,
    suffixes: Collection[str] = (),
    inputs: Sequence[Path] = (),
    allow_stdout: bool = True,
) -> OutputTarget:
    """The target ``given`` names, checked: `OutputError` if it cannot be written.

    ``suffixes`` are the extensions accepted for a file (any when empty); ``inputs`` are the files
    the run reads, which no output may be.
    """
    where = f"{option} {given!r}"
    if given == "-":
        if not allow_stdout:
            raise OutputError(f"{where}: this output cannot go to standard output")
        return OutputTarget(option, given, "stdout", Path("-"))
    if not given:
        raise OutputError(f"{option}: empty path")
    try:
        info: os.stat_result | None = os.stat(given)  # follows links, /proc's magic ones too
    except FileNotFoundError:
        info = None
    except OSError as error:
        raise OutputError(f"{where}: {error.strerror}") from None
    if info is not None and _is_stdout(Path(given)):
        if not allow_stdout:
            raise OutputError(f"{where}: this output cannot go to standard output")
        return OutputTarget(option, given, "stdout", Path(given))
    for source in inputs:
        if info is not None and (info.st_dev, info.st_ino) == _identity(source):
            raise OutputError(f"{where} is the input {str(source)!r}: refusing to overwrite it")
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise OutputError(f"{where} is a directory")
    if info is not None and not stat.S_ISREG(info.st_mode):
        if not os.access(given, os.W_OK):
            raise OutputError(f"{where}: not writable")
        return OutputTarget(option, given, "stream", Path(given))
    real = Path(os.path.realpath(given))
    suffix = Path(given).suffix.lower()
    if suffixes and suffix not in suffixes:
        known = ", ".join(sorted(suffixes))
        raise OutputError(f"{where}: unknown extension {suffix or '(none)'!r}; use one of {known}")
    parent = real.parent
    if not parent.is_dir():
        raise OutputError(f"{where}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{where}: directory {str(parent)!r} is not writable")
    if info is not None and not os.access(real, os.W_OK):
        raise OutputError(f"{where}: not writable")
    return OutputTarget(option, given, "file", real)


def check_outputs(targets: Sequence[OutputTarget]) -> None:
    """`OutputError` when two outputs are the same file (two streams on stdout are fine)."""
    seen: dict[tuple[int, int] | Path, OutputTarget] = {}
    for target in targets:
        if target.kind == "stdout":
            continue
        key = _identity(target.path) or target.path
        if key in seen:
            first = seen[key]
            raise OutputError(f"{target.option} {target.given!r} is also {first.option} {first.given!r}")
        seen[key] = target


def _open_stream(target: OutputTarget, binary: bool) -> IO[str] | IO[bytes]:
    """A non-regular target opened for writing; a FIFO without a reader fails after `FIFO_WAIT`."""
    deadline = time.monotonic() + FIFO_WAIT
    while True:
        try:
            fd = os.open(target.path, os.O_WRONLY | os.O_NONBLOCK | os.O_CLOEXEC)
            break
        except OSError as error:
            if error.errno != errno.ENXIO:
                raise OutputError(f"{target.option} {target.given!r}: {error.strerror}") from None
            if time.monotonic() >= deadline:
                message = f"no process reads this FIFO (waited {FIFO_WAIT:g} s)"
                raise OutputError(f"{target.option} {target.given!r}: {message}") from None
            time.sleep(0.02)
    os.set_blocking(fd, True)
    if binary:
        return os.fdopen(fd, "wb")
    return os.fdopen(fd, "w", encoding="utf-8")


def _stdout(binary: bool) -> IO[str] | IO[bytes]:
    return sys.stdout.buffer if binary else sys.stdout


@overload
def atomic_output(
    target: OutputTarget, *, binary: Literal[False] = False
) -> AbstractContextManager[IO[str]]: ...
@overload
def atomic_output(target: OutputTarget, *, binary: Literal[True]) -> AbstractContextManager[IO[bytes]]: ...
def atomic_output(target: OutputTarget, *, binary: bool = False) -> AbstractContextManager[IO[Any]]:
    """A handle on ``target``; a regular file is replaced only when the block ends without error."""
    return _atomic_output(target, binary)


@contextmanager
def _atomic_output(target: OutputTarget, binary: bool) -> Iterator[IO[Any]]:
    if target.kind == "stdout":
        handle = _stdout(binary)
        yield handle
        handle.flush()
        return
    if target.kind == "stream":
        with _open_stream(target, binary) as stream:
            yield stream
        return
    with replace_atomically(target.path, encoding=None if binary else "utf-8") as handle:
        yield handle


@contextmanager
def streaming_output(target: OutputTarget) -> Iterator[IO[str]]:
    """A text handle that writes in place (like ``>``); the caller flushes after each whole line."""
    if target.kind == "stdout":
        yield sys.stdout
        sys.stdout.flush()
        return
    if target.kind == "stream":
        stream = _open_stream(target, binary=False)
    else:
        try:
            stream = open(target.path, "w", encoding="utf-8")  # noqa: SIM115 - closed below
        except OSError as error:
            raise OutputError(f"{target.option} {target.given!r}: {error.strerror}") from None
    with cast(IO[str], stream) as handle:
        yield handle


def silence_stdout() -> None:
    """After a reader closed stdout: point it at the null device so the exit flush stays quiet."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (OSError, ValueError, AttributeError):
        pass


def write_text(given: str, option: str, text: str, *, suffixes: Collection[str] = ()) -> OutputTarget:
    """Check ``given`` and write ``text`` to it with `atomic_output`; `OutputError` if unusable."""
    target = check_output(given, option, suffixes=suffixes)
    with atomic_output(target) as handle:
        handle.write(text)
    return target
