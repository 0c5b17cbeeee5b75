"""The evidence bundle: everything a safety case rests on, in one JSON-serialisable record.

The bundle names the configuration it was produced from (git revision, package versions, sha256
fingerprints of the graph and domain, seeds, sha256 of every scenario file), so a report can tell
evidence that still describes the graph from evidence that has gone stale. It also carries the
graph's structure and, per run, the decision sequence, so the report's figures (the graph shaded by
selection frequency, behavior timelines) are drawn from the bundle alone.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import multiprocessing
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from importlib import metadata, resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from arbitration import Arbitrator, Behavior, Option, iter_options
from reports.errors import ReportError
from reports.runs import Replay, ScenarioRun, jsonable, replay_campaign_run, run_file, scenario_run

if TYPE_CHECKING:
    from property_tests.campaign import RunRecord
    from property_tests.coverage import Coverage

__all__ = [
    "SCHEMA_VERSION",
    "Configuration",
    "Evidence",
    "EvidenceError",
    "collect",
    "domain_fingerprint",
    "graph_fingerprint",
    "indicators",
    "load",
    "odd_pairs",
    "schema",
    "structure",
    "validate",
]

SCHEMA_VERSION = "2"
_PACKAGES = ("arbitration-harness", "z3-solver", "hypothesis", "numpy", "shapely", "lxml", "Jinja2")


class EvidenceError(ReportError, ValueError):
    """An evidence file that cannot be read or does not match the evidence schema."""


@dataclass(frozen=True, slots=True)
class Configuration:
    """What the evidence was produced from; the hashes decide whether it is still current."""

    graph: str
    spec: str
    git_revision: str
    packages: dict[str, str]
    graph_sha256: str
    domain_sha256: str
    domain: str
    seeds: list[int]
    scenario_files: dict[str, str]
    odd: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "graph": self.graph,
            "spec": self.spec,
            "git_revision": self.git_revision,
            "packages": dict(sorted(self.packages.items())),
            "graph_sha256": self.graph_sha256,
            "domain_sha256": self.domain_sha256,
            "domain": self.domain,
            "seeds": list(self.seeds),
            "scenario_files": dict(sorted(self.scenario_files.items())),
            "odd": self.odd,
        }


@dataclass(frozen=True, slots=True)
class Evidence:
    """The bundle: configuration, proofs, runs, campaign, coverage, indicators, known-unsafe scenarios.

    ``verification`` holds `verification.Result.to_dict` records plus ``rests_on``; ``campaign`` is
    ``None`` when no campaign ran; ``known_unsafe`` lists open corpus entries and campaign failures;
    ``structure`` is the graph as `structure` describes it.
    """

    configuration: Configuration
    verification: list[dict[str, Any]]
    scenarios: list[ScenarioRun]
    campaign: dict[str, Any] | None
    coverage: dict[str, Any]
    indicators: dict[str, float | None]
    known_unsafe: list[dict[str, Any]]
    preconditions: dict[str, str] = field(default_factory=dict)
    structure: list[dict[str, Any]] = field(default_factory=list)

    @property
    def selections(self) -> dict[str, int]:
        """Ticks in control per behavior over every scenario run and every campaign run."""
        totals: dict[str, int] = {}
        counted = [run.selections for run in self.scenarios]
        if self.campaign is not None:
            counted.append(self.campaign["selections"])
        for counts in counted:
            for name, ticks in counts.items():
                totals[name] = totals.get(name, 0) + int(ticks)
        return dict(sorted(totals.items()))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form, the shape `schema` describes."""
        return {
            "schema_version": SCHEMA_VERSION,
            "configuration": self.configuration.to_dict(),
            "structure": self.structure,
            "verification": self.verification,
            "scenarios": [s.to_dict() for s in self.scenarios],
            "campaign": self.campaign,
            "coverage": self.coverage,
            "indicators": self.indicators,
            "known_unsafe": self.known_unsafe,
            "preconditions": dict(sorted(self.preconditions.items())),
            "selections": self.selections,
        }

    def to_json(self) -> str:
        """The bundle as canonical JSON (sorted keys, fixed indent): equal bundles, equal bytes."""
        return json.dumps(self.to_dict(), indent=2, sort_keys=True, allow_nan=False) + "\n"

    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> Evidence:
        """The inverse of `to_dict`; validates first, and the recorded selection counts must be
        those of the runs."""
        validate(data)
        try:
            evidence = Evidence(
                Configuration(**data["configuration"]),
                list(data["verification"]),
                [ScenarioRun.from_dict(s) for s in data["scenarios"]],
                data["campaign"],
                dict(data["coverage"]),
                dict(data["indicators"]),
                list(data["known_unsafe"]),
                dict(data.get("preconditions", {})),
                list(data["structure"]),
            )
        except ReportError as error:
            raise EvidenceError(f"evidence: {error}") from None
        if dict(data["selections"]) != evidence.selections:
            raise EvidenceError("evidence: selections: the totals are not the sum over the runs")
        return evidence


