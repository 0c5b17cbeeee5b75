"""The summary of a check: the worst status decides, each status has its own exit code."""

from __future__ import annotations

import pytest

from verification import CheckSummary, Result
from verification.result import Status


def _summary(*statuses: Status) -> CheckSummary:
    results = tuple(Result(f"p{i}", status, 0.0, "") for i, status in enumerate(statuses))
    return CheckSummary("ROOT", "the domain of 'ROOT'", results, 0.0)


@pytest.mark.parametrize(
    ("statuses", "status", "code"),
    [
        (("proved", "proved"), "proved", 0),
        (("proved", "counterexample", "unknown"), "counterexample", 1),
        (("proved", "unknown", "bounded"), "unknown", 3),
        (("proved", "bounded", "vacuous"), "bounded", 4),
        (("vacuous", "vacuous"), "vacuous", 5),
        (("proved", "vacuous"), "proved", 0),
    ],
)
def test_the_worst_status_decides_the_exit_code(statuses: tuple[Status, ...], status: str, code: int) -> None:
    summary = _summary(*statuses)
    assert summary.status == status
    assert summary.exit_code == code


def test_the_table_prints_what_a_verdict_rests_on() -> None:
    facts = ("the domain gives v >= 0",)
    result = Result("p", "proved", 0.0, "holds", commands=("SafeStop",), assumptions=facts)
    table = CheckSummary("ROOT", "the domain of 'ROOT'", (result,), 0.0).table()
    assert "rests on: commands of SafeStop succeed; the domain gives v >= 0" in table
    assert "domain: the domain of 'ROOT'" in table
