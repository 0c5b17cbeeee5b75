"""Shrinking a seeded run's scenario: replay the choices its seed made, then simplify them.

A campaign names each run by its seed, and its scenario is whatever the seeded choices drew. To keep a
failure small (a regression-corpus entry a person can read), `shrink_seed` records those choices, then
replays edited copies while a predicate (the failure, or a difference between two graphs) still holds:
each choice first to its lower bound, then halfway there. The generator draws so that lower means
simpler (one lane, a straight road, the lowest limit, fewer and slower objects), as Hypothesis's
shrinking assumes. A replayed choice outside the range asked for is clamped into it, and a replay
that runs out of choices takes lower bounds, so every edited sequence is a valid scenario of the ODD.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

from property_tests.campaign import RunRecord
from property_tests.corpus import save
from property_tests.odd import OperationalDesignDomain
from property_tests.properties import Verdict, check_all
from property_tests.strategies import (
    Draws,
    GeneratedScenario,
    SeededDraws,
    build_scenario,
    draw_road,
    draw_traffic,
)
from simulation import Experiment, simulate

__all__ = ["ChoiceDraws", "Shrunk", "generate", "keep_failures", "recorded_choices", "shrink_seed"]

_Choice = int | float | None


@dataclass(slots=True)
class ChoiceDraws:
    """Draws that replay ``choices`` (clamped into each range asked for) and note the ranges, or
    take them from ``source`` when given and note the values it chose."""

    choices: list[_Choice] = field(default_factory=list)
    source: Draws | None = None
    lows: list[_Choice] = field(default_factory=list)
    used: list[_Choice] = field(default_factory=list)
    counts: list[int] = field(default_factory=list)
    """Indices of the choices that were counts of objects."""

    def _replayed(self, low: int | float, high: int | float, optional: bool) -> _Choice:
        """The next recorded choice clamped into ``[low, high]``; past the end, the lower bound."""
        index = len(self.used)
        value = self.choices[index] if index < len(self.choices) else None
        if value is None:
            return None if optional else low
        return min(max(value, low), high)

    def _noted(self, value: _Choice, low: _Choice) -> _Choice:
        self.lows.append(low)
        self.used.append(value)
        return value

    def integer(self, low: int, high: int) -> int:
        value = self.source.integer(low, high) if self.source else self._replayed(low, high, False)
        return int(cast(int, self._noted(value, low)))

    def real(self, low: float, high: float) -> float:
        value = self.source.real(low, high) if self.source else self._replayed(low, high, False)
        return float(cast(float, self._noted(value, low)))

    def count(self, low: int, high: int) -> int:
        self.counts.append(len(self.used))
        value = self.source.count(low, high) if self.source else self._replayed(low, high, False)
        return int(cast(int, self._noted(value, low)))

    def optional_integer(self, low: int, high: int) -> int | None:
        value = self.source.optional_integer(low, high) if self.source else self._replayed(low, high, True)
        self._noted(value, None)
        return None if value is None else int(value)


def generate(draws: Draws, odd: OperationalDesignDomain) -> GeneratedScenario:
    """The scenario ``draws`` choose in ``odd`` (the order `seeded_scenario` draws in)."""
    road = draw_road(draws, odd)
    return build_scenario(road, draw_traffic(draws, road, odd), odd)


def recorded_choices(seed: int, odd: OperationalDesignDomain) -> list[_Choice]:
    """The choices run ``seed`` makes: replaying them gives `seeded_scenario` (``seed``, ``odd``)."""
    return _recorded(seed, odd)[0].used


def _recorded(seed: int, odd: OperationalDesignDomain) -> tuple[ChoiceDraws, GeneratedScenario]:
    recorder = ChoiceDraws(source=SeededDraws.of(seed))
    return recorder, generate(recorder, odd)


@dataclass(frozen=True, slots=True)
class Shrunk:
    """The smallest scenario found, its choices, and how many times the predicate was run."""

    generated: GeneratedScenario
    choices: tuple[_Choice, ...]
    evaluations: int


def shrink_seed(
    seed: int,
    odd: OperationalDesignDomain,
    holds: Callable[[GeneratedScenario], bool],
    max_evaluations: int = 60,
) -> Shrunk:
    """Simplify run ``seed``'s scenario while ``holds`` stays true of it (``holds`` must be true of
    the seed's own scenario; `ValueError` otherwise): greedy passes that first drop one object (a
    count one lower and that object's choices removed), and when none can go, lower each choice as
    long as that keeps ``holds``; until a pass changes nothing or ``max_evaluations`` calls are
    spent."""
    current, best = _recorded(seed, odd)  # ``current`` holds the best's choices, ranges and counts
    evaluations = 1
    if not holds(best):
        raise ValueError(f"seed {seed}: the predicate does not hold of its scenario, nothing to shrink")
    changed = True
    while changed and evaluations < max_evaluations:
        changed = False
        for trial in _deletions(current):
            if evaluations >= max_evaluations:
                break
            drawn = ChoiceDraws(trial)
            generated = generate(drawn, odd)
            evaluations += 1
            if holds(generated):
                current, best, changed = drawn, generated, True
                break
        if changed:
            continue  # fewer objects first, then simpler values
        index = 0
        while index < len(current.used) and evaluations < max_evaluations:
            improved = False
            for candidate in _simpler(current.used[index], current.lows[index]):
                trial = list(current.used)
                trial[index] = candidate
                drawn = ChoiceDraws(trial)
                generated = generate(drawn, odd)
                if drawn.used == current.used:
                    continue  # clamping undid the edit: the same scenario
                evaluations += 1
                if holds(generated):
                    current, best, changed, improved = drawn, generated, True, True
                    break
                if evaluations >= max_evaluations:
                    break
            if not improved:
                index += 1  # else try the same choice again from its new value
    return Shrunk(best, tuple(current.used), evaluations)


def _deletions(current: ChoiceDraws) -> list[list[_Choice]]:
    """Choice lists with one object fewer: a count lowered by one and one of its objects' choices
    removed (the objects of a count are drawn alike, so its choices after it split evenly; a count
    whose objects draw nothing loses only its last). ``current`` is a finished replay."""
    choices = current.used
    ends = [*current.counts[1:], len(choices)]
    trials: list[list[_Choice]] = []
    for index, end in zip(current.counts, ends, strict=True):
        value, low = choices[index], current.lows[index]
        if not isinstance(value, int) or not isinstance(low, int) or value <= low:
            continue
        span = end - index - 1
        size = span // value if value and span % value == 0 else 0
        for item in range(value if size else 1):
            trial = list(choices)
            trial[index] = value - 1
            start = index + 1 + item * size
            del trial[start : start + size]
            trials.append(trial)
    return trials


def _simpler(value: _Choice, low: _Choice) -> list[_Choice]:
    """Candidates simpler than ``value``, boldest first: its lower bound (``None`` for an
    optional), halfway there, and for an integer one less (a count one smaller drops its last
    object)."""
    if value is None or value == low:
        return []
    if low is None:
        return [None]
    candidates: list[_Choice] = [low]
    if isinstance(value, int) and isinstance(low, int):
        candidates += [low + (value - low) // 2, value - 1]
    else:
        candidates.append(low + (value - low) / 2)
    return list(dict.fromkeys(c for c in candidates if c != value))


def keep_failures(
    records: Iterable[RunRecord],
    graph: str,
    loader: Callable[[str], Experiment],
    odd: OperationalDesignDomain,
    duration: float,
    folder: Path,
    budget: int = 40,
) -> list[Path]:
    """Each property's first failing run of a campaign, shrunk while the property still fails and
    kept in ``folder`` as a corpus entry (``campaign_<property>_seed<seed>``); the entries' JSON paths.
    """
    first: dict[str, RunRecord] = {}
    for record in sorted(records, key=lambda r: r.index):
        for name in record.failed:
            first.setdefault(name, record)
    kept = []
    for name, record in sorted(first.items()):
        failing: list[Verdict] = []  # the last failing verdict: the shrunk scenario's, as each is kept

        def fails(generated: GeneratedScenario, name: str = name, failing: list[Verdict] = failing) -> bool:
            experiment = loader(graph)
            run = simulate(generated.scenario, experiment.graph, experiment.situation, duration=duration)
            verdict = next(v for v in check_all(run) if v.property == name)
            if not verdict.holds:
                failing.append(verdict)
            return not verdict.holds

        shrunk = shrink_seed(record.seed, odd, fails, max_evaluations=budget)
        verdict = failing[-1]
        entry_name = f"campaign_{name}_seed{record.seed}"
        save(
            shrunk.generated.scenario,
            name=entry_name,
            property=name,
            graph=graph,
            seed=record.seed,
            message=verdict.message or f"{name}: {verdict.actual}",
            tick=verdict.tick,
            time=verdict.time,
            duration=duration,
            folder=folder,
        )
        kept.append(folder / f"{entry_name}.json")
    return kept
