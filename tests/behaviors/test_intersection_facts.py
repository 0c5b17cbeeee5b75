"""The traffic light and the rule of the right at the next intersection, as CrossIntersection reads them."""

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


def _junction(keep: tuple[int, ...], velocity: float = 2.0) -> dict[str, object]:
    """The situation 60 m before the unsigned crossroads with only the cars ``keep`` (800 from the
    ego's right, 801 from its left, moved near) at their first state; slow, so both are due first."""
    scenario = load("right_before_left")
    kept = {k: v for k, v in scenario.obstacles.items() if k in keep}
    if 801 in kept:  # 40 m from the box, as close as the one from the right
        first = kept[801].initial_state
        kept[801] = replace(kept[801], initial_state=replace(first, position=first.position - [0.0, 40.0]))
    scenario = replace(scenario, obstacles=kept)
    return dict(situation(world(scenario, Pose(40.0, 1.75, 0.0), velocity=velocity)))


def _unsigned(name: str) -> object:
    values = situation(world(load(name), Pose(40.0, 1.75, 0.0), velocity=8.0))
    return values["intersection.right_before_left"]


def test_an_unsigned_crossroads_is_right_before_left_and_a_signed_one_is_not() -> None:
    assert _junction(())["intersection.right_before_left"] is True
    assert _unsigned("urban_intersection") is False  # yield and priority signs
    assert _unsigned("signalised_junction") is False  # a light


def test_only_a_car_from_the_right_is_a_conflict_from_the_right() -> None:
    from_right = _junction((800,))
    assert from_right["intersection.conflict"] is True and from_right["intersection.conflict_right"] is True
    from_left = _junction((801,))
    assert from_left["intersection.conflict"] is True and from_left["intersection.conflict_right"] is False
    assert _junction(())["intersection.conflict"] is False
    assert _junction((800,), velocity=30.0)["intersection.conflict_right"] is False, (
        "the ego is through first"
    )
