"""The regression corpus: failing scenarios kept as files anyone can reopen.

Each entry is a CommonRoad 2020a XML file (the shrunk scenario) and a JSON file beside it with the
property it broke, the graph (``module:attr``), the seed, the message, the failing tick and a
status: ``open`` (a known-unsafe scenario: it must still reproduce, so a change that fixes it is
noticed and the entry is marked ``fixed``) or ``fixed`` (the property must hold from now on).
pytest replays the whole corpus on every run; `arbiter replay FILE` re-runs one. Files are written
to a temporary name and renamed, so an interrupted save leaves no half entry.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

from property_tests.errors import PropertyTestError
from scenario_library.commonroad import Scenario, read, write
from scenario_library.temporary_files import replace_atomically

__all__ = [
    "CORPUS_DIR",
    "CorpusEntry",
    "CorpusError",
    "Status",
    "entries",
    "read_entry",
    "save",
]

CORPUS_DIR = Path(__file__).resolve().parent / "regressions"
"""The corpus shipped with the project (package data)."""

Status = Literal["open", "fixed"]


class CorpusError(PropertyTestError):
    """A corpus entry whose JSON is missing fields or names no scenario file; names the file."""


@dataclass(frozen=True, slots=True)
class CorpusEntry:
    """One kept failure: what broke, under which graph and seed, and where its scenario lies."""

    name: str
    property: str
    graph: str
    seed: int
    message: str
    tick: int | None
    time: float | None
    status: Status
    duration: float
    scenario_file: str

    def scenario(self, folder: Path = CORPUS_DIR) -> Scenario:
        """The entry's scenario, read with the project's reader."""
        return read(folder / self.scenario_file)

    def to_dict(self) -> dict[str, Any]:
        """The JSON fields."""
        return asdict(self)


def save(
    scenario: Scenario,
    *,
    name: str,
    property: str,
    graph: str,
    seed: int,
    message: str,
    tick: int | None,
    time: float | None,
    duration: float,
    status: Status = "open",
    folder: Path = CORPUS_DIR,
) -> CorpusEntry:
    """Keep a failure as ``NAME.xml`` and ``NAME.json`` in ``folder`` (the XML first, then the JSON
    that names it, so an entry is never listed without its scenario)."""
    folder.mkdir(parents=True, exist_ok=True)
    entry = CorpusEntry(name, property, graph, seed, message, tick, time, status, duration, f"{name}.xml")
    write(scenario, folder / entry.scenario_file)  # the project's writer: atomic for regular files
    text = json.dumps(entry.to_dict(), indent=2, sort_keys=True) + "\n"
    with replace_atomically(folder / f"{name}.json", mode=0o644, encoding="utf-8") as stream:
        stream.write(text)  # 0o644: package data, readable by all whatever the umask
    return entry


def read_entry(path: Path) -> CorpusEntry:
    """The entry whose JSON is ``path``; `CorpusError` naming the file if it is none or its scenario
    is missing."""
    try:
        entry = CorpusEntry(**json.loads(path.read_text(encoding="utf-8")))
    except (OSError, ValueError, TypeError) as error:
        raise CorpusError(f"{path}: not a corpus entry ({error})") from None
    if not (path.parent / entry.scenario_file).is_file():
        raise CorpusError(f"{path}: its scenario {entry.scenario_file} is missing")
    return entry


def entries(folder: Path = CORPUS_DIR) -> Iterator[CorpusEntry]:
    """Every entry of the corpus, by name."""
    if not folder.is_dir():
        return
    for path in sorted(folder.glob("*.json")):
        yield read_entry(path)
