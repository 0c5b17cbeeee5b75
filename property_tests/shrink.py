"""Shrinking a seeded run's scenario: replay the choices its seed made, then simplify them.

A campaign names each run by its seed, and its scenario is whatever the seeded choices drew. To keep a
failure small (a regression-corpus entry a person can read), `shrink_seed` records those choices, then
replays edited copies while a predicate (the failure, or a difference between two graphs) still holds:
whole objects dropped in chunks (delta debugging), then each choice to its lower bound, or halfway
there. The generator draws so that lower means
simpler (one lane, a straight road, the lowest limit, fewer and slower objects), as Hypothesis's
shrinking assumes. A replayed choice outside the range asked for is clamped into it, and a replay
that runs out of choices takes lower bounds, so every edited sequence is a valid scenario of the ODD.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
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
    the seed's own scenario; `ValueError` otherwise): passes that first drop objects, delta-debugging
    style (`_drop_objects`: halves, then quarters, down to one at a time), and when none can go,
    lower each choice as long as that keeps ``holds``; until a pass changes nothing or
    ``max_evaluations`` calls are spent.

    Objects go in chunks because they depend on each other: traffic drives by IDM/MOBIL around the
    others, so of a dense road's twenty vehicles few can go alone without the run changing, while
    most can go together with the ones they interact with."""
    current, best = _recorded(seed, odd)  # ``current`` holds the best's choices, ranges and counts
    if not holds(best):
        raise ValueError(f"seed {seed}: the predicate does not hold of its scenario, nothing to shrink")
    state = _Search(odd, holds, max_evaluations, current, best)
    changed = True
    while changed and state.evaluations < max_evaluations:
        changed = _drop_objects(state)
        if changed:
            continue  # fewer objects first, then simpler values
        index, again = 0, 0
        while index < len(state.current.used) and state.evaluations < max_evaluations:
            improved = False
            for candidate in _simpler(state.current.used[index], state.current.lows[index]):
                trial = list(state.current.used)
                trial[index] = candidate
                if any(state.attempt(each) for each in _aligned(state, trial, index)):
                    changed = improved = True
                    break
                if state.evaluations >= max_evaluations:
                    break
            if improved and again < _AGAIN:
                again += 1  # the same choice again from its new value
            else:
                index, again = index + 1, 0
    return Shrunk(state.best, tuple(state.current.used), state.evaluations)


def _aligned(state: _Search, trial: list[_Choice], index: int) -> Iterator[list[_Choice]]:
    """``trial`` (choice ``index`` lowered), then, if that is no improvement, the same without the
    few choices right after ``index`` that its branch no longer takes: a switch lowered to "none"
    (a straight road, no junction) skips its feature's own draws (the bend, the distance and rule),
    and without them removed every later choice would be read a draw or two early, so that the
    simpler road would come with other traffic. How many to remove is found by replaying without
    generating a run: the number after which the later draws ask for the same ranges as before.
    A count is left out: the objects it drops are its last, which `_drop_objects` handles."""
    yield trial
    if index in state.current.counts:
        return
    before = state.current.lows[index + 1 :]
    best: tuple[int, list[_Choice]] | None = None
    for skipped in range(1, _BRANCH + 1):
        candidate = trial[: index + 1] + trial[index + 1 + skipped :]
        drawn = ChoiceDraws(list(candidate))
        generate(drawn, state.odd)
        after = drawn.lows[index + 1 :]
        same = next(
            (k for k, (a, b) in enumerate(zip(after, before[skipped:], strict=False)) if a != b),
            min(len(after), len(before) - skipped),
        )
        if best is None or same > best[0]:
            best = (same, candidate)
    if best is not None and best[0] > 0:
        yield best[1]


_BRANCH = 3
"""The most choices a feature's own draws take (a junction: its distance and its rule)."""


_AGAIN = 2
"""How many times in a row one choice is lowered again from a value it was just lowered to, before the
pass goes on to the next (the next pass may go on with it): halving a real toward a bound it cannot
reach would otherwise spend the budget on ever smaller steps."""


