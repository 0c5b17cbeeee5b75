"""Closed-loop fingerprint: one sha256 per built-in scenario and graph over what a run decided.

A speed change must not change behaviour. This hashes, for every built-in scenario under
``behaviors.graphs:automated_driving`` and ``behaviors.graphs:paper_experiment``, the outcome and its
message, the tick count, and per tick the time, decision path, command, domain violations and the
exact ego state (``float.hex``). It also hashes a few generated campaign runs (scenario generation,
every property's verdict and the coverage cells), so the campaign's fast paths are covered too.

Run ``python benchmarks/fingerprint.py`` to print the digests, ``--write FILE`` to store them as
JSON, ``--check FILE`` to compare against stored ones (exit 1 naming every mismatch). Not a
benchmark: it times nothing. ``benchmarks/fingerprint.json`` holds the digests of the code before
the closed-loop speed work (``--check benchmarks/fingerprint.json``); a deliberate change of
behaviour writes new ones.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

__all__ = ["GRAPHS", "campaign_digests", "digest_run", "main", "scenario_digests"]

GRAPHS = ("behaviors.graphs:automated_driving", "behaviors.graphs:paper_experiment")
"""The graphs every built-in is run under."""
CAMPAIGN_SEEDS = (1, 2, 3, 4, 5, 6)
"""Generated campaign runs hashed beside the built-ins."""


def _number(value: float) -> str:
    return float(value).hex()


def digest_run(result: Any) -> str:
    """The sha256 of one `RunResult`'s outcome, ticks, decision paths, commands and ego states."""
    h = hashlib.sha256()
    h.update(f"{result.outcome}|{result.message}|{len(result.ticks)}\n".encode())
    for tick in result.ticks:
        ego = tick.ego
        fields: Iterable[str] = (
            _number(tick.t),
            str(tick.step),
            "/".join(tick.path),
            tick.command,
            ",".join(tick.domain_violations),
            _number(ego.x),
            _number(ego.y),
            _number(ego.heading),
            _number(ego.velocity),
            _number(ego.acceleration),
        )
        h.update(("|".join(fields) + "\n").encode())
    return h.hexdigest()


def scenario_digests() -> dict[str, str]:
    """``graph/scenario`` -> digest for every built-in under both graphs."""
    from arbiter.simulate import load_experiment
    from scenario_library import library
    from simulation.closed_loop import simulate

    digests: dict[str, str] = {}
    for spec in GRAPHS:
        for name in library.names():
            experiment = load_experiment(spec)  # a fresh graph per run: no state carried over
            scenario = library.load(name)
            result = simulate(scenario, experiment.graph, experiment.situation, record_objects=False)
            digests[f"{spec.partition(':')[2]}/{name}"] = digest_run(result)
    return digests


def campaign_digests() -> dict[str, str]:
    """``campaign/SEED`` -> digest of a generated run: its record (parameters, cell, outcome, metrics
    but the wall time, every verdict, behaviors, coverage) as the campaign stores it."""
    from arbiter.simulate import load_experiment
    from property_tests.campaign import run_seed
    from property_tests.odd import DEFAULT_ODD

    digests: dict[str, str] = {}
    for seed in CAMPAIGN_SEEDS:
        record = run_seed(load_experiment(GRAPHS[0]), seed, seed, DEFAULT_ODD, DEFAULT_ODD.duration)
        metrics = {k: v for k, v in record.metrics.items() if k != "wall_time"}
        fields = {
            "parameters": record.parameters,
            "cell": record.cell,
            "outcome": record.outcome,
            "message": record.message,
            "metrics": metrics,
            "verdicts": record.verdicts,
            "behaviors": record.behaviors,
            "coverage": record.coverage,
        }
        payload = json.dumps(fields, sort_keys=True, default=repr)
        digests[f"campaign/{seed}"] = hashlib.sha256(payload.encode()).hexdigest()
    return digests


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", type=Path, help="store the digests as JSON here")
    parser.add_argument("--check", type=Path, help="compare against digests stored here")
    parser.add_argument("--no-campaign", action="store_true", help="only the built-in scenarios")
    args = parser.parse_args(argv)
    digests = scenario_digests()
    if not args.no_campaign:
        digests.update(campaign_digests())
    whole = hashlib.sha256(json.dumps(digests, sort_keys=True).encode()).hexdigest()
    for key, value in digests.items():
        print(f"{value[:16]}  {key}")
    print(f"all: {whole}")
    if args.write is not None:
        args.write.write_text(json.dumps({"all": whole, "runs": digests}, indent=2, sort_keys=True) + "\n")
    if args.check is not None:
        stored = json.loads(args.check.read_text())["runs"]
        wrong = sorted(k for k in set(stored) | set(digests) if stored.get(k) != digests.get(k))
        for key in wrong:
            print(f"MISMATCH {key}: {stored.get(key)} != {digests.get(key)}")
        print("fingerprint matches" if not wrong else f"{len(wrong)} mismatch(es)")
        return 1 if wrong else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
