"""Closed-loop runs: every way a run can end, and what it records per tick."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
import shapely

from arbitration import Behavior, PriorityArbitrator, Situation, boolean
from behaviors.lane_keeping import lane_keeping_graph, situation
from scenario_library.commands import CorridorCommand
from scenario_library.commonroad.model import (
    Circle,
    Interval,
    LaneletSet,
    Polygon,
    Rectangle,
    ShapeGroup,
    State,
)
from scenario_library.world import World
from simulation.closed_loop import Experiment, _covers_point, goal_reached, simulate

from .roads import scenario

FLAG = boolean("test.flag")


def straight_command(world: World) -> CorridorCommand:
    """Full speed ahead along lane 1, blind to everything."""
    xs = np.linspace(0.0, 1000.0, 51)
    return CorridorCommand.of(
        np.column_stack([xs, np.full_like(xs, 3.5)]),
        np.column_stack([xs, np.zeros_like(xs)]),
        np.column_stack([xs, np.full_like(xs, 1.75)]),
        np.full_like(xs, 20.0),
        open_end=True,
    )


def test_lane_keeping_run_records_every_tick() -> None:
    result = simulate(scenario(), lane_keeping_graph(), situation, duration=3.0)
    assert result.outcome == "duration"
    assert len(result.ticks) == 31
    assert [t.t for t in result.ticks[:3]] == pytest.approx([0.0, 0.1, 0.2])
    assert all(t.path == ("LANE_KEEPING", "FollowLane") for t in result.ticks)
    assert result.ticks[0].metrics.within_lanelet == 1
    last = result.ticks[-1].to_dict()
    assert last["path"] == ["LANE_KEEPING", "FollowLane"]
    assert set(last["situation"]) == {"ego.velocity", "route.on_route", "ego.on_lane"}
    assert last["situation"]["route.on_route"] is True
    assert result.ticks[-1].decision is not None
    assert "FollowLane" in result.summary()


def test_the_world_each_tick_is_the_environment_model() -> None:
    worlds: list[World] = []

    def capture(world: World) -> Situation:
        worlds.append(world)
        return situation(world)

    rows = [(7, "dynamic", "car", 80.0, 1.75, 0.0, 15.0)]
    simulate(scenario(rows), lane_keeping_graph(), capture, duration=0.5)
    world = worlds[-1]
    assert world.on_route and world.ego_lanelet == 1 and world.route is not None
    assert world.map is world.network
    assert world.objects.ids.tolist() == [7]
    assert world.lead is not None and world.lead.object_id == 7
    assert world.predict().shape[:2] == (1, len(world.objects.prediction_times(world.prediction_horizon)))
    assert world.time == pytest.approx(0.5)


def test_collision_ends_the_run() -> None:
    blind = PriorityArbitrator("BLIND")
    blind.add(Behavior("Straight", invocation=True, command=straight_command))
    rows = [(9, "static", "parkedVehicle", 80.0, 1.75, 0.0, 0.0)]
    result = simulate(scenario(rows), blind, lambda w: Situation({}), duration=20.0)
    assert result.outcome == "collision"
    assert result.ticks[-1].metrics.collision == (9,)
    assert "9" in result.message


def test_acc_avoids_the_same_obstacle() -> None:
    rows = [(9, "static", "parkedVehicle", 80.0, 1.75, 0.0, 0.0)]
    result = simulate(scenario(rows), lane_keeping_graph(), situation, duration=20.0, standstill_timeout=5.0)
    assert result.outcome == "standstill"
    assert not any(t.metrics.collided for t in result.ticks)


def test_undefined_state_ends_the_run_with_its_trace() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("OnlyIfFlag", invocation=FLAG, command=straight_command))
    result = simulate(scenario(), root, lambda w: Situation({"test.flag": w.time < 0.25}), duration=5.0)
    assert result.outcome == "undefined_state"
    assert len(result.ticks) == 4 and result.ticks[-1].path == ()
    assert result.failure is not None


@pytest.mark.parametrize("where", ["situation", "command"])
def test_exceptions_end_the_run_never_the_harness(where: str) -> None:
    def bad_situation(world: World) -> Situation:
        if where == "situation" and world.step == 2:
            raise RuntimeError("sensor failure")
        return Situation({})

    def bad_command(world: World) -> Any:
        return "not a command" if where == "command" else straight_command(world)

    root = PriorityArbitrator("ROOT")
    root.add(Behavior("B", invocation=True, command=bad_command))
    result = simulate(scenario(), root, bad_situation, duration=5.0)
    assert result.outcome == "error"
    assert ("sensor failure" if where == "situation" else "TypeError") in result.message
    assert result.failure is not None and "Traceback" in result.failure["traceback"]


def test_goal_needs_position_time_and_velocity() -> None:
    goal = State(Interval(10, 20), position=LaneletSet((1,)), velocity=Interval(0.0, 30.0))
    run = Experiment(lane_keeping_graph(), situation)
    result = simulate(scenario(goal=goal), run.graph, run.situation, duration=10.0)
    assert result.outcome == "goal"
    assert result.ticks[-1].t == pytest.approx(1.0)
    assert result.ticks[-1].step == 10


def test_goal_reached_is_false_off_the_goal_lanelets() -> None:
    goal = State(Interval(0, 20), position=LaneletSet((3,)))
    worlds: list[World] = []

    def remember(world: World) -> Situation:
        worlds.append(world)
        return situation(world)

    simulate(scenario(goal=goal), lane_keeping_graph(), remember, duration=0.2)
    problem = worlds[0].problem
    assert problem is not None and not goal_reached(problem, worlds[0])


def test_gaps_in_the_ego_lane_and_beside_it() -> None:
    worlds: list[World] = []

    def capture(world: World) -> Situation:
        worlds.append(world)
        return situation(world)

    rows = [
        (7, "dynamic", "car", 80.0, 5.25, 0.0, 20.0),
        (8, "dynamic", "car", 0.0, 5.25, 0.0, 25.0),
        (9, "static", "parkedVehicle", 200.0, 1.75, 0.0, 0.0),
    ]
    simulate(scenario(rows, ego=(20.0, 1.75, 20.0)), lane_keeping_graph(), capture, duration=0.0)
    world = worlds[0]
    left = world.gap("left")
    assert left.exists and left.ahead is not None and left.behind is not None
    assert (left.ahead.object_id, left.behind.object_id) == (7, 8)
    half = 0.5 * (4.5 + world.ego.length)
    assert left.ahead.distance == pytest.approx(60.0 - half)
    assert left.behind.distance == pytest.approx(20.0 - half)
    assert left.behind.ttc == pytest.approx((20.0 - half) / 5.0)
    ego = world.gap("ego")
    assert ego.ahead is not None and ego.ahead.object_id == 9 and ego.behind is None
    assert not world.gap("right").exists


@pytest.mark.parametrize("ego", [(20.0, 1.75, 15.0), (20.0, -6.0, 8.0)], ids=["in lane", "off road"])
def test_safe_stop_without_a_route_brings_the_ego_to_rest(ego: tuple[float, float, float]) -> None:
    unreachable = State(Interval(0, 10), position=LaneletSet((999,)))
    result = simulate(
        scenario(goal=unreachable, ego=ego),
        lane_keeping_graph(),
        situation,
        duration=30.0,
        standstill_timeout=2.0,
    )
    assert result.outcome == "standstill"
    assert set(result.behaviors()) == {"SafeStop"}
    assert abs(result.ticks[-1].ego.velocity) < 0.05
    expected = "corridor:stop" if ego[1] > 0 else "trajectory:stop"
    assert result.ticks[-1].command == expected


def test_an_absurd_world_ends_as_an_error_at_set_up() -> None:
    for result in (
        simulate(scenario(), lane_keeping_graph(), situation, duration=1.0, dt=1e300),
        simulate(scenario(ego=(1e308, 1.75, 10.0)), lane_keeping_graph(), situation, duration=1.0),
    ):
        assert result.outcome == "error" and result.ticks == ()
        assert "not a plausible world" in result.message
        assert result.failure is not None and result.failure["error"] == "ImplausibleWorldError"


@pytest.mark.parametrize("stage", ["observe", "measure", "goal"])
def test_failures_of_observation_metrics_and_goal_are_contained(
    stage: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    import simulation.closed_loop as closed_loop
    from simulation.simulator import Simulator

    def broken(*_: Any, **__: Any) -> Any:
        raise FloatingPointError(f"{stage} broke")

    target = {"observe": (Simulator, "observe"), "measure": (closed_loop, "measure")}.get(
        stage, (closed_loop, "goal_reached")
    )
    monkeypatch.setattr(*target, broken)
    result = simulate(scenario(), lane_keeping_graph(), situation, duration=1.0)
    assert result.outcome == "error"
    assert f"FloatingPointError at t=0.00 s: {stage} broke" in result.message


def test_should_stop_ends_the_run_as_interrupted_with_every_tick_kept() -> None:
    seen: list[float] = []
    result = simulate(
        scenario(),
        lane_keeping_graph(),
        situation,
        duration=5.0,
        on_tick=lambda record: seen.append(record.t),
        should_stop=lambda: len(seen) >= 7,
    )
    assert result.outcome == "interrupted" and "interrupted at t=0.60 s" in result.message
    assert [t.t for t in result.ticks] == seen and len(seen) == 7


@pytest.mark.parametrize("duration", [-1.0, math.nan, math.inf, -math.inf])
def test_a_duration_that_never_ends_is_refused(duration: float) -> None:
    with pytest.raises(ValueError, match="duration must be finite"):
        simulate(scenario(), lane_keeping_graph(), situation, duration=duration)


@pytest.mark.parametrize("seed", [-1, True, 1.5])
def test_a_seed_is_a_non_negative_integer(seed: Any) -> None:
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        simulate(scenario(), lane_keeping_graph(), situation, duration=1.0, seed=seed)


def test_an_ego_off_the_road_is_warned_about_in_the_result() -> None:
    result = simulate(scenario(ego=(20.0, 40.0, 0.0)), lane_keeping_graph(), situation, duration=0.5)
    assert len(result.warnings) == 1 and "off the road" in result.summary()
    assert simulate(scenario(), lane_keeping_graph(), situation, duration=0.5).warnings == ()


@pytest.mark.parametrize(
    "shape",
    [
        Rectangle(4.0, 2.0, np.array([10.0, 1.75]), 0.3),
        Rectangle(6.0, 3.5, np.array([0.0, 0.0])),
        Circle(1.5, np.array([-3.0, 2.0])),
        Polygon(np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [1.0, 1.0], [1.0, 4.0], [0.0, 4.0]])),
        ShapeGroup((Rectangle(2.0, 2.0, np.array([0.0, 0.0])), Circle(1.0, np.array([5.0, 0.0])))),
    ],
)
def test_a_goal_shape_covers_a_point_as_its_geometry_does(shape: Any) -> None:
    """The goal test skips the point geometry outside the shape's bounds; on every point of a grid
    through the shape, its bounds, corners and edges, it must answer as ``covers`` does."""
    geometry = shape.geometry()
    x0, y0, x1, y1 = geometry.bounds
    xs = sorted({*np.linspace(x0 - 1.0, x1 + 1.0, 23).tolist(), x0, x1, math.nextafter(x0, -math.inf)})
    ys = sorted({*np.linspace(y0 - 1.0, y1 + 1.0, 23).tolist(), y0, y1, math.nextafter(y1, math.inf)})
    corners = [(float(x), float(y)) for x, y in shapely.get_coordinates(geometry.boundary)]
    for x, y in [*((x, y) for x in xs for y in ys), *corners, (math.nan, 0.0)]:
        assert _covers_point(shape, x, y) == geometry.covers(shapely.Point(x, y)), (x, y)
