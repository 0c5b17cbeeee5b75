"""Temporary files beside a target that a killed writer cannot leave behind for good.

An atomic replace writes a temporary file in the target's directory and renames it over the target.
A ``finally`` removes it after any exception or handled signal; only SIGKILL (or a power cut) can
leave one behind. The name carries the writer's process id, ``.NAME.PID.RANDOM.tmp``, so the next
write to the same target removes those of processes that no longer run and keeps those of live ones
(another writer at work).
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

__all__ = ["remove_stale", "temporary_beside"]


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