def structure(root: Arbitrator) -> list[dict[str, Any]]:
    """The graph as data, for drawing it: every option in depth-first placement order with its kind
    (``behavior`` or the arbitrator's policy) and, for an arbitrator, its options with their flags."""
    nodes: list[dict[str, Any]] = []
    for option in iter_options(root):
        node: dict[str, Any] = {"name": option.name, "kind": option.kind}
        if isinstance(option, Arbitrator):
            node["options"] = [
                {"name": p.option.name, "interruptable": p.interruptable, "fallback": p.fallback}
                for p in option.options
            ]
        nodes.append(node)
    return nodes


def schema() -> dict[str, Any]:
    """The JSON Schema of the bundle (package data ``reports/schema/evidence.schema.json``)."""
    text = resources.files("reports").joinpath("schema/evidence.schema.json").read_text(encoding="utf-8")
    loaded: dict[str, Any] = json.loads(text)
    return loaded


def validate(data: Mapping[str, Any], source: str = "evidence") -> None:
    """Raise `EvidenceError` naming ``source`` and the failing element when ``data`` breaks the schema."""
    import jsonschema

    try:
        jsonschema.validate(dict(data), schema())
    except jsonschema.ValidationError as error:
        where = "/".join(str(p) for p in error.absolute_path) or "(root)"
        raise EvidenceError(f"{source}: {where}: {error.message}") from None


def load(path: Path) -> Evidence:
    """Read and validate an evidence JSON file."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        raise EvidenceError(f"{path}: cannot read evidence: {error}") from None
    if not isinstance(data, dict):
        raise EvidenceError(f"{path}: evidence must be a JSON object")
    validate(data, str(path))
    return Evidence.from_dict(data)


def graph_fingerprint(root: Option) -> str:
    """sha256 of the graph's structure: every option's kind, name, placement flags and conditions."""
    lines: list[str] = []
    for option in iter_options(root):
        line = [type(option).__name__, option.name, str(option.invocation)]
        if isinstance(option, Behavior):
            line += [str(option.commitment), str(option.precondition)]
        if isinstance(option, Arbitrator):
            for placement in option.options:
                line.append(
                    f"{placement.option.name}:{placement.interruptable}:{placement.fallback}:"
                    f"{placement.weight}:{placement.cost}"
                )
        lines.append("|".join(line))
    return hashlib.sha256("\n".join(lines).encode()).hexdigest()


def domain_fingerprint(root: Arbitrator) -> str:
    """sha256 of the root's domain: its variables and every assumption and bound, as text."""
    domain = root.domain
    if domain is None:
        return hashlib.sha256(b"no domain").hexdigest()
    parts = [repr(v) for _, v in sorted(domain.variables.items())]
    parts += [str(c) for c in domain.all_assumptions()]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _git_revision() -> str:
    """HEAD of the checkout the package runs from, with ``-dirty`` when tracked files differ from it."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=False, cwd=here
        )
        diff = subprocess.run(["git", "diff", "--quiet", "HEAD"], capture_output=True, check=False, cwd=here)
    except OSError:
        return "unknown"
    if head.returncode != 0:
        return "unknown"
    return head.stdout.strip() + ("-dirty" if diff.returncode == 1 else "")


def _packages() -> dict[str, str]:
    found: dict[str, str] = {}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def indicators(runs: Sequence[ScenarioRun], campaign: Mapping[str, Any] | None) -> dict[str, float | None]:
    """Safety performance indicators over all runs: rates per tick, minima, time in fallback.

    The command-failure rate is over the built-in scenario ticks only: campaign records keep no
    per-tick trace, so counting their ticks in the denominator would understate the rate.
    """
    ticks = sum(float(r.metrics.get("ticks") or 0.0) for r in runs)
    traced = ticks
    violations = sum(float(r.metrics.get("domain_violations") or 0.0) for r in runs)
    failures = sum(float(r.metrics.get("command_failure_ticks") or 0.0) for r in runs)
    fallback = sum(float(r.metrics.get("fallback_time") or 0.0) for r in runs)
    ttcs = [r.metrics["min_ttc"] for r in runs if r.metrics.get("min_ttc") is not None]
    headways = [r.metrics["min_headway"] for r in runs if r.metrics.get("min_headway") is not None]
    if campaign is not None:
        ticks += float(campaign["ticks"])
        violations += float(campaign["domain_violations"])
        fallback += float(campaign["fallback_time"])
        ttcs += [campaign["min_ttc"]] if campaign["min_ttc"] is not None else []
        headways += [campaign["min_headway"]] if campaign["min_headway"] is not None else []
    return {
        "ticks": ticks,
        "domain_violation_rate": violations / ticks if ticks else None,
        "command_failure_rate": failures / traced if traced else None,
        "min_ttc": min((float(t) for t in ttcs if t is not None), default=None),
        "min_headway": min((float(h) for h in headways if h is not None), default=None),
        "fallback_time": fallback,
    }


def _axes(odd: Any) -> list[dict[str, Any]]:
    """The ODD grid's axes in cell order (a cell is one index per axis, ``-1`` where not applicable)."""
    return [
        {"name": name, "low": r.low, "high": r.high, "unit": r.unit, "bins": r.bins, "optional": optional}
        for name, r, optional in odd.axes()
    ]