@dataclass(slots=True)
class _Search:
    """A shrink in progress: the best replay so far and the predicate calls spent."""

    odd: OperationalDesignDomain
    holds: Callable[[GeneratedScenario], bool]
    budget: int
    current: ChoiceDraws
    best: GeneratedScenario
    evaluations: int = 1

    def attempt(self, trial: list[_Choice]) -> bool | None:
        """Replay ``trial``; keep it if ``holds``. ``None`` (no call spent) when clamping made it the
        current scenario again."""
        drawn = ChoiceDraws(trial)
        generated = generate(drawn, self.odd)
        if drawn.used == self.current.used:
            return None
        self.evaluations += 1
        if self.holds(generated):
            self.current, self.best = drawn, generated
            return True
        return False


@dataclass(frozen=True, slots=True)
class _Object:
    """One object's choices in a finished replay: its count's index and its slice of choices."""

    count: int
    start: int
    size: int


def _objects(current: ChoiceDraws) -> list[_Object]:
    """Every object a count drew, with the choices it took. The objects of a count are drawn alike,
    so the choices between it and the next count split evenly among them; a count whose objects draw
    nothing lists objects without choices (a deletion only lowers it)."""
    choices = current.used
    ends = [*current.counts[1:], len(choices)]
    found: list[_Object] = []
    for index, end in zip(current.counts, ends, strict=True):
        value = choices[index]
        if not isinstance(value, int) or value <= 0:
            continue
        span = end - index - 1
        size = span // value if span % value == 0 else -1
        if size < 0:
            continue  # not drawn alike: leave this count to the choice-by-choice pass
        found += [_Object(index, index + 1 + item * size, size) for item in range(value)]
    return found


def _spare(current: ChoiceDraws, objects: Sequence[_Object]) -> list[_Object]:
    """Those of ``objects`` that can go together: per count, no more than it lies above its lower
    bound (the first ones beyond that stay)."""
    left = {}
    for index in {o.count for o in objects}:
        value, low = current.used[index], current.lows[index]
        left[index] = int(value) - int(low) if isinstance(value, int) and isinstance(low, int) else 0
    kept = []
    for item in objects:
        if left[item.count] > 0:
            left[item.count] -= 1
            kept.append(item)
    return kept


def _without(current: ChoiceDraws, gone: Sequence[_Object]) -> list[_Choice]:
    """``current``'s choices with the objects ``gone`` removed and their counts lowered (``gone``
    as `_spare` leaves it)."""
    trial = list(current.used)
    for item in gone:
        value = trial[item.count]
        assert isinstance(value, int)
        trial[item.count] = value - 1
    for item in sorted(gone, key=lambda o: o.start, reverse=True):
        if item.size:
            del trial[item.start : item.start + item.size]
    return trial


def _drop_objects(state: _Search) -> bool:
    """Delta debugging over the objects (ddmin's complement step): split them into ``n`` chunks and
    drop each chunk in turn while the predicate holds; on a success go on with ``n - 1`` chunks of
    what is left, else with ``2 n``, down to single objects. Whether any object went.

    ddmin's other step, keeping only one chunk, is left out: a failure in traffic needs the few
    vehicles around the ego at its moment, and a chunk of others alone seldom has them (on the
    lane-change mutant it spent twice the calls for the same result)."""
    dropped = False
    chunks = 2
    while state.evaluations < state.budget:
        removable = [o for o in _objects(state.current) if _spare(state.current, [o])]
        if not removable:
            break
        chunks = min(chunks, len(removable))
        size = -(-len(removable) // chunks)
        success = False
        for start in range(0, len(removable), size):
            if state.evaluations >= state.budget:
                break
            gone = _spare(state.current, removable[start : start + size])
            if gone and state.attempt(_without(state.current, gone)):
                dropped = success = True
                break
        if success:
            chunks = max(chunks - 1, 2)
        elif chunks < len(removable):
            chunks = min(2 * chunks, len(removable))
        else:
            break
    return dropped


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
