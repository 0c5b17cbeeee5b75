"""The traffic light before the next intersection, as CrossIntersection reads it."""

from __future__ import annotations

from dataclasses import replace

from behaviors.intersection_facts import light_before, red_light
from behaviors.planning import Pose
from behaviors.situation import lanes_ahead, situation
from scenario_library.library import load
from tests.behaviors.planning.lots import world


def _facts(time: float, x: float = 40.0) -> tuple[str | None, bool, bool]:
    scenario = load("signalised_junction")
    at = replace(world(scenario, Pose(x, 1.75, 0.0), velocity=10.0), time=time)
    inside = frozenset(lid for lid in at.network.ids if "intersection" in at.network.types(lid))
    ahead = lanes_ahead(at)
    return (
        light_before(at, ahead, inside),
        red_light(at, ahead, inside),
        bool(situation(at)["intersection.red_light"]),
    )


def test_red_then_green_by_the_lights_cycle() -> None:
    assert _facts(0.0) == ("red", True, True)
    assert _facts(8.9) == ("red", True, True)
    assert _facts(9.0) == ("green", False, False)
    assert _facts(60.0) == ("green", False, False)  # green for 60 s
    assert _facts(69.0 + 0.1) == ("red", True, True)  # then the 69 s cycle repeats


def test_no_light_past_the_junction_or_without_lights() -> None:
    assert _facts(0.0, x=150.0)[:2] == (None, False)
    scenario = load("urban_intersection")
    at = world(scenario, Pose(50.0, 1.75, 0.0), velocity=10.0)
    assert light_before(at, lanes_ahead(at), frozenset()) is None
