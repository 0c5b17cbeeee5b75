"""The regression corpus is replayed on every run: fixed entries hold, open ones still reproduce."""

from __future__ import annotations

from pathlib import Path

import pytest

from arbiter.simulate import load_experiment
from property_tests import check_all
from property_tests.corpus import CORPUS_DIR, CorpusEntry, CorpusError, entries, save
from scenario_library.commonroad import read
from simulation import simulate

ENTRIES = list(entries())


def test_the_corpus_is_not_empty() -> None:
    assert ENTRIES, f"no entries in {CORPUS_DIR}"


@pytest.mark.parametrize("entry", ENTRIES, ids=[e.name for e in ENTRIES])
def test_each_entry_replays_as_recorded(entry: CorpusEntry) -> None:
    experiment = load_experiment(entry.graph)
    run = simulate(
        entry.scenario(), experiment.graph, experiment.situation, duration=entry.duration, seed=entry.seed
    )
    verdict = next(v for v in check_all(run) if v.property == entry.property)
    if entry.status == "fixed":
        assert verdict.holds, verdict.to_dict()
    else:
        assert not verdict.holds, f"{entry.name} no longer fails {entry.property}: mark it fixed"
        assert verdict.tick == entry.tick


def test_a_saved_entry_reads_back(tmp_path: Path) -> None:
    scenario = ENTRIES[0].scenario()
    entry = save(
        scenario,
        name="again",
        property="p",
        graph="m:g",
        seed=3,
        message="m",
        tick=1,
        time=0.1,
        duration=2.0,
        folder=tmp_path,
    )
    assert list(entries(tmp_path)) == [entry]
    assert read(tmp_path / entry.scenario_file) == scenario
    assert not list(tmp_path.glob(".*")), "no temporary file left"


def test_an_entry_without_its_scenario_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "lost.json").write_text(
        '{"name": "lost", "property": "p", "graph": "m:g", "seed": 0, "message": "", "tick": null,'
        ' "time": null, "status": "open", "duration": 1.0, "scenario_file": "lost.xml"}'
    )
    with pytest.raises(CorpusError, match=r"lost\.json: its scenario lost\.xml is missing"):
        list(entries(tmp_path))
