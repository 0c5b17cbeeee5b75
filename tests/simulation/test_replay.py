"""Replayed obstacles are where their recorded trajectories say, on every shared CommonRoad file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from scenario_library.commonroad import read
from scenario_library.commonroad.model import Obstacle, Rectangle, Scenario
from scenario_library.vehicle import VehicleState
from simulation.controller import Control
from simulation.replay import Replay
from simulation.simulator import SimulationConfig, Simulator
from tests.data import commonroad_files


def recorded(scenario: Scenario) -> list[Obstacle]:
    return [o for o in scenario.obstacles.values() if o.kind == "dynamic" and o.trajectory]


def dynamic(scenario: Scenario) -> list[Obstacle]:
    return [o for o in scenario.obstacles.values() if o.kind == "dynamic" and o.initial_state is not None]


FILES = commonroad_files()
WITH_DYNAMIC = [f for f in FILES if dynamic(read(f))]
WITH_TRAJECTORIES = [f for f in FILES if recorded(read(f))]


def test_shared_files_with_trajectories_exist() -> None:
    assert len(WITH_TRAJECTORIES) >= 10
    assert len(WITH_DYNAMIC) > len(WITH_TRAJECTORIES)


@pytest.mark.parametrize("path", WITH_DYNAMIC, ids=lambda p: p.name)
def test_replay_matches_every_recorded_state(path: Path) -> None:
    """Every dynamic obstacle, replayed, is at each recorded position at its time step."""
    scenario = read(path)
    obstacles = dynamic(scenario)
    replay = Replay(obstacles, scenario.time_step)
    index = {int(i): k for k, i in enumerate(replay.ids)}
    last = max(o.final_time_step or 0 for o in obstacles)
    for step in range(0, last + 2):
        x, y, _, _, present = replay.at(step * scenario.time_step)
        for obstacle in obstacles:
            state = obstacle.state_at_time(step)
            k = index[obstacle.obstacle_id]
            if step > (obstacle.final_time_step or 0):
                assert not present[k]
            if state is None or state.point is None:
                continue
            assert present[k]
            assert abs(x[k] - state.point[0]) <= 1e-6
            assert abs(y[k] - state.point[1]) <= 1e-6


@pytest.mark.parametrize("path", WITH_TRAJECTORIES[:4], ids=lambda p: p.name)
def test_simulator_replays_at_the_scenario_step(path: Path) -> None:
    scenario = read(path)
    ego = VehicleState(-1e4, -1e4, 0.0, 0.0)
    sim = Simulator(scenario, ego=ego, config=SimulationConfig())
    assert sim.dt == scenario.time_step
    obstacle = recorded(scenario)[0]
    shape = obstacle.shape
    for _ in range(min(20, obstacle.final_time_step or 0)):
        sim.apply(Control(0.0, 0.0))
    objects = sim.objects()
    state = obstacle.state_at_time(sim.steps)
    if state is None or state.point is None:
        return
    i = objects.index_of(obstacle.obstacle_id)
    offset = shape.center if isinstance(shape, Rectangle) else np.zeros(2)
    if not np.any(offset):
        assert objects.x[i] == pytest.approx(state.point[0], abs=1e-6)
        assert objects.y[i] == pytest.approx(state.point[1], abs=1e-6)


def test_between_samples_positions_are_interpolated() -> None:
    scenario = read(WITH_TRAJECTORIES[0])
    obstacle = recorded(scenario)[0]
    replay = Replay([obstacle], scenario.time_step)
    a = obstacle.state_at_time(1)
    b = obstacle.state_at_time(2)
    assert a is not None and b is not None and a.point is not None and b.point is not None
    x, y, _, _, present = replay.at(1.5 * scenario.time_step)
    assert present[0]
    assert x[0] == pytest.approx(0.5 * (a.point[0] + b.point[0]))
    assert y[0] == pytest.approx(0.5 * (a.point[1] + b.point[1]))


@pytest.mark.parametrize("path", WITH_TRAJECTORIES[:6], ids=lambda p: p.stem)
def test_the_step_table_gives_the_plain_boxes(path: Path) -> None:
    # Every recorded step (and times between, before and after them) as `at` and the box offset give.
    scenario = read(path)
    replay = Replay(recorded(scenario), scenario.time_step)
    dt = scenario.time_step
    size = replay._x.shape[1]
    times = [(replay.first_step + k) * dt for k in range(-2, size + 2)]
    times += [(replay.first_step + k + 0.37) * dt for k in range(-1, size + 1, 7)]
    for time in times:
        found, expected = replay.moving_boxes(time), replay._moving_boxes_reference(time)
        for mine, theirs in zip(found, expected, strict=True):
            assert mine.dtype == theirs.dtype and mine.flags.writeable
            np.testing.assert_array_equal(mine, theirs)


def _walker(speeds: list[float], xs: list[float]) -> Obstacle:
    """A pedestrian walking along y = 0 through ``xs`` with the recorded ``speeds``, 0.1 s apart."""
    from scenario_library.commonroad.model import Circle, State

    states = [
        State(time_step=k, position=np.array([x, 0.0]), orientation=0.0, velocity=v)
        for k, (x, v) in enumerate(zip(xs, speeds, strict=True))
    ]
    return Obstacle(800, "dynamic", "pedestrian", Circle(0.3), states[0], trajectory=tuple(states[1:]))


def test_a_walker_recorded_standing_while_it_walks_is_replayed_walking() -> None:
    """The corpus entry ``pedestrian_crossing_hit``: a walker recorded at velocity 0 walked onto the
    road and was hit, its prediction standing still."""
    xs = [0.14 * k for k in range(20)]
    replay = Replay([_walker([0.0] * 20, xs)], 0.1)
    assert replay.contradicted == [(800, 18, 20)]  # all but the first and last state
    _, _, _, velocity, _ = replay.at(1.0)
    assert velocity[0] == pytest.approx(1.4)


def test_a_speed_recorded_too_high_or_a_jump_into_view_is_replayed_as_recorded() -> None:
    walking = Replay([_walker([3.0] * 20, [0.14 * k for k in range(20)])], 0.1)  # cautious: kept
    assert walking.contradicted == []
    assert walking.at(1.0)[3][0] == pytest.approx(3.0)
    jump = [0.0] * 10 + [30.0] * 10  # standing out of sight, then standing in view
    appearing = Replay([_walker([0.0] * 20, jump)], 0.1)
    assert appearing.contradicted == []
    assert appearing.at(1.0)[3][0] == 0.0


def test_the_simulator_warns_of_recorded_speeds_the_positions_contradict() -> None:
    scenario = read(
        Path(__file__).resolve().parents[2] / "property_tests/regressions/pedestrian_crossing_hit.xml"
    )
    sim = Simulator(scenario)
    assert any(
        "obstacle 800" in warning and "contradicts its positions" in warning for warning in sim.warnings
    )