def odd_pairs(cells: Iterable[Sequence[int]], odd: Any) -> dict[str, int]:
    """Pairwise (2-way combinatorial) coverage of the ODD grid: of every two axes, each pair of
    their values (a bin, or ``-1`` on an axis a scenario may lack) that some reached cell shows,
    out of the pairs a scenario of ``odd`` can show (`OperationalDesignDomain.pair_count`). The
    full grid has far more cells than any campaign runs; every possible pair is within reach."""
    size = len(odd.values())
    seen = {
        (i, j, cell[i], cell[j])
        for cell in cells
        for i, j in itertools.combinations(range(min(len(cell), size)), 2)
    }
    return {"reached": len(seen), "total": odd.pair_count()}


def _campaign(
    summary: Any,
    records: Sequence[RunRecord],
    graph_spec: str,
    odd: Any,
    replays: dict[int, Replay],
    replay: Callable[[int], Replay],
) -> dict[str, Any]:
    """The campaign as evidence: its summary, a failure-rate bound per run, every run's safety
    margins, the totals the indicators need (from the judged records; infrastructure failures are no
    verdicts), and from each run's replay (``replays`` by index, else ``replay(seed)``) the selection
    counts and the timelines of the ``worst`` runs (every failed one, then the lowest TTC)."""
    from property_tests.campaign import clopper_pearson
    from reports.runs import selections

    judged = [r for r in records if r.infrastructure is None]
    failed = sum(1 for r in judged if r.failed)
    low, high = clopper_pearson(failed, len(judged))
    totals: dict[str, int] = {}
    reproduced = 0
    for record in judged:
        if record.index not in replays or replays[record.index].seed != record.seed:
            replays[record.index] = replay(record.seed)
        again = replays[record.index]
        reproduced += again.reproduces(record)
        for name, ticks in selections(again.timeline).items():
            totals[name] = totals.get(name, 0) + ticks

    def least(key: str) -> float | None:
        return min((float(v) for r in judged if (v := r.metrics.get(key)) is not None), default=None)

    def worst(record: RunRecord) -> dict[str, Any]:
        again = replays[record.index]
        return {
            "index": record.index,
            "seed": record.seed,
            "failed": list(record.failed),
            "min_ttc": record.metrics.get("min_ttc"),
            "min_headway": record.metrics.get("min_headway"),
            "outcome": record.outcome,
            "cell": list(record.cell),
            "replay": f"arbiter replay --seed {record.seed} --graph {graph_spec}",
            "dt": again.dt,
            "timeline": again.timeline,
            "reproduced": again.reproduces(record),
            "scenario_sha256": again.scenario_sha256,
        }

    return {
        "runs": summary.runs,
        "infrastructure": summary.infrastructure,
        "failures": dict(sorted(summary.failures.items())),
        "failure_bound": {"failed_runs": failed, "low": low, "high": high, "confidence": 0.95},
        "axes": _axes(odd),
        "cells": [
            {"cell": list(cell), "runs": n, "failed": k, "low": lo, "high": hi}
            for cell, (n, k, lo, hi) in sorted(summary.cells.items())
        ],
        "margins": [
            {
                "index": r.index,
                "seed": r.seed,
                "min_ttc": r.metrics.get("min_ttc"),
                "min_headway": r.metrics.get("min_headway"),
            }
            for r in judged
        ],
        "worst": [worst(r) for r in _chosen(judged, summary.worst)],
        "selections": dict(sorted(totals.items())),
        "reproduced": reproduced,
        "ticks": sum(float(r.metrics.get("ticks") or 0.0) for r in judged),
        "domain_violations": sum(float(r.metrics.get("domain_violations") or 0.0) for r in judged),
        "fallback_time": sum(float(r.metrics.get("fallback_time") or 0.0) for r in judged),
        "min_ttc": least("min_ttc"),
        "min_headway": least("min_headway"),
    }


