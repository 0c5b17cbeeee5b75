"""Where benchmarks put their figures: one JSON file each under ``benchmarks/results/``.

Every file names the machine it was measured on, so the README's tables (regenerated from these files
by ``benchmarks/readme.py``) never carry a figure without its context. Files are written to a
temporary file and renamed, so an interrupted benchmark leaves the previous figures intact.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["RESULTS_DIR", "machine", "read_results", "write_results"]

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def machine() -> dict[str, Any]:
    """What the figures were measured on: processor, cores, Python, platform, git revision, date."""
    try:
        revision = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=False,
            cwd=RESULTS_DIR.parent,
        ).stdout.strip()
    except OSError:
        revision = ""
    processor = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                processor = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "processor": processor,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "revision": revision,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
    }


def write_results(name: str, figures: dict[str, Any]) -> Path:
    """Write ``figures`` with the machine to ``results/NAME.json`` atomically; returns the path."""
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    target = RESULTS_DIR / f"{name}.json"
    payload = {"benchmark": name, "machine": machine(), **figures}
    fd, temporary = tempfile.mkstemp(prefix=f".{name}.", suffix=".json", dir=RESULTS_DIR)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(payload, handle, indent=2, sort_keys=True)
            handle.write("\n")
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


def read_results(name: str) -> dict[str, Any]:
    """The figures a benchmark last wrote (``FileNotFoundError`` naming the file if it never ran)."""
    path = RESULTS_DIR / f"{name}.json"
    with path.open(encoding="utf-8") as handle:
        data: dict[str, Any] = json.load(handle)
    return data
