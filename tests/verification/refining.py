"""The session check with double refinement, as ``verification.session.Session.check`` should make it.

Until the session asks :func:`verification.doubles.refined_check` itself, tests that need a ``sat``
answer to mean "a double-valued witness exists" install this check with the ``refining`` fixture.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from verification.doubles import refined_check, runtime_reals
from verification.session import Session


def _check(self: Session, *assumptions: Any) -> str:
    remaining = self.budget.remaining_ms()
    if remaining <= 0:
        self.reason = f"timeout after {self.budget.timeout_s:g} s"
        return "unknown"
    self.solver.set("timeout", max(1, remaining))
    answer = refined_check(self.solver, runtime_reals([self.compiler], [self.tick]), assumptions)
    if answer == "unknown":
        self.reason = self.solver.reason_unknown() or "no double-valued witness found"
    return answer


@pytest.fixture
def refining(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Sessions whose ``sat`` answers are refined into double-valued models."""
    monkeypatch.setattr(Session, "check", _check)
    yield
