"""Campaigns: many seeded scenarios run under one graph, every finished run stored at once.

Run ``i`` of a campaign with base seed ``s`` draws its scenario from seed ``s * 1_000_003 + i``
(`property_tests.strategies.seeded_scenario`), so any run can be redone from its index alone. Work
goes out in batches (a batch takes well over a scheduler's per-task overhead) to local worker
processes, or to a Dask distributed cluster when a scheduler address is given; each worker loads the
graph once. Every finished run is written to SQLite and committed before the next is taken, so a
campaign killed midway resumes without losing or repeating a run. A worker that dies is recorded as
an infrastructure failure of the batch it held (retried on resume), never as a verdict.
"""

from __future__ import annotations

import gc
import json
import math
import sqlite3
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from arbitration import Option
from property_tests.coverage import Coverage, coverage_of_run
from property_tests.errors import PropertyTestError
from property_tests.odd import DEFAULT_ODD, OperationalDesignDomain
from property_tests.properties import check_all
from property_tests.strategies import seeded_scenario
from simulation import Experiment, RunResult, simulate

__all__ = [
    "SEED_STRIDE",
    "CampaignError",
    "CampaignStore",
    "CampaignSummary",
    "Loader",
    "RunRecord",
    "clopper_pearson",
    "read_records",
    "run_batch",
    "run_campaign",
    "run_seed",
    "summarise",
]

SEED_STRIDE = 1_000_003
"""Run ``i`` of base seed ``s`` uses seed ``s * SEED_STRIDE + i``."""

Loader = Callable[[str], Experiment]
"""Loads the experiment a ``module:attr`` spec names (picklable: a module-level function)."""


class CampaignError(PropertyTestError):
    """A campaign database that belongs to another campaign, or bad campaign options."""


@dataclass(frozen=True, slots=True)
class RunRecord:
    """One finished run: its index and seed, the ODD parameters and cell, the outcome, metrics,
    every property's verdict and the coverage; ``infrastructure`` is set instead when the worker
    running it died."""

    index: int
    seed: int
    parameters: dict[str, float] = field(default_factory=dict)
    cell: tuple[int, ...] = ()
    outcome: str = ""
    message: str = ""
    metrics: dict[str, float | None] = field(default_factory=dict)
    verdicts: tuple[dict[str, Any], ...] = ()
    behaviors: tuple[str, ...] = ()
    coverage: dict[str, Any] = field(default_factory=dict)
    infrastructure: str | None = None

    @property
    def failed(self) -> tuple[str, ...]:
        """Names of the properties this run broke."""
        return tuple(v["property"] for v in self.verdicts if not v["holds"])


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _metrics(run: RunResult) -> dict[str, float | None]:
    ticks = run.ticks
    fallback = sum(1 for t in ticks if t.behavior == "SafeStop") * run.dt
    return {
        "ticks": float(len(ticks)),
        "min_ttc": _finite(min((t.metrics.ttc for t in ticks), default=math.inf)),
        "min_headway": _finite(min((t.metrics.headway for t in ticks), default=math.inf)),
        "min_gap": _finite(min((t.metrics.lead_distance for t in ticks), default=math.inf)),
        "max_over_limit": max((t.metrics.over_limit for t in ticks), default=0.0),
        "fallback_time": fallback,
        "domain_violations": float(sum(1 for t in ticks if t.domain_violations)),
        "wall_time": run.wall_time,
    }


def run_seed(
    experiment: Experiment, index: int, seed: int, odd: OperationalDesignDomain, duration: float
) -> RunRecord:
    """Generate run ``index``'s scenario from ``seed``, run it, judge it."""
    generated = seeded_scenario(seed, odd)
    run = simulate(
        generated.scenario, experiment.graph, experiment.situation, duration=duration, seed=seed % 2**31
    )
    cell = odd.cell(generated.parameters)
    coverage = coverage_of_run(
        cast(Option, experiment.graph),
        (t.path for t in run.ticks),
        (t.situation for t in run.ticks),
        cell,
    )
    return RunRecord(
        index=index,
        seed=seed,
        parameters=generated.parameters,
        cell=cell,
        outcome=run.outcome,
        message=run.message,
        metrics=_metrics(run),
        verdicts=tuple(v.to_dict() for v in check_all(run)),
        behaviors=tuple(dict.fromkeys(run.behaviors())),
        coverage=coverage.to_dict(),
    )


