"""The worst cases of the evidence: the runs an assessor replays first, with their files and commands.

Failed runs come first, then the lowest minimum TTC. Each case names a file to open and the command
that re-runs it: a built-in scenario's or a given CommonRoad file, an open regression-corpus entry,
and for a campaign run the generated scenario written beside the report as ``replays/*.xml``. That
file is regenerated from the run's seed and the bundle's ODD and written only when it hashes to the
scenario the campaign ran (recorded in the bundle), so a changed generator cannot pass off another
scenario as the one judged.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from reports.errors import ReportError
from reports.evidence import Evidence
from reports.runs import odd_from_dict

__all__ = ["LIMIT", "WorstCase", "replay_files", "replay_name", "worst_cases"]

LIMIT = 10
"""Cases shown besides every failed one."""


@dataclass(frozen=True, slots=True)
class WorstCase:
    """One row of the worst-cases table; ``file`` is a link target (absolute path or relative to the
    report), empty when there is none, and ``note`` says why."""

    run: str
    source: str
    failed: tuple[str, ...]
    min_ttc: float | None
    min_headway: float | None
    file: str
    command: str
    note: str = ""

    @property
    def href(self) -> str:
        """The link to ``file``: a ``file:`` URI for an absolute path, else the relative path."""
        path = Path(self.file)
        return path.as_uri() if path.is_absolute() else self.file


def replay_name(index: int) -> str:
    """Where the replay file of campaign run ``index`` lies, relative to the report."""
    return f"replays/campaign-run-{index}.xml"


def replay_files(evidence: Evidence) -> tuple[dict[str, bytes], dict[int, str]]:
    """The campaign worst runs' scenarios as CommonRoad XML by relative path, and per run index
    without a file the reason."""
    if evidence.campaign is None:
        return {}, {}
    from property_tests.strategies import seeded_scenario
    from scenario_library.commonroad import to_bytes

    try:
        odd = odd_from_dict(evidence.configuration.odd)
    except ReportError:
        reason = "no replay file: the bundle's ODD is not one this version can generate from"
        return {}, {int(w["index"]): reason for w in evidence.campaign["worst"]}
    files: dict[str, bytes] = {}
    missing: dict[int, str] = {}
    for worst in evidence.campaign["worst"]:
        data = to_bytes(seeded_scenario(int(worst["seed"]), odd).scenario)
        if hashlib.sha256(data).hexdigest() == worst["scenario_sha256"]:
            files[replay_name(int(worst["index"]))] = data
        else:
            missing[int(worst["index"])] = (
                "stale: this version generates another scenario from the seed; replay file not written"
            )
    return files, missing


def _rank(case: WorstCase) -> tuple[bool, bool, float]:
    return (not case.failed, case.min_ttc is None, case.min_ttc or 0.0)


def worst_cases(evidence: Evidence, missing: dict[int, str], limit: int = LIMIT) -> list[WorstCase]:
    """Every failed run and the ``limit`` lowest-TTC others, worst first; ``missing`` is the reason
    per campaign run index that has no replay file (from `replay_files`)."""
    spec = evidence.configuration.spec
    cases: list[WorstCase] = []
    for run in evidence.scenarios:
        cases.append(
            WorstCase(
                f"scenario {run.name}",
                run.source,
                tuple(run.failed),
                run.metrics.get("min_ttc"),
                run.metrics.get("min_headway"),
                run.file,
                f"{run.replay} --graph {spec}",
            )
        )
    campaign: dict[str, Any] = evidence.campaign or {"worst": []}
    for worst in campaign["worst"]:
        index = int(worst["index"])
        note = missing.get(index, "")
        if not worst.get("reproduced", True):
            note = "; ".join(filter(None, ["the replay did not reproduce the stored record", note]))
        cases.append(
            WorstCase(
                f"campaign run {index} (seed {worst['seed']})",
                "campaign",
                tuple(worst["failed"]),
                worst.get("min_ttc"),
                worst.get("min_headway"),
                "" if index in missing else replay_name(index),
                str(worst["replay"]),
                note,
            )
        )
    for entry in evidence.known_unsafe:
        if entry["source"] == "corpus":
            cases.append(
                WorstCase(
                    f"corpus {entry['name']}",
                    "corpus",
                    (str(entry["property"]),),
                    None,
                    None,
                    str(entry.get("file", "")),
                    str(entry["replay"]),
                    "open regression-corpus entry",
                )
            )
    ranked = sorted(cases, key=_rank)
    failed = [c for c in ranked if c.failed]
    rest = [c for c in ranked if not c.failed]
    return failed + rest[:limit]
