"""Regression between graph versions: the same seeded scenarios under two graphs, and where they differ.

An engineer changing a graph wants to know what the change did to driving, not only whether
properties still hold: `compare` runs one generated scenario under the graph and under its baseline
and reports the properties whose verdicts differ and whether the behavior sequences (each leaf
behavior with the time it took over) differ, with the first time they part. `run_baseline` does it for
a campaign's seeds; each difference is shrunk (`property_tests.shrink`) to a small scenario that still
shows it and kept like a failure (`property_tests.corpus.save`), with the command that replays it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from property_tests.corpus import save
from property_tests.odd import DEFAULT_ODD, OperationalDesignDomain
from property_tests.properties import check_all
from property_tests.shrink import shrink_seed
from property_tests.strategies import GeneratedScenario, seeded_scenario
from scenario_library.commonroad.model import Scenario
from simulation import Experiment, RunResult, simulate

__all__ = ["BaselineReport", "Difference", "compare", "run_baseline", "sequence"]

_Loader = Callable[[str], Experiment]


def sequence(run: RunResult) -> tuple[tuple[str, float], ...]:
    """The leaf behaviors of ``run`` in order, each with the time (s) it took over."""
    changes: list[tuple[str, float]] = []
    for record in run.ticks:
        if not changes or changes[-1][0] != record.behavior:
            changes.append((record.behavior, round(record.t, 3)))
    return tuple(changes)


@dataclass(frozen=True, slots=True)
class Difference:
    """How one scenario's runs under the graph (``ours``) and its baseline (``theirs``) differ.

    ``verdicts`` maps each property whose verdict differs to (holds under ours, holds under theirs);
    ``parted`` is the first time (s) the leaf behaviors differ, ``None`` where the sequences agree.
    """

    index: int
    seed: int
    verdicts: dict[str, tuple[bool, bool]]
    ours: tuple[tuple[str, float], ...]
    theirs: tuple[tuple[str, float], ...]
    parted: float | None

    @property
    def regressions(self) -> tuple[str, ...]:
        """Properties the baseline kept and the graph breaks."""
        return tuple(name for name, (ours, theirs) in self.verdicts.items() if theirs and not ours)

    def kind(self) -> str:
        """What a shrunk scenario must keep showing: the differing properties, or the sequences."""
        return ",".join(sorted(self.verdicts)) if self.verdicts else "behavior_sequence"


def _parted(ours: RunResult, theirs: RunResult) -> float | None:
    for a, b in zip(ours.ticks, theirs.ticks, strict=False):
        if a.behavior != b.behavior:
            return round(a.t, 3)
    if len(ours.ticks) != len(theirs.ticks):
        shorter = min(ours.ticks, theirs.ticks, key=len)
        return round(shorter[-1].t, 3) if shorter else 0.0
    return None


def compare(
    scenario: Scenario,
    ours: Experiment,
    theirs: Experiment,
    duration: float,
    index: int = 0,
    seed: int = 0,
) -> Difference | None:
    """Run ``scenario`` under both experiments; their `Difference`, or ``None`` where none shows."""
    run_ours = simulate(scenario, ours.graph, ours.situation, duration=duration, seed=seed % 2**31)
    run_theirs = simulate(scenario, theirs.graph, theirs.situation, duration=duration, seed=seed % 2**31)
    held_ours = {v.property: v.holds for v in check_all(run_ours)}
    held_theirs = {v.property: v.holds for v in check_all(run_theirs)}
    verdicts = {
        name: (held_ours[name], held_theirs[name])
        for name in held_ours
        if held_ours[name] != held_theirs[name]
    }
    parted = _parted(run_ours, run_theirs)
    if not verdicts and parted is None:
        return None
    return Difference(index, seed, verdicts, sequence(run_ours), sequence(run_theirs), parted)


@dataclass(frozen=True, slots=True)
class BaselineReport:
    """The outcome of a baseline comparison over ``runs`` seeded scenarios."""

    graph: str
    baseline: str
    runs: int
    differences: tuple[Difference, ...]
    saved: tuple[Path, ...] = field(default=())

    @property
    def regressed(self) -> bool:
        """Whether any property the baseline kept is broken by the graph."""
        return any(d.regressions for d in self.differences)

    def table(self) -> str:
        """A plain-text summary: one line per difference, then where the shrunk scenarios are."""
        lines = [
            f"baseline {self.baseline} vs {self.graph}: {len(self.differences)} of {self.runs} runs differ",
        ]
        for d in self.differences:
            what = (
                ", ".join(
                    f"{n} {'holds' if o else 'FAILS'} (baseline {'holds' if t else 'fails'})"
                    for n, (o, t) in sorted(d.verdicts.items())
                )
                or "same verdicts"
            )
            parted = "same behaviors" if d.parted is None else f"behaviors part at t={d.parted:.1f} s"
            lines.append(f"  run {d.index} (seed {d.seed}): {what}; {parted}")
        for path in self.saved:
            lines.append(f"  kept {path}  (arbiter replay {path})")
        return "\n".join(lines)


def run_baseline(
    graph: str,
    baseline: str,
    loader: _Loader,
    examples: int,
    *,
    odd: OperationalDesignDomain = DEFAULT_ODD,
    seed: int = 0,
    duration: float | None = None,
    keep: Path | None = None,
    shrink_budget: int = 40,
    progress: Callable[[Iterable[int]], Iterable[int]] = iter,
) -> BaselineReport:
    """Compare ``graph`` with ``baseline`` on seeds ``seed .. seed + examples - 1`` of ``odd``.

    With ``keep`` each difference is shrunk to a scenario that still differs the same way (within
    ``shrink_budget`` pairs of runs) and saved there as a corpus entry naming the graph.
    """
    length = odd.duration if duration is None else duration
    differences: list[Difference] = []
    saved: list[Path] = []
    for index in progress(range(examples)):
        run_seed = seed + index
        found = compare(
            seeded_scenario(run_seed, odd).scenario, loader(graph), loader(baseline), length, index, run_seed
        )
        if found is None:
            continue
        differences.append(found)
        if keep is not None:
            saved.append(_keep(found, graph, baseline, loader, odd, length, keep, shrink_budget))
    return BaselineReport(graph, baseline, examples, tuple(differences), tuple(saved))


def _keep(
    found: Difference,
    graph: str,
    baseline: str,
    loader: _Loader,
    odd: OperationalDesignDomain,
    duration: float,
    folder: Path,
    budget: int,
) -> Path:
    kind = found.kind()

    def still(generated: GeneratedScenario) -> bool:
        again = compare(
            generated.scenario, loader(graph), loader(baseline), duration, found.index, found.seed
        )
        return again is not None and again.kind() == kind

    shrunk = shrink_seed(found.seed, odd, still, max_evaluations=budget)
    name = f"baseline_seed{found.seed}_{kind.replace(',', '_')}"
    first = next(iter(sorted(found.verdicts)), "behavior_sequence")
    save(
        shrunk.generated.scenario,
        name=name,
        property=first,
        graph=graph,
        seed=found.seed,
        message=f"differs from baseline {baseline}: {kind}",
        tick=None,
        time=found.parted,
        duration=duration,
        folder=folder,
    )
    return folder / f"{name}.json"
