"""Traces: exact per-node facts, JSON and text renderings."""

from __future__ import annotations

import json

from arbitration import CostArbitrator, PriorityArbitrator
from tests.arbitration.dummies import Dummy, situation


def build() -> tuple[PriorityArbitrator, Dummy, Dummy, Dummy, Dummy]:
    park, follow, change, stop = (
        Dummy("ParkNearGoal"),
        Dummy("FollowEgoLane"),
        Dummy("ChangeLaneRight"),
        Dummy("SafeStop"),
    )
    urban = CostArbitrator(
        "URBAN_DRIVING", lambda candidates, context: [len(c.option.name) for c in candidates], hysteresis=1.0
    )
    urban.add(follow, interruptable=True).add(change, interruptable=True)
    root = PriorityArbitrator("AUTOMATED_DRIVING")
    root.add(park).add(urban).add(stop, fallback=True)
    return root, park, follow, change, stop


def test_trace_records_every_node() -> None:
    root, park, follow, change, stop = build()
    names = ("FollowEgoLane", "ChangeLaneRight", "SafeStop")
    decision = root.tick(situation(park, follow, change, stop, invocable=names, committed=("FollowEgoLane",)))
    tree = decision.trace.tree
    assert tree.name == "AUTOMATED_DRIVING" and tree.kind == "priority"
    park_node = decision.trace.node("ParkNearGoal")
    assert (park_node.invocation, park_node.applicable, park_node.attempted) == (False, False, False)
    urban = decision.trace.node("URBAN_DRIVING")
    assert urban.invocation and urban.chosen and urban.attempted
    follow_node = decision.trace.node("FollowEgoLane")
    assert follow_node.chosen and follow_node.cost == len("FollowEgoLane") and follow_node.interruptable
    change_node = decision.trace.node("ChangeLaneRight")
    assert change_node.cost == len("ChangeLaneRight") and not change_node.chosen
    stop_node = decision.trace.node("SafeStop")
    assert stop_node.fallback and stop_node.applicable and not stop_node.attempted


def test_trace_reports_the_state_before_the_tick() -> None:
    root, park, follow, change, stop = build()
    root.tick(situation(park, follow, change, stop, invocable=("SafeStop",)))
    decision = root.tick(situation(park, follow, change, stop, invocable=("ParkNearGoal",)))
    assert decision.trace.node("SafeStop").active
    assert not decision.trace.node("ParkNearGoal").active
    assert decision.trace.node("ParkNearGoal").chosen


def test_trace_is_json_serialisable() -> None:
    root, park, follow, change, stop = build()
    decision = root.tick(situation(park, follow, change, stop, invocable=("SafeStop",)))
    document = json.loads(json.dumps(decision.to_dict()))
    assert document["path"] == ["AUTOMATED_DRIVING", "SafeStop"]
    assert document["trace"]["tree"]["children"][2]["chosen"] is True
    assert document["trace"]["situation"]["SafeStop.invocation"] is True
    assert json.loads(decision.trace.to_json())["tree"]["name"] == "AUTOMATED_DRIVING"


def test_text_tree() -> None:
    root, park, follow, change, stop = build()
    names = ("FollowEgoLane", "ChangeLaneRight", "SafeStop")
    text = root.tick(situation(park, follow, change, stop, invocable=names)).trace.text()
    lines = text.splitlines()
    assert lines[0].startswith("AUTOMATED_DRIVING [priority]")
    assert lines[1].startswith("├── ParkNearGoal [behavior] invocation=F")
    assert lines[2].startswith("├── URBAN_DRIVING [cost]") and lines[2].endswith("<= chosen")
    assert lines[3].startswith("│   ├── FollowEgoLane [behavior, interruptable]") and "cost=13" in lines[3]
    assert lines[4].startswith("│   └── ChangeLaneRight") and "cost=15" in lines[4]
    assert lines[5].startswith("└── SafeStop [behavior, fallback]")