def run_batch(
    loader: Loader, spec: str, jobs: Sequence[tuple[int, int]], odd: OperationalDesignDomain, duration: float
) -> list[RunRecord]:
    """Run ``(index, seed)`` jobs in this process.

    A graph carries state between ticks, so each run gets a fresh one from the loader; the worker
    processes live for the whole campaign, so imports are paid once per worker, not per run. The
    batch runs with fewer garbage collections (`_few_collections`).
    """
    with _few_collections():
        return [run_seed(loader(spec), index, seed, odd, duration) for index, seed in jobs]


_BATCH_THRESHOLDS = (10_000, 50, 100)
"""Garbage-collector thresholds while a batch runs (Python's default: 700, 10, 10)."""


@contextmanager
def _few_collections() -> Iterator[None]:
    """Run with what is alive now frozen (the modules, the map caches: never garbage) and the young
    generation collected every `_BATCH_THRESHOLDS` allocations instead of every 700.

    A run allocates many small objects that live until it ends (its ticks) and makes few cycles, so
    the collector found little and took about 4% of a run; it takes under 1% so. Nothing a run
    computes depends on when collections happen. The thresholds are restored and the objects
    unfrozen afterwards, unless something else had frozen objects already (left as it was).
    """
    thresholds = gc.get_threshold()
    freezing = gc.get_freeze_count() == 0
    if freezing:
        gc.freeze()
    gc.set_threshold(*_BATCH_THRESHOLDS)
    try:
        yield
    finally:
        gc.set_threshold(*thresholds)
        if freezing:
            gc.unfreeze()


class CampaignStore:
    """The campaign's SQLite database: one row per finished run, committed as it arrives."""

    def __init__(self, path: Path, meta: dict[str, Any] | None) -> None:
        """Open (or create) the database of the campaign ``meta`` describes; ``meta`` None opens an
        existing one for reading whatever campaign it holds."""
        self.path = path
        self.connection = sqlite3.connect(path)
        self.connection.execute("PRAGMA journal_mode=WAL")
        self.connection.execute(
            "CREATE TABLE IF NOT EXISTS campaign (key TEXT PRIMARY KEY, value TEXT NOT NULL)"
        )
        self.connection.execute(
            "CREATE TABLE IF NOT EXISTS runs (run_index INTEGER PRIMARY KEY, seed INTEGER NOT NULL,"
            " record TEXT NOT NULL, infrastructure TEXT)"
        )
        if meta is None:
            return
        stored = dict(self.connection.execute("SELECT key, value FROM campaign").fetchall())
        wanted = {key: json.dumps(value, sort_keys=True) for key, value in meta.items()}
        if stored and stored != wanted:
            differing = sorted(k for k in wanted if stored.get(k) != wanted[k])
            raise CampaignError(f"{path} holds another campaign (differs in {', '.join(differing)})")
        if not stored:
            self.connection.executemany("INSERT INTO campaign VALUES (?, ?)", wanted.items())
            self.connection.commit()

    def done(self) -> set[int]:
        """Indices of the runs finished with a verdict (infrastructure failures are retried)."""
        rows = self.connection.execute("SELECT run_index FROM runs WHERE infrastructure IS NULL")
        return {row[0] for row in rows}

    def add(self, record: RunRecord) -> None:
        """Store one run and commit at once."""
        data = {
            "index": record.index,
            "seed": record.seed,
            "parameters": record.parameters,
            "cell": list(record.cell),
            "outcome": record.outcome,
            "message": record.message,
            "metrics": record.metrics,
            "verdicts": list(record.verdicts),
            "behaviors": list(record.behaviors),
            "coverage": record.coverage,
        }
        self.connection.execute(
            "INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?)",
            (record.index, record.seed, json.dumps(data, sort_keys=True), record.infrastructure),
        )
        self.connection.commit()

    def records(self) -> list[RunRecord]:
        """Every stored run, by index."""
        rows = self.connection.execute(
            "SELECT record, infrastructure FROM runs ORDER BY run_index"
        ).fetchall()
        found = []
        for text, infrastructure in rows:
            data = json.loads(text)
            found.append(
                RunRecord(
                    index=data["index"],
                    seed=data["seed"],
                    parameters=data["parameters"],
                    cell=tuple(data["cell"]),
                    outcome=data["outcome"],
                    message=data["message"],
                    metrics=data["metrics"],
                    verdicts=tuple(data["verdicts"]),
                    behaviors=tuple(data["behaviors"]),
                    coverage=data["coverage"],
                    infrastructure=infrastructure,
                )
            )
        return found

    def close(self) -> None:
        """Close the database."""
        self.connection.close()


