"""Two graph versions on the same scenarios: where verdicts or behaviors differ, shrunk and kept."""

from __future__ import annotations

import itertools
from pathlib import Path

from arbiter.simulate import load_experiment
from property_tests import corpus
from property_tests.baseline import compare, run_baseline, sequence
from property_tests.strategies import seeded_scenario
from simulation import simulate
from tests.property_tests.mutants import MUTANTS

FALLBACK = next(m for m in MUTANTS if m.name == "fallback removed")
SEED = 5
"""A seed of its slice where the graph without fallback reaches an undefined state."""


def test_a_graph_does_not_differ_from_itself() -> None:
    generated = seeded_scenario(2)
    one, two = (
        load_experiment("behaviors.graphs:automated_driving"),
        load_experiment("behaviors.graphs:automated_driving"),
    )
    assert compare(generated.scenario, one, two, duration=8.0) is None


def test_a_removed_fallback_shows_as_a_regression_with_the_time_the_runs_part() -> None:
    generated = seeded_scenario(SEED, FALLBACK.odd)
    found = compare(
        generated.scenario,
        load_experiment("tests.property_tests.mutants:without_fallback"),
        load_experiment("behaviors.graphs:automated_driving"),
        duration=FALLBACK.odd.duration,
        seed=SEED,
    )
    assert found is not None
    assert "command_every_tick" in found.regressions
    assert found.verdicts["command_every_tick"] == (False, True)
    assert found.parted is not None and found.theirs[-1][0] == "SafeStop"


def test_sequence_lists_each_leaf_with_the_time_it_took_over() -> None:
    generated = seeded_scenario(SEED, FALLBACK.odd)
    experiment = load_experiment("behaviors.graphs:automated_driving")
    run = simulate(generated.scenario, experiment.graph, experiment.situation, duration=6.0)
    steps = sequence(run)
    assert steps[0][1] == 0.0
    assert all(a[0] != b[0] and a[1] < b[1] for a, b in itertools.pairwise(steps))
    changes = [
        r.behavior for k, r in enumerate(run.ticks) if k == 0 or run.ticks[k - 1].behavior != r.behavior
    ]
    assert [s[0] for s in steps] == changes


def test_differences_are_shrunk_and_kept_as_corpus_entries(tmp_path: Path) -> None:
    report = run_baseline(
        "tests.property_tests.mutants:without_fallback",
        "behaviors.graphs:automated_driving",
        load_experiment,
        1,
        odd=FALLBACK.odd,
        seed=SEED,
        keep=tmp_path,
        shrink_budget=4,
    )
    assert report.regressed and len(report.differences) == 1
    (path,) = report.saved
    entry = corpus.read_entry(path)
    assert entry.graph == "tests.property_tests.mutants:without_fallback" and entry.seed == SEED
    kept = entry.scenario(tmp_path)
    assert len(kept.obstacles) <= len(seeded_scenario(SEED, FALLBACK.odd).scenario.obstacles)
    again = compare(
        kept,
        load_experiment(entry.graph),
        load_experiment("behaviors.graphs:automated_driving"),
        duration=entry.duration,
    )
    assert again is not None and "command_every_tick" in again.regressions, "the kept scenario still shows it"
    assert "arbiter replay" in report.table()
