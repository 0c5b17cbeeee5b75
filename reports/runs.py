"""Closed-loop runs as evidence: scenario runs, their decision timelines and selection counts.

A report draws which behavior was in control over time (the paper's Fig. 3) and how often each
behavior was selected (the shade of Fig. 5), so every run keeps its decision sequence run-length
encoded: ``[[leaf, ticks], ...]`` with ``""`` for a tick without a decision. Campaign records keep no
per-tick paths, so each campaign run is replayed here from its seed, the way ``arbiter replay
--seed`` does, and the replay is compared with the stored record.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from arbitration import Arbitrator
from reports.errors import ReportError

if TYPE_CHECKING:
    from property_tests.campaign import RunRecord
    from property_tests.coverage import Coverage
    from property_tests.odd import OperationalDesignDomain
    from simulation import RunResult, SituationFunction

__all__ = [
    "FALLBACK",
    "Replay",
    "ScenarioRun",
    "Source",
    "encode",
    "file_sha256",
    "jsonable",
    "odd_from_dict",
    "replay_campaign_run",
    "run_file",
    "scenario_run",
    "selections",
]

FALLBACK = "SafeStop"
"""The behavior whose time in control is the time in fallback."""

Source = Literal["builtin", "file"]


def file_sha256(path: Path) -> str:
    """The sha256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def encode(leaves: Iterable[str]) -> list[list[Any]]:
    """Run-length encoding of a decision sequence: ``[[leaf, ticks], ...]``.

    Examples
    --------
    >>> encode(["A", "A", "B", "", "B"])
    [['A', 2], ['B', 1], ['', 1], ['B', 1]]
    """
    runs: list[list[Any]] = []
    for leaf in leaves:
        if runs and runs[-1][0] == leaf:
            runs[-1][1] += 1
        else:
            runs.append([leaf, 1])
    return runs


def selections(runs: Iterable[Sequence[Any]]) -> dict[str, int]:
    """Ticks in control per behavior of a run-length encoded sequence (ticks without one left out).

    Examples
    --------
    >>> selections([["A", 2], ["B", 1], ["", 1], ["A", 3]])
    {'A': 5, 'B': 1}
    """
    counts: dict[str, int] = {}
    for leaf, ticks in runs:
        if leaf:
            counts[str(leaf)] = counts.get(str(leaf), 0) + int(ticks)
    return dict(sorted(counts.items()))


