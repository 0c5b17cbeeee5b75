"""CrossIntersection yields to a pedestrian crossing its way, at the intersection's entry, whatever the
rule for cars; and its virtual stops lie where the entry is, however far the ego has driven since its
corridor was laid."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

import tests.worlds as tw
from behaviors.graphs import automated_driving, situation
from behaviors.planning import Pose
from scenario_library.commonroad.model import Scenario
from scenario_library.library import load
from simulation import RunResult, simulate
from tests.behaviors.planning.lots import world

ENTRY = 100.0
"""The crossroads of ``right_before_left`` begins at x = 100 m on the ego's way (lanelet 102, y 0 to
3.5 m); its box reaches to x = 107 m."""


def _crossing(y: float, heading: float, x: float = 103.5, speed: float = 1.2) -> Scenario:
    """The crossroads without its cars, a pedestrian walking from ``(x, y)``."""
    walker = tw.obstacle(900, "dynamic", "pedestrian", x, y, heading, speed, recorded=400)
    return replace(load("right_before_left"), obstacles={900: walker})


def _flag(scenario: Scenario, x: float = 60.0) -> bool:
    return bool(situation(world(scenario, Pose(x, 1.75, 0.0), velocity=8.0))["intersection.pedestrian"])


def test_a_pedestrian_walking_onto_the_way_across_is_seen() -> None:
    assert _flag(_crossing(6.0, -math.pi / 2))  # from the left, on the way in 1.7 s
    assert _flag(_crossing(-3.0, math.pi / 2))  # from the right
    assert _flag(_crossing(1.75, 0.0, speed=0.0))  # standing on it


@pytest.mark.parametrize(
    ("scenario", "why"),
    [
        (_crossing(12.0, math.pi / 2), "walking away from the way"),
        (_crossing(20.0, -math.pi / 2), "too far to reach it within the horizon"),
        (_crossing(-3.0, 0.0, x=110.0), "beside the road past the box, walking along it"),
        (_crossing(6.0, -math.pi / 2, x=60.0), "crossing the other carriageway's arm"),
    ],
)
def test_a_pedestrian_off_the_way_is_not(scenario: Scenario, why: str) -> None:
    assert not _flag(scenario), why


def test_no_pedestrian_counts_past_the_intersection() -> None:
    assert not _flag(_crossing(6.0, -math.pi / 2), x=150.0)


def _run(scenario: Scenario) -> RunResult:
    return simulate(scenario, automated_driving(), situation, record_objects=False)


def test_the_ego_waits_at_the_entry_while_a_pedestrian_crosses() -> None:
    result = _run(_crossing(12.0, -math.pi / 2))  # on the way from 6.7 s to 10.4 s; the ego is due at 8.4 s
    assert result.outcome == "goal"
    assert not any(t.metrics.collided for t in result.ticks)
    front = 0.5 * result.ticks[0].ego.length
    ticks = [t for t in result.ticks if t.situation is not None]
    waiting = [t for t in ticks if t.situation["intersection.pedestrian"] and t.ego.x + front >= 90.0]
    assert waiting, "the pedestrian was on its way as it came to the junction"
    assert all(t.behavior == "CrossIntersection" for t in waiting)
    assert all(t.ego.x + front < ENTRY for t in waiting)  # it never entered while the walker crossed
    assert max(t.ego.x + front for t in waiting) > ENTRY - 5.0  # it waited at the line, not far before
    entered = next(t for t in ticks if t.ego.x + front >= ENTRY)
    assert entered.t > max(t.t for t in waiting)


def test_the_red_light_stop_lies_at_the_line() -> None:
    result = _run(load("signalised_junction"))
    front = 0.5 * result.ticks[0].ego.length
    red = [t for t in result.ticks if t.situation is not None and t.situation["intersection.red_light"]]
    closest = max(t.ego.x + front for t in red)
    assert ENTRY - 4.0 < closest < ENTRY  # it rolled up to the line (the stop lies 1 m before it)
    assert abs(red[-1].ego.velocity) < 0.5  # nearly stopped there when the light turned green


@given(st.lists(st.tuples(st.floats(80.0, 125.0), st.floats(-20.0, 25.0)), min_size=1, max_size=30))
def test_the_kept_way_area_holds_the_points_a_fresh_one_holds(points: list[tuple[float, float]]) -> None:
    # The way's area is built once per network and way (and prepared); it must be the fresh union.
    from behaviors.situation import _way_area, _way_area_reference

    seen = world(_crossing(6.0, -math.pi / 2), Pose(60.0, 1.75, 0.0), velocity=8.0)
    ways = [(lid,) for lid in seen.network.ids] + [tuple(sorted(seen.network.ids))]
    x, y = (np.array(column) for column in zip(*points, strict=True))
    for way in ways:
        kept = _way_area(seen, way)
        assert _way_area(seen, way) is kept
        fresh = _way_area_reference(seen, way)
        assert kept.equals_exact(fresh, 0.0)
        assert shapely.contains_xy(kept, x, y).tolist() == shapely.contains_xy(fresh, x, y).tolist()
