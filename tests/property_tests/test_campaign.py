"""Campaigns: every run stored at once, resumed without loss or repetition after SIGKILL, the same
verdicts on a Dask LocalCluster as locally, dead workers recorded as infrastructure failures."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

from arbiter.simulate import load_experiment
from property_tests import DEFAULT_ODD
from property_tests.campaign import CampaignError, clopper_pearson, read_records, run_campaign, summarise
from property_tests.strategies import seeded_scenario
from tests.property_tests import crashing

REPO = Path(__file__).resolve().parents[2]
LANE_KEEPING = "behaviors.lane_keeping:lane_keeping_graph"
RUNS = 40
"""Runs of the killed campaign: enough that a fast machine is still midway when the kill comes."""


def _verdicts(db: Path) -> dict[int, tuple[str, tuple[str, ...]]]:
    return {r.index: (r.outcome, r.failed) for r in read_records(db)}


def test_seeded_scenarios_are_reproducible_and_differ() -> None:
    assert seeded_scenario(11).scenario == seeded_scenario(11).scenario
    assert seeded_scenario(11).scenario != seeded_scenario(12).scenario


def test_a_campaign_stores_every_run_and_resumes_without_repeating(tmp_path: Path) -> None:
    db = tmp_path / "c.sqlite"
    first = run_campaign(LANE_KEEPING, load_experiment, 3, db, duration=2.0, progress=False)
    assert first.runs == 3
    again = run_campaign(LANE_KEEPING, load_experiment, 5, db, duration=2.0, progress=False)
    assert again.runs == 5
    assert sorted(_verdicts(db)) == [0, 1, 2, 3, 4]


def test_a_database_of_another_campaign_is_refused(tmp_path: Path) -> None:
    db = tmp_path / "c.sqlite"
    run_campaign(LANE_KEEPING, load_experiment, 1, db, duration=1.0, progress=False)
    with pytest.raises(CampaignError, match=r"holds another campaign \(differs in duration"):
        run_campaign(LANE_KEEPING, load_experiment, 1, db, duration=2.0, progress=False)


def test_a_campaign_killed_midway_resumes_with_exactly_n_distinct_runs(tmp_path: Path) -> None:
    db = tmp_path / "killed.sqlite"
    command = [
        sys.executable,
        "-m",
        "arbiter",
        "fuzz",
        "--graph",
        LANE_KEEPING,
        "--examples",
        str(RUNS),
        "--duration",
        "3",
        "--batch",
        "1",
        "--db",
        str(db),
        "--quiet",
    ]
    process = subprocess.Popen(
        command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if db.exists() and len(_verdicts(db)) >= 2:
            break
        time.sleep(0.02)
    import os

    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    done = _verdicts(db)
    assert 2 <= len(done) < RUNS, "killed midway"
    finished = subprocess.run(command, cwd=REPO, capture_output=True, text=True, check=False, timeout=300)
    assert finished.returncode in (0, 1), finished.stdout + finished.stderr
    after = _verdicts(db)
    assert sorted(after) == list(range(RUNS))
    assert all(after[i] == done[i] for i in done), "finished runs were kept, not redone differently"


def test_a_dead_worker_is_an_infrastructure_failure_never_a_verdict(tmp_path: Path) -> None:
    db = tmp_path / "crash.sqlite"
    plain = replace(
        DEFAULT_ODD, on_ramps=0, junctions=0, parking_lots=0, garage_starts=0
    )  # one-lanelet roads among them
    summary = run_campaign(
        "tests.property_tests.crashing:graph",
        load_experiment,
        6,
        db,
        odd=plain,
        duration=1.0,
        batch=1,
        workers=1,
        progress=False,
    )
    wide = [i for i in range(6) if crashing.wide(seeded_scenario(i, plain).scenario)]
    assert wide, "the seeds must include a wide map"
    assert len(wide) < 6, "and a narrow one"
    assert summary.infrastructure == len(wide), "only the runs on a dying worker, the others redone"
    assert summary.runs == 6 - len(wide)
    store_records = {r.index: r for r in read_records(db)}
    for index in wide:
        assert store_records[index].infrastructure is not None
        assert store_records[index].verdicts == ()


def test_the_same_campaign_on_a_dask_local_cluster_gives_the_same_verdicts(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    local_db, dask_db = tmp_path / "local.sqlite", tmp_path / "dask.sqlite"
    run_campaign(LANE_KEEPING, load_experiment, 4, local_db, duration=2.0, progress=False)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        run_campaign(
            LANE_KEEPING,
            load_experiment,
            4,
            dask_db,
            duration=2.0,
            scheduler=cluster.scheduler_address,
            batch=2,
            progress=False,
        )
    assert _verdicts(dask_db) == _verdicts(local_db)


def test_clopper_pearson_bounds() -> None:
    assert clopper_pearson(0, 10)[0] == 0.0
    low, high = clopper_pearson(5, 10)
    assert low == pytest.approx(0.187086, abs=1e-5) and high == pytest.approx(0.812914, abs=1e-5)
    assert clopper_pearson(10, 10)[1] == 1.0


@pytest.mark.parametrize("confidence", [0.95, 0.99, 0.5])
def test_clopper_pearson_is_the_beta_quantiles_of_scipy_stats(confidence: float) -> None:
    """`clopper_pearson` inverts the incomplete beta function directly; it must give exactly the
    textbook form's Beta quantiles (``scipy.stats.beta.ppf``), bit for bit."""
    from scipy.stats import beta

    alpha = 1.0 - confidence
    for runs in [*range(1, 61), 97, 250, 1000, 4096]:
        for failures in sorted({0, 1, 2, runs // 3, runs // 2, runs - 1, runs} & set(range(runs + 1))):
            low = 0.0 if failures == 0 else float(beta.ppf(alpha / 2, failures, runs - failures + 1))
            high = 1.0 if failures == runs else float(beta.ppf(1 - alpha / 2, failures + 1, runs - failures))
            assert clopper_pearson(failures, runs, confidence) == (low, high), (failures, runs)


def test_the_summary_counts_failures_per_property_and_ranks_by_ttc(tmp_path: Path) -> None:
    db = tmp_path / "s.sqlite"
    summary = run_campaign(LANE_KEEPING, load_experiment, 3, db, duration=2.0, progress=False)
    again = summarise(read_records(db))
    assert again.failures == summary.failures
    assert set(summary.failures) >= {"command_every_tick", "no_collision_at_fault"}
    assert sum(n for n, *_ in summary.cells.values()) == 3


def test_a_batch_runs_with_few_collections_and_leaves_the_collector_as_it_was() -> None:
    """The records of a batch are those of its runs one by one under the default collector, and the
    collector's thresholds and frozen objects are as before afterwards (also when a run raises)."""
    import gc

    from property_tests import campaign

    jobs = [(0, 5), (1, 6)]
    before = gc.get_threshold(), gc.get_freeze_count()
    seen: list[tuple[tuple[int, int, int], bool]] = []
    real = campaign.run_seed

    def watched(*args: object) -> campaign.RunRecord:
        seen.append((gc.get_threshold(), gc.get_freeze_count() > 0))
        return real(*args)  # type: ignore[arg-type]

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(campaign, "run_seed", watched)
        batch = campaign.run_batch(load_experiment, LANE_KEEPING, jobs, DEFAULT_ODD, 2.0)
    assert seen == [(campaign._BATCH_THRESHOLDS, True)] * 2
    assert (gc.get_threshold(), gc.get_freeze_count()) == before
    plain = [real(load_experiment(LANE_KEEPING), i, seed, DEFAULT_ODD, 2.0) for i, seed in jobs]
    assert [replace(r, metrics={**r.metrics, "wall_time": 0.0}) for r in batch] == [
        replace(r, metrics={**r.metrics, "wall_time": 0.0}) for r in plain
    ]

    def failing(*args: object) -> campaign.RunRecord:
        raise RuntimeError("a run that fails")

    with pytest.MonkeyPatch.context() as patch, pytest.raises(RuntimeError):
        patch.setattr(campaign, "run_seed", failing)
        campaign.run_batch(load_experiment, LANE_KEEPING, jobs, DEFAULT_ODD, 2.0)
    assert (gc.get_threshold(), gc.get_freeze_count()) == before