def read_records(db: Path) -> list[RunRecord]:
    """The runs stored in a campaign database, without checking which campaign it holds."""
    if not db.is_file():
        raise CampaignError(f"no campaign database {db}")
    store = CampaignStore(db, None)
    try:
        return store.records()
    finally:
        store.close()


def clopper_pearson(failures: int, runs: int, confidence: float = 0.95) -> tuple[float, float]:
    """The exact two-sided ``confidence`` interval of a failure rate (Clopper-Pearson).

    Examples
    --------
    >>> low, high = clopper_pearson(0, 100)
    >>> low, round(high, 4)
    (0.0, 0.0362)
    """
    # The quantiles of Beta(a, b) are the inverse of the regularised incomplete beta function; scipy's
    # special functions give them without importing all of scipy.stats (whose ``beta.ppf`` is the
    # same computation: tests/property_tests/test_campaign.py compares the two).
    from scipy.special import betaincinv

    if runs <= 0:
        return 0.0, 1.0
    alpha = 1.0 - confidence
    low = 0.0 if failures == 0 else float(betaincinv(failures, runs - failures + 1, alpha / 2))
    high = 1.0 if failures == runs else float(betaincinv(failures + 1, runs - failures, 1 - alpha / 2))
    return low, high


@dataclass(frozen=True, slots=True)
class CampaignSummary:
    """What a campaign found: failures per property, rates per ODD cell, the worst runs."""

    runs: int
    infrastructure: int
    failures: dict[str, int]
    cells: dict[tuple[int, ...], tuple[int, int, float, float]]
    worst: tuple[RunRecord, ...]
    coverage: Coverage

    @property
    def failed(self) -> bool:
        """Whether any property failed in any run."""
        return any(self.failures.values())

    def table(self, graph: str, odd: OperationalDesignDomain) -> str:
        """The summary for people: per property, per cell, and replay commands of the worst runs."""
        lines = [f"campaign of {graph}: {self.runs} runs, {self.infrastructure} infrastructure failures"]
        lines.append(f"{'property':<26} {'failed runs':>11}")
        for name, count in self.failures.items():
            lines.append(f"{name:<26} {count:>11}")
        names = [name for name, _, _ in odd.axes()]
        lines.append("failure rate per ODD cell (Clopper-Pearson 95%):")
        for cell, (runs, failed, low, high) in sorted(self.cells.items()):
            where = ", ".join(f"{n}#{c}" for n, c in zip(names, cell, strict=False) if c >= 0)
            lines.append(f"  [{where}] {failed}/{runs} failed, rate in [{low:.3f}, {high:.3f}]")
        lines.append("worst runs (lowest TTC):")
        for record in self.worst:
            ttc = record.metrics.get("min_ttc")
            shown = "-" if ttc is None else f"{ttc:.2f} s"
            lines.append(
                f"  run {record.index} (seed {record.seed}): min TTC {shown},"
                f" failed {', '.join(record.failed) or '-'};"
                f" replay: arbiter replay --seed {record.seed} --graph {graph}"
            )
        return "\n".join(lines)


def summarise(records: Iterable[RunRecord], worst: int = 5) -> CampaignSummary:
    """The summary of stored runs."""
    judged = [r for r in records if r.infrastructure is None]
    broken = [r for r in records if r.infrastructure is not None]
    names = [v["property"] for v in judged[0].verdicts] if judged else []
    failures = {name: sum(name in r.failed for r in judged) for name in names}
    per_cell: dict[tuple[int, ...], list[int]] = {}
    for record in judged:
        counts = per_cell.setdefault(record.cell, [0, 0])
        counts[0] += 1
        counts[1] += bool(record.failed)
    cells = {cell: (n, k, *clopper_pearson(k, n)) for cell, (n, k) in per_cell.items()}
    ranked = sorted(judged, key=lambda r: (r.metrics.get("min_ttc") is None, r.metrics.get("min_ttc") or 0.0))
    coverage = Coverage()
    for record in judged:
        coverage.absorb(Coverage.from_dict(record.coverage))
    return CampaignSummary(len(judged), len(broken), failures, cells, tuple(ranked[:worst]), coverage)


def _jobs(examples: int, seed: int, done: set[int]) -> list[tuple[int, int]]:
    return [(i, seed * SEED_STRIDE + i) for i in range(examples) if i not in done]


