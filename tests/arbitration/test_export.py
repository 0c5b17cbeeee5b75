"""Static export to Graphviz DOT and Mermaid."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from arbitration import Behavior, CostArbitrator, PriorityArbitrator, to_dot, to_mermaid


def build() -> PriorityArbitrator:
    urban = CostArbitrator("URBAN_DRIVING", lambda candidates, context: [0.0 for _ in candidates])
    urban.add(Behavior("FollowEgoLane", invocation=True, command=lambda c: 1), interruptable=True)
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    root.add(Behavior("ParkNearGoal", invocation=False, command=lambda c: 0))
    root.add(urban)
    root.add(Behavior('Safe "Stop"', invocation=True, command=lambda c: 2), fallback=True)
    return root


def test_dot_structure_and_colours() -> None:
    root = build()
    trace = root.tick({}).trace
    dot = to_dot(root, trace)
    assert dot.startswith('digraph "AUTOMATED_DRIVING" {')
    assert '"AUTOMATED_DRIVING" -> "URBAN_DRIVING" [label="2"];' in dot
    assert '"AUTOMATED_DRIVING" -> "Safe \\"Stop\\"" [label="3, fallback"];' in dot
    assert '"URBAN_DRIVING" -> "FollowEgoLane" [label="interruptable"];' in dot
    assert 'fillcolor="#2e7d32"' in dot  # the active branch
    assert 'fillcolor="#d0d0d0"' in dot  # ParkNearGoal: invocation false
    assert "rounded" in dot.split('"FollowEgoLane" [')[1].split("\n")[0]


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
def test_dot_is_accepted_by_graphviz() -> None:
    result = subprocess.run(
        ["dot", "-Tsvg"], input=to_dot(build()), capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr


def test_mermaid() -> None:
    root = build()
    mermaid = to_mermaid(root, root.tick({}).trace)
    lines = mermaid.splitlines()
    assert lines[0] == "flowchart TD"
    assert '  URBAN_DRIVING["URBAN_DRIVING<br/>[cost]"]' in lines
    assert '  ParkNearGoal("ParkNearGoal")' in lines
    assert "  AUTOMATED_DRIVING -->|3, fallback| Safe__Stop_" in lines
    assert "  style URBAN_DRIVING fill:#2e7d32,color:#fff" in lines
