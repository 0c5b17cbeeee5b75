"""The command-success assumptions of `behaviors.preconditions`, checked on real worlds.

Three checks: (1) at random ticks of the built-in scenarios' closed-loop runs, every behavior of
``automated_driving()`` that is invocable there and whose precondition holds yields a command, raising
nothing, from a fresh instance (as when it takes over); (2) in every tick of those runs, the behavior in
control that is committed and whose precondition holds never fails (its trace node has no error); (3)
the fallback's command is total: on random worlds on real maps and none, anywhere on or off them, at
any speed of the domain, among objects anywhere.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arbitration import Behavior, Situation, iter_options
from behaviors.graphs import automated_driving
from behaviors.out_of_domain_stop import OutOfDomainStop
from behaviors.preconditions import PRECONDITIONS, SAFE_STOP_PRECONDITION, precondition
from behaviors.safe_stop import SafeStop
from behaviors.situation import EGO_VELOCITY, SituationSlot, situation
from scenario_library.commands import CorridorCommand, TrajectoryCommand
from scenario_library.commonroad.model import Scenario
from scenario_library.corridor import CorridorError
from scenario_library.library import load, names
from scenario_library.network import RoadNetwork
from scenario_library.world import EgoState, World
from simulation.closed_loop import TickRecord, simulate
from tests.behaviors.planning import emergency_worlds as ew

RUN_SECONDS = 30.0
"""Simulated seconds of each built-in run whose ticks are sampled (its first part)."""


@dataclass(frozen=True, slots=True)
class Run:
    worlds: tuple[World, ...]
    ticks: tuple[TickRecord, ...]


@functools.cache
def run(name: str) -> Run:
    """The worlds and the ticks of ``automated_driving()`` on the built-in scenario ``name``."""
    worlds: list[World] = []

    def seen(world: World) -> Situation:
        worlds.append(world)
        return situation(world)

    result = simulate(load(name), automated_driving(), seen, duration=RUN_SECONDS, record_objects=False)
    assert result.outcome not in ("error", "undefined_state"), result.message
    return Run(tuple(worlds), result.ticks)


def behaviors() -> list[Behavior]:
    """Fresh instances of every behavior of the graph."""
    return [option for option in iter_options(automated_driving()) if isinstance(option, Behavior)]


def test_every_behavior_of_the_graph_states_its_precondition() -> None:
    assert {behavior.name for behavior in behaviors()} == set(PRECONDITIONS)
    with pytest.raises(KeyError, match="NoSuchBehavior"):
        precondition("NoSuchBehavior")


def is_command(command: object) -> bool:
    return isinstance(command, CorridorCommand | TrajectoryCommand)


@pytest.mark.parametrize("name", names())
def test_a_fresh_command_succeeds_where_invocable_and_its_precondition_holds(name: str) -> None:
    worlds = run(name).worlds
    fresh = behaviors()
    driving = {
        behavior.name
        for world in worlds
        for behavior in fresh
        if behavior.name not in ("SafeStop", "OutOfDomainStop")
        and behavior.invocation.evaluate(world.slot(SituationSlot).situation or {})
    }
    # The run's states invoke some driving behavior, so the samples can meet them; lost_route is the
    # built-in made for the fallback, where none applies.
    assert bool(driving) is (name != "lost_route")

    @settings(max_examples=15, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.sampled_from(worlds))
    def check(world: World) -> None:
        values = world.slot(SituationSlot).situation
        assert values is not None
        for behavior in behaviors():
            if behavior.invocation.evaluate(values) and precondition(behavior.name).evaluate(values):
                command = behavior.command(world)  # raising fails the test, naming the error
                assert is_command(command), (behavior.name, world.step, command)

    check()


def test_the_check_finds_a_command_that_fails_where_its_behavior_is_invocable() -> None:
    """Without its precondition, FollowEgoLane's failure at the route's very end would go unstated."""
    follow = next(behavior for behavior in behaviors() if behavior.name == "FollowEgoLane")
    failed = []
    for world in run("emergency_in_parking").worlds:
        values = world.slot(SituationSlot).situation
        assert values is not None
        if follow.invocation.evaluate(values) and values["route.distance_to_end"] == 0.0:
            with pytest.raises(CorridorError, match="nothing left to drive"):
                follow.command(world)
            failed.append(world.step)
            assert not precondition("FollowEgoLane").evaluate(values)
    assert failed


@pytest.mark.parametrize("name", names())
def test_the_committed_behavior_in_control_succeeds_where_its_precondition_holds(name: str) -> None:
    failures = []
    checked = 0
    for tick in run(name).ticks:
        assert tick.decision is not None and tick.situation is not None
        values = Situation(tick.situation)
        for node in tick.decision.trace.tree.walk():
            if node.name not in PRECONDITIONS or not (node.active and node.commitment and node.attempted):
                continue
            if precondition(node.name).evaluate(values):
                checked += 1
                if node.error is not None:
                    failures.append((tick.t, node.name, node.error))
    assert failures == []
    assert checked > 0  # some behavior was in control and committed


# --- the fallback is total ---------------------------------------------------------------------------

EMPTY = Scenario(0.1, "ZAM_Empty-1_1_T-1", lanelets={})
MAPS = {
    "one lane": ew.straight_road(1),
    "three lanes": ew.straight_road(3),
    "curve": ew.curved_road(),
    "two-way curve": ew.two_way_curve(),
    "paper route": load("paper_route"),
    "parking": load("emergency_in_parking"),
    "no lanelets": EMPTY,
}


@functools.cache
def network(key: str) -> RoadNetwork:
    return RoadNetwork.from_scenario(MAPS[key])


def box(key: str) -> tuple[float, float, float, float]:
    """The map's bounding box grown by 30 m (so poses fall off the road and over its edges)."""
    net = network(key)
    if not net.ids:
        return (-50.0, -50.0, 50.0, 50.0)
    points = np.vstack([net.center(lid) for lid in net.ids])
    low, high = points.min(axis=0) - 30.0, points.max(axis=0) + 30.0
    return (float(low[0]), float(low[1]), float(high[0]), float(high[1]))