def _batches(jobs: list[tuple[int, int]], size: int) -> Iterator[list[tuple[int, int]]]:
    for start in range(0, len(jobs), size):
        yield jobs[start : start + size]


def run_campaign(
    spec: str,
    loader: Loader,
    examples: int,
    db: Path,
    *,
    seed: int = 0,
    odd: OperationalDesignDomain = DEFAULT_ODD,
    duration: float | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    batch: int = 4,
    progress: bool = True,
) -> CampaignSummary:
    """Run (or resume) a campaign and return its summary (see the module docstring)."""
    if examples < 0 or workers < 1 or batch < 1:
        raise CampaignError(
            f"examples >= 0, workers >= 1 and batch >= 1 needed, got {examples}, {workers}, {batch}"
        )
    length = odd.duration if duration is None else duration
    meta = {"graph": spec, "seed": seed, "odd": odd.to_dict(), "duration": length}
    store = CampaignStore(db, meta)
    try:
        jobs = _jobs(examples, seed, store.done())
        bar = _progress(len(jobs), progress)
        try:
            work = _Work(loader, spec, odd, length, store, bar)
            parts = list(_batches(jobs, batch))
            if scheduler is not None:
                _on_dask(scheduler, work, parts)
            else:
                _locally(workers, work, parts)
        finally:
            bar.close()
        return summarise(store.records())
    finally:
        store.close()


def _progress(total: int, shown: bool) -> Any:
    """The progress bar; a hidden one is no bar at all (importing tqdm takes about 50 ms)."""
    if not shown:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc="campaign", leave=False)


class _NoBar:
    """What a hidden progress bar does: nothing."""

    def update(self, count: int) -> None:
        """Count ``count`` more runs (not shown)."""

    def close(self) -> None:
        """Close the bar (there is none)."""


@dataclass(frozen=True, slots=True)
class _Work:
    """What every batch of a campaign runs with, and where its records go."""

    loader: Loader
    spec: str
    odd: OperationalDesignDomain
    duration: float
    store: CampaignStore
    bar: Any

    def submit_args(self, part: list[tuple[int, int]]) -> tuple[Any, ...]:
        """The arguments of `run_batch` for ``part``."""
        return (self.loader, self.spec, part, self.odd, self.duration)


def _locally(workers: int, work: _Work, parts: list[list[tuple[int, int]]]) -> None:
    """Run the batches on a process pool. When a worker dies the pool is lost: the first batch that
    reports it is recorded as an infrastructure failure (retried on resume), the unfinished others go
    to a fresh pool."""
    pending = parts
    if pending:
        # Load the graph here once: forked workers inherit its modules and the caches its build
        # fills, instead of each importing them before its first run.
        work.loader(work.spec)
    while pending:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [(pool.submit(run_batch, *work.submit_args(part)), part) for part in pending]
            _import_summary()  # the workers are forked by now: nothing is inside an import then
            pending = []
            broken = False
            for future, part in futures:
                try:
                    records = future.result()
                except BrokenProcessPool as error:
                    if broken:
                        pending.append(part)
                    else:
                        broken = True
                        _infrastructure(work, part, f"worker died: {error}")
                    continue
                _store(work, records)


def _import_summary() -> None:
    """Import what the summary needs (scipy's special functions, `clopper_pearson`) while the
    workers run their first batches: about 0.2 s this process would otherwise spend at the end."""
    import scipy.special  # noqa: F401


def _store(work: _Work, records: list[RunRecord]) -> None:
    for record in records:
        work.store.add(record)
        work.bar.update(1)


def _infrastructure(work: _Work, part: list[tuple[int, int]], reason: str) -> None:
    _store(work, [RunRecord(index=index, seed=seed, infrastructure=reason) for index, seed in part])


def _on_dask(scheduler: str, work: _Work, parts: list[list[tuple[int, int]]]) -> None:
    from distributed import Client, as_completed

    with Client(scheduler, timeout=30) as client:  # type: ignore[no-untyped-call]
        futures = {client.submit(run_batch, *work.submit_args(part), pure=False): part for part in parts}
        _import_summary()
        for future in as_completed(list(futures)):  # type: ignore[no-untyped-call]
            part = futures[future]
            try:
                records = future.result()
            except Exception as error:  # a lost worker: the runs it held are not verdicts
                _infrastructure(work, part, f"{type(error).__name__}: {error}")
                continue
            _store(work, records)