def jsonable(value: Any) -> Any:
    """Plain JSON values: non-finite floats become their string, tuples lists."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    return value


@dataclass(frozen=True, slots=True)
class ScenarioRun:
    """One closed-loop run of a built-in scenario or a CommonRoad file given by path: outcome,
    verdicts, metrics, command failures, and the decision sequence (``timeline``, run-length encoded,
    ``dt`` seconds per tick)."""

    name: str
    file: str
    sha256: str
    outcome: str
    message: str
    verdicts: list[dict[str, Any]]
    metrics: dict[str, float | None]
    command_failures: dict[str, int]
    behaviors: list[str]
    source: Source = "builtin"
    dt: float = 0.1
    timeline: list[list[Any]] | None = None

    @property
    def failed(self) -> list[str]:
        """The properties this run broke."""
        return [str(v["property"]) for v in self.verdicts if not v["holds"]]

    @property
    def selections(self) -> dict[str, int]:
        """Ticks in control per behavior."""
        return selections(self.timeline or [])

    @property
    def replay(self) -> str:
        """The command that re-runs this scenario (without the graph option)."""
        if self.source == "builtin":
            return f"arbiter simulate --builtin {self.name}"
        return f"arbiter simulate {self.file}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "name": self.name,
            "source": self.source,
            "file": self.file,
            "sha256": self.sha256,
            "outcome": self.outcome,
            "message": self.message,
            "verdicts": self.verdicts,
            "metrics": self.metrics,
            "command_failures": dict(sorted(self.command_failures.items())),
            "behaviors": self.behaviors,
            "dt": self.dt,
            "timeline": self.timeline or [],
            "selections": self.selections,
        }

    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> ScenarioRun:
        """The inverse of `to_dict`; the recorded selections must match the timeline."""
        run = ScenarioRun(
            data["name"],
            data["file"],
            data["sha256"],
            data["outcome"],
            data["message"],
            list(data["verdicts"]),
            dict(data["metrics"]),
            dict(data["command_failures"]),
            list(data["behaviors"]),
            data.get("source", "builtin"),
            float(data.get("dt", 0.1)),
            [list(r) for r in data.get("timeline", [])],
        )
        if "selections" in data and dict(data["selections"]) != run.selections:
            raise ReportError(f"scenario run {run.name}: its selections do not match its timeline")
        return run


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _command_failures(ticks: Sequence[Any]) -> dict[str, int]:
    """Per behavior, the ticks its command raised, returned nothing or failed verification."""
    counts: dict[str, int] = {}
    for tick in ticks:
        decision = tick.decision
        if decision is None:
            continue
        stack = [decision.trace.tree]
        while stack:
            node = stack.pop()
            stack.extend(node.children)
            if not node.children and (node.error is not None or node.verification is False):
                counts[node.name] = counts.get(node.name, 0) + 1
    return counts


def _evidence_of(
    name: str, path: Path, source: Source, run: RunResult, root: Arbitrator
) -> tuple[ScenarioRun, Coverage]:
    from property_tests import check_all
    from property_tests.coverage import coverage_of_run

    ticks = run.ticks
    failing_ticks = sum(1 for tick in ticks if _command_failures([tick]))
    metrics: dict[str, float | None] = {
        "ticks": float(len(ticks)),
        "min_ttc": _finite(min((t.metrics.ttc for t in ticks), default=math.inf)),
        "min_headway": _finite(min((t.metrics.headway for t in ticks), default=math.inf)),
        "max_over_limit": max((t.metrics.over_limit for t in ticks), default=0.0),
        "fallback_time": sum(1 for t in ticks if t.behavior == FALLBACK) * run.dt,
        "domain_violations": float(sum(1 for t in ticks if t.domain_violations)),
        "collisions": float(sum(1 for t in ticks if t.metrics.collided)),
        "command_failure_ticks": float(failing_ticks),
    }
    evidence = ScenarioRun(
        name,
        str(path),
        file_sha256(path),
        run.outcome,
        run.message,
        [jsonable(v.to_dict()) for v in check_all(run)],
        metrics,
        _command_failures(ticks),
        list(dict.fromkeys(run.behaviors())),
        source,
        run.dt,
        encode(run.behaviors()),
    )
    return evidence, coverage_of_run(root, (t.path for t in ticks), (t.situation for t in ticks))


def scenario_run(
    name: str, root: Arbitrator, situation: SituationFunction, duration: float | None, seed: int
) -> tuple[ScenarioRun, Coverage]:
    """Run one built-in scenario; return its evidence and its coverage."""
    from scenario_library import library
    from simulation import simulate

    run = simulate(library.load(name), root, situation, duration=duration, seed=seed)
    return _evidence_of(name, library.path(name), "builtin", run, root)


def run_file(
    path: Path, name: str, root: Arbitrator, situation: SituationFunction, duration: float | None, seed: int
) -> tuple[ScenarioRun, Coverage]:
    """Run the CommonRoad file at ``path`` (read leniently, as ``arbiter simulate`` does)."""
    from scenario_library.commonroad import read
    from simulation import simulate

    run = simulate(read(path), root, situation, duration=duration, seed=seed)
    return _evidence_of(name, path.resolve(), "file", run, root)


def odd_from_dict(data: Mapping[str, Any]) -> OperationalDesignDomain:
    """The ODD a bundle records (`OperationalDesignDomain.to_dict` read back); `ReportError` if it
    is not one."""
    from property_tests.odd import OperationalDesignDomain, Range

    try:
        values: dict[str, Any] = {k: Range(**v) if isinstance(v, Mapping) else v for k, v in data.items()}
        return OperationalDesignDomain(**values)
    except (TypeError, ValueError) as error:
        raise ReportError(f"the recorded ODD is not an operational design domain: {error}") from None


@dataclass(frozen=True, slots=True)
class Replay:
    """A campaign run replayed from its seed: its decision sequence and what `reproduces` compares
    with the stored record."""

    seed: int
    timeline: list[list[Any]]
    dt: float
    scenario_sha256: str
    outcome: str
    ticks: int
    behaviors: tuple[str, ...]
    min_ttc: float | None

    def reproduces(self, record: RunRecord) -> bool:
        """Whether the stored run had the same seed, outcome, tick count, behaviors and minimum TTC."""
        return (
            self.seed == record.seed
            and self.outcome == record.outcome
            and float(self.ticks) == record.metrics.get("ticks")
            and self.behaviors == tuple(record.behaviors)
            and self.min_ttc == record.metrics.get("min_ttc")
        )


def replay_campaign_run(
    seed: int,
    root: Arbitrator,
    situation: SituationFunction,
    odd: OperationalDesignDomain,
    duration: float,
) -> Replay:
    """Re-run the campaign run of ``seed`` in this process with a fresh ``root``, as the campaign
    runs it (`property_tests.campaign.run_seed`)."""
    from property_tests.strategies import seeded_scenario
    from scenario_library.commonroad import to_bytes
    from simulation import simulate

    generated = seeded_scenario(seed, odd)
    run = simulate(generated.scenario, root, situation, duration=duration, seed=seed % 2**31)
    return Replay(
        seed,
        encode(run.behaviors()),
        run.dt,
        hashlib.sha256(to_bytes(generated.scenario)).hexdigest(),
        run.outcome,
        len(run.ticks),
        tuple(dict.fromkeys(run.behaviors())),
        _finite(min((t.metrics.ttc for t in run.ticks), default=math.inf)),
    )