def any_world(key: str, ego: tuple[float, float, float, float], rows: list[ew.Row]) -> World:
    """A world on map ``key`` (no lane frame: only what SafeStop reads) with the ego and objects."""
    net = network(key)
    x, y, heading, velocity = ego
    return World(
        scenario=MAPS[key],
        network=net,
        route=None,
        problem=None,
        time=0.0,
        step=0,
        dt=0.1,
        ego=EgoState(x, y, heading, velocity),
        objects=ew.objects(rows),
        lane_position=net.locate(x, y, heading) if net.ids else None,
    )


@st.composite
def worlds(draw: st.DrawFn) -> World:
    key = draw(st.sampled_from(sorted(MAPS)))
    x0, y0, x1, y1 = box(key)
    speed = draw(st.one_of(st.just(0.0), st.floats(EGO_VELOCITY.low, EGO_VELOCITY.high)))
    x, y = draw(st.floats(x0, x1)), draw(st.floats(y0, y1))
    heading = draw(st.floats(-math.pi, math.pi))
    rows: list[ew.Row] = []
    for k in range(draw(st.integers(0, 12))):
        near = draw(st.booleans())  # half of them on top of or right around the ego
        ox = x + draw(st.floats(-6.0, 6.0)) if near else draw(st.floats(x0, x1))
        oy = y + draw(st.floats(-3.0, 3.0)) if near else draw(st.floats(y0, y1))
        kind = draw(st.sampled_from(["car", "pedestrian"]))
        rows.append((100 + k, kind, ox, oy, draw(st.floats(-math.pi, math.pi)), draw(st.floats(0.0, 40.0))))
    return any_world(key, (x, y, heading, speed), rows)


@settings(max_examples=150, deadline=None, database=None)
@given(worlds())
def test_the_fallback_command_is_total(world: World) -> None:
    assert is_command(SafeStop().command(world))
    assert is_command(OutOfDomainStop().command(world))


@pytest.mark.parametrize(
    "ego",
    [
        (20.0, 1.75, 0.0, 0.0),  # standing in its lane
        (20.0, 1.75, 0.0, -10.0),  # reversing at the domain's limit
        (20.0, 1.75, math.pi, 15.0),  # facing against its lane
        (20.0, 40.0, 0.0, 15.0),  # off the road
        (399.5, 1.75, 0.0, 60.0),  # at the road's end, at the domain's top speed
        (450.0, 1.75, 0.0, 15.0),  # beyond it
    ],
)
def test_the_fallback_command_at_the_corners(ego: tuple[float, float, float, float]) -> None:
    x = ego[0]
    crowd: list[ew.Row] = [
        (100 + k, "car", x + 5.0 * k - 10.0, 1.75 + 3.5 * (k % 2), 0.0, 0.0) for k in range(6)
    ]
    for key in ("one lane", "no lanelets"):
        assert is_command(SafeStop().command(any_world(key, ego, crowd))), key


@pytest.mark.parametrize("speed", [math.nan, math.inf, -math.inf])
def test_a_speed_that_is_not_a_number(speed: float) -> None:
    """Out of the domain: SafeStop's precondition says it needs a finite speed; OutOfDomainStop, which
    acts exactly then, stops as if at the domain's highest speed."""
    world = any_world("one lane", (20.0, 1.75, 0.0, speed), [])
    values = Situation({"ego.velocity": speed})
    assert not SAFE_STOP_PRECONDITION.evaluate(values)
    command = OutOfDomainStop().command(world)
    assert is_command(command)
    worst = replace(world, ego=replace(world.ego, velocity=-10.0 if speed < 0 else 60.0))
    assert np.array_equal(path(command), path(OutOfDomainStop().command(worst)))


def path(command: object) -> np.ndarray:
    """The points a stop command drives along."""
    if isinstance(command, CorridorCommand):
        return command.reference
    assert isinstance(command, TrajectoryCommand)
    return command.positions
