"""Replacing a file so that readers never see half of it and a killed writer leaves nothing behind.

`replace_atomically` is the one way the project writes a file whole (the CommonRoad writer, the
command line's outputs, the regression corpus). What it does depends on what the path is when the
write starts:

- a regular file, or no file yet: the content goes to a temporary file in the same directory,
  synced to disk, which then takes the target's name, so the old file stays intact until the new
  one is complete. The new file keeps the old one's permissions (and owner, where allowed); a new
  one gets ``0o666`` less the umask, unless a ``mode`` is given;
- a symlink is followed: the file it points to is replaced, the link stays;
- a regular file with several hard links is rewritten in place once the content is complete, so
  that every name keeps seeing one file (an error inside the block leaves it as it was; the copy
  itself is not atomic);
- anything else (a FIFO, a character device) is opened and written directly: never replaced by a
  regular file;
- a directory is an `IsADirectoryError`.

The temporary file has no name while it is written (Linux ``O_TMPFILE``) where the system lets such
a file be named afterwards, so even SIGKILL leaves none behind. Elsewhere it is named
``.NAME.PID.RANDOM.tmp``: a ``finally`` removes it after any exception or handled signal, and the
next write to the same target removes those of processes that no longer run and keeps those of live
ones (another writer at work).
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from typing import IO, Any, overload

__all__ = ["remove_stale", "replace_atomically", "temporary_beside"]


def temporary_beside(path: Path) -> Path:
    """A fresh temporary name beside ``path`` (nothing is created), after removing stale ones."""
    remove_stale(path)
    return path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def remove_stale(path: Path) -> None:
    """Delete temporary files of ``path`` left by writers that no longer run."""
    for leftover in path.parent.glob(f".{path.name}.*.tmp"):
        pid_text = leftover.name[len(path.name) + 2 :].split(".", 1)[0]
        if not pid_text.isdigit() or int(pid_text) == os.getpid():
            continue
        try:
            os.kill(int(pid_text), 0)
        except ProcessLookupError:
            leftover.unlink(missing_ok=True)
        except OSError:
            continue  # a running process of another user: not ours to judge


@overload
def replace_atomically(
    path: str | os.PathLike[str], *, mode: int | None = None, encoding: None = None
) -> AbstractContextManager[IO[bytes]]: ...
@overload
def replace_atomically(
    path: str | os.PathLike[str], *, mode: int | None = None, encoding: str
) -> AbstractContextManager[IO[str]]: ...
def replace_atomically(
    path: str | os.PathLike[str], *, mode: int | None = None, encoding: str | None = None
) -> AbstractContextManager[IO[Any]]:
    """A handle (binary, or text in ``encoding``) whose content becomes the file at ``path`` when
    the block ends without error; see the module for each kind of target.

    ``mode`` gives the file these permissions whatever the umask or the old file's (the corpus'
    package data must stay readable by all).

    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> with replace_atomically(folder / "a.txt", encoding="utf-8") as handle:
    ...     _ = handle.write("whole")
    >>> (folder / "a.txt").read_text(), sorted(p.name for p in folder.iterdir())
    ('whole', ['a.txt'])
    """
    return _replacing(Path(path), mode, encoding)


@contextmanager
def _replacing(path: Path, mode: int | None, encoding: str | None) -> Iterator[IO[Any]]:
    real = Path(os.path.realpath(path))
    try:
        info: os.stat_result | None = os.stat(real)
    except FileNotFoundError:
        info = None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise IsADirectoryError(errno.EISDIR, "cannot write to a directory", str(path))
    if info is not None and not stat.S_ISREG(info.st_mode):
        with open(real, "w" if encoding else "wb", encoding=encoding) as direct:  # a FIFO, a device
            yield direct
        return
    temporary = temporary_beside(real)
    descriptor = _nameless(real.parent)
    nameless = descriptor is not None
    if descriptor is None:
        descriptor = _named(temporary)
    try:
        _take_over(descriptor, info, mode)
        with open(descriptor, "w" if encoding else "wb", encoding=encoding, closefd=False) as handle:
            yield handle
        os.fsync(descriptor)
        if info is not None and info.st_nlink > 1:
            _rewrite_in_place(descriptor, real, mode)
            return
        if nameless:
            _give_name(descriptor, temporary, info, mode)
        os.replace(temporary, real)
    finally:
        os.close(descriptor)
        temporary.unlink(missing_ok=True)


_ANONYMOUS = {"works": hasattr(os, "O_TMPFILE") and os.path.isdir("/proc/self/fd")}
"""Whether nameless files can be given a name here; set to false by the first failure (some
sandboxes refuse the link through ``/proc``), so that later writes go straight to a named file."""


def _nameless(directory: Path) -> int | None:
    """A new file without a name in ``directory``, or ``None`` where the system cannot make one."""
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None or not _ANONYMOUS["works"]:
        return None
    try:
        return os.open(directory, flag | os.O_RDWR | os.O_CLOEXEC, 0o666)
    except OSError:
        return None


def _named(temporary: Path) -> int:
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC | getattr(os, "O_BINARY", 0)
    return os.open(temporary, flags, 0o666)


def _take_over(descriptor: int, info: os.stat_result | None, mode: int | None) -> None:
    """Give the new file ``mode``, or the permissions and (if allowed) the owner of the old one."""
    if mode is not None:
        os.fchmod(descriptor, mode)
    elif info is not None:
        os.fchmod(descriptor, stat.S_IMODE(info.st_mode))
    if info is not None:
        with contextlib.suppress(PermissionError):
            os.fchown(descriptor, info.st_uid, info.st_gid)


def _give_name(descriptor: int, temporary: Path, info: os.stat_result | None, mode: int | None) -> None:
    """Name the nameless file ``temporary``; where the link is refused, copy it to a named one."""
    try:
        os.link(f"/proc/self/fd/{descriptor}", temporary, follow_symlinks=True)
        return
    except OSError:  # e.g. EXDEV where /proc's link leads to another mount
        _ANONYMOUS["works"] = False
    named = _named(temporary)
    try:
        _take_over(named, info, mode)
        _copy(descriptor, named)
    finally:
        os.close(named)


def _rewrite_in_place(descriptor: int, target: Path, mode: int | None) -> None:
    """Copy the complete content into ``target`` itself, so that all its hard links see it."""
    linked = os.open(target, os.O_WRONLY | os.O_CLOEXEC)
    try:
        os.ftruncate(linked, 0)
        _copy(descriptor, linked)
        if mode is not None:
            os.fchmod(linked, mode)
    finally:
        os.close(linked)


def _copy(source: int, target: int) -> None:
    """All of ``source`` from its start into ``target``, synced."""
    os.lseek(source, 0, os.SEEK_SET)
    while chunk := os.read(source, 1 << 20):
        view = memoryview(chunk)
        while view:
            view = view[os.write(target, view) :]
    os.fsync(target)