def _chosen(judged: Sequence[RunRecord], lowest: Sequence[RunRecord]) -> list[RunRecord]:
    """The runs the report shows one by one: every failed run, then the lowest-TTC ones."""
    failed = [r for r in judged if r.failed]
    return failed + [r for r in lowest if not r.failed]


def _file_names(files: Sequence[Path], taken: Sequence[str]) -> list[str]:
    """A run name per file: its file name, or its path where two files share a name (or a built-in's)."""
    counts: dict[str, int] = {}
    for path in files:
        counts[path.name] = counts.get(path.name, 0) + 1
    return [path.name if counts[path.name] == 1 and path.name not in taken else str(path) for path in files]


def _scenarios(
    spec: str,
    loader: Callable[[str], Any],
    names: Sequence[str],
    files: Sequence[Path],
    duration: float | None,
    seed: int,
    say: Callable[[str], None],
) -> tuple[list[ScenarioRun], Coverage]:
    """Run the built-in scenarios ``names`` and the CommonRoad ``files``, each with a fresh graph."""
    from property_tests.coverage import Coverage

    runs: list[ScenarioRun] = []
    coverage = Coverage()
    total = len(names) + len(files)
    for position, name in enumerate(names, 1):
        say(f"scenario {position}/{total}: {name}")
        fresh = loader(spec)
        run, seen = scenario_run(name, fresh.graph, fresh.situation, duration, seed)
        runs.append(run)
        coverage.absorb(seen)
    named = zip(files, _file_names(files, names), strict=True)
    for position, (path, name) in enumerate(named, len(names) + 1):
        say(f"scenario {position}/{total}: {path}")
        fresh = loader(spec)
        run, seen = run_file(path, name, fresh.graph, fresh.situation, duration, seed)
        runs.append(run)
        coverage.absorb(seen)
    return runs, coverage


def _await_worker(running: Future[Any], timeout: float = 60.0) -> None:
    """Wait until the campaign has started its worker process (or ended).

    The campaign's process pool forks its worker from the background thread; letting this thread
    sleep until then means the fork never copies a lock this thread holds mid-simulation.
    """
    deadline = time.monotonic() + timeout
    while not running.done() and not multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.01)


def collect(
    spec: str,
    loader: Callable[[str], Any],
    *,
    scenarios: Sequence[str] | None = None,
    files: Sequence[Path] = (),
    examples: int = 4,
    duration: float | None = None,
    seed: int = 0,
    timeout_s: float = 30.0,
    k: int | None = 3,
    db: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> Evidence:
    """Run verification, the built-in scenarios (default: all), the CommonRoad ``files`` and a
    campaign of ``examples`` runs.

    The campaign runs in its worker process while this one runs the scenarios and then replays
    each campaign run from its seed for its decision sequence (campaign records keep none), so the
    two cores of a small machine both work.

    ``loader`` turns ``spec`` into an `simulation.Experiment`; it must be a picklable module-level
    function because the campaign's worker processes call it too. ``progress`` is told each step.
    """
    say = progress if progress is not None else (lambda _: None)
    import verification
    from property_tests import DEFAULT_ODD, corpus
    from property_tests.campaign import SEED_STRIDE, read_records, run_campaign
    from scenario_library import library

    experiment = loader(spec)
    root = experiment.graph
    if not isinstance(root, Arbitrator):
        raise EvidenceError(f"{spec}: the graph is not an arbitrator")
    say(f"verifying {root.name}")
    summary = verification.check(root, timeout_s=timeout_s, k=k)
    proofs = [{**r.to_dict(), "rests_on": r.rests_on()} for r in summary.results]
    names = list(library.names() if scenarios is None else scenarios)
    campaign: dict[str, Any] | None = None
    known: list[dict[str, Any]] = []
    if examples > 0:
        length = DEFAULT_ODD.duration if duration is None else duration

        def replay(seed: int) -> Replay:
            fresh = loader(spec)
            return replay_campaign_run(seed, fresh.graph, fresh.situation, DEFAULT_ODD, length)

        with tempfile.TemporaryDirectory() as folder:
            store = db if db is not None else Path(folder) / "campaign.sqlite"
            with ThreadPoolExecutor(1) as background:
                say(f"campaign of {examples} generated scenarios, in a worker process beside what follows")
                running = background.submit(
                    run_campaign, spec, loader, examples, store, seed=seed, duration=duration, progress=False
                )
                _await_worker(running)
                runs, coverage = _scenarios(spec, loader, names, files, duration, seed, say)
                replays: dict[int, Replay] = {}
                for index in range(examples):
                    if index % 8 == 0:
                        say(f"replaying campaign runs for their decision sequences: {index + 1}/{examples}")
                    replays[index] = replay(seed * SEED_STRIDE + index)
                if not running.done():
                    say("waiting for the campaign")
                result = running.result()
            records = read_records(store)
        campaign = _campaign(result, records, spec, DEFAULT_ODD, replays, replay)
        judged = [r for r in records if r.infrastructure is None]
        coverage.absorb(result.coverage)
        known += [
            {
                "source": "campaign",
                "name": f"run {r.index}",
                "property": ", ".join(r.failed),
                "seed": r.seed,
                "replay": f"arbiter replay --seed {r.seed} --graph {spec}",
            }
            for r in judged
            if r.failed
        ]
    else:
        runs, coverage = _scenarios(spec, loader, names, files, duration, seed, say)
    for entry in corpus.entries():
        if entry.status == "open":
            known.append(
                {
                    "source": "corpus",
                    "name": entry.name,
                    "property": entry.property,
                    "seed": entry.seed,
                    "file": str(corpus.CORPUS_DIR / entry.scenario_file),
                    "replay": f"arbiter replay {corpus.CORPUS_DIR / entry.scenario_file}",
                }
            )
    configuration = Configuration(
        graph=root.name,
        spec=spec,
        git_revision=_git_revision(),
        packages=_packages(),
        graph_sha256=graph_fingerprint(root),
        domain_sha256=domain_fingerprint(root),
        domain=summary.domain,
        seeds=[seed],
        scenario_files={r.name: r.sha256 for r in runs},
        odd=jsonable(DEFAULT_ODD.to_dict()),
    )
    covered = jsonable(coverage.summary(root, DEFAULT_ODD.cell_count()))
    if campaign is not None:
        covered["odd_pairs"] = odd_pairs((c["cell"] for c in campaign["cells"]), DEFAULT_ODD)
    return Evidence(
        configuration,
        jsonable(proofs),
        runs,
        jsonable(campaign),
        covered,
        indicators(runs, campaign),
        jsonable(known),
        {b.name: str(b.precondition) for b in iter_options(root) if isinstance(b, Behavior)},
        structure(root),
    )
