"""The simulator: set-up from a scenario, determinism, collisions, lead and walkers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from scenario_library.commonroad import read
from scenario_library.commonroad.model import Circle, Obstacle, Scenario, State
from scenario_library.vehicle import BMW_320I
from scenario_library.world import Objects
from simulation import SimulationConfig, SimulationError, Simulator
from simulation.controller import Control
from simulation.plausibility import ImplausibleWorldError
from tests.data import commonroad_file

from .roads import scenario


def traffic_scenario() -> Scenario:
    rows = [(100 + i, "dynamic", "car", 60.0 + 25.0 * i, 1.75 + 3.5 * (i % 3), 0.0, 22.0) for i in range(12)]
    return scenario(rows, length=2000.0)


IDLE = Control(0.0, 0.0)


def drive(sim: Simulator, steps: int, control: Control = IDLE) -> None:
    for _ in range(steps):
        sim.apply(control)


def test_ego_starts_at_the_planning_problem_with_its_box_centre() -> None:
    sim = Simulator(scenario(ego=(20.0, 1.75, 12.0)))
    ego = sim.ego_state()
    assert (ego.x, ego.y, ego.velocity) == pytest.approx((20.0, 1.75, 12.0))
    assert (ego.length, ego.width) == (BMW_320I.length, BMW_320I.width)
    assert sim.dt == 0.1


def test_vehicles_without_recordings_become_agents_and_walkers_walk() -> None:
    rows = [
        (7, "dynamic", "car", 80.0, 5.25, 0.0, 15.0),
        (8, "dynamic", "pedestrian", 200.0, -2.0, math.pi / 2, 1.5),
    ]
    sim = Simulator(scenario(rows))
    assert sim.traffic.ids.tolist() == [7]
    assert sim.walkers.ids.tolist() == [8]
    drive(sim, 10)
    objects = sim.objects()
    walker = objects.index_of(8)
    assert objects.y[walker] == pytest.approx(-2.0 + 1.5, abs=1e-9)
    assert objects.kinds[walker] == "pedestrian"


def test_runs_are_deterministic_given_the_seed() -> None:
    def final(seed: int) -> np.ndarray:
        sim = Simulator(traffic_scenario(), config=SimulationConfig(seed=seed, desired_speed_spread=0.3))
        drive(sim, 200)
        return sim.objects().x

    assert np.array_equal(final(3), final(3))
    assert not np.array_equal(final(3), final(4))


def test_collision_with_a_static_obstacle_is_detected() -> None:
    sim = Simulator(scenario([(9, "static", "parkedVehicle", 60.0, 1.75, 0.0, 0.0)], ego=(20.0, 1.75, 10.0)))
    hits = []
    for _ in range(60):
        hits.append(sim.observe().collision)
        sim.apply(Control(0.0, 0.0))
    assert (9,) in hits
    first = hits.index((9,))
    # Front bumper meets the obstacle's rear: 60 - 2.25 - 2.254 - 20 = 35.5 m at 10 m/s.
    assert first * 0.1 == pytest.approx(3.55, abs=0.11)


def test_lead_reports_gap_ttc_and_headway() -> None:
    sim = Simulator(scenario([(5, "static", "parkedVehicle", 70.0, 1.75, 0.0, 0.0)], ego=(20.0, 1.75, 10.0)))
    lead = sim.observe().lead
    assert lead is not None and lead.object_id == 5
    gap = 70.0 - 20.0 - 0.5 * (4.5 + BMW_320I.length)
    assert lead.distance == pytest.approx(gap)
    assert lead.ttc == pytest.approx(gap / 10.0)
    assert lead.headway == pytest.approx(gap / 10.0)


def test_agents_brake_for_the_ego() -> None:
    rows = [(3, "dynamic", "car", 0.0, 1.75, 0.0, 25.0)]
    sim = Simulator(scenario(rows, count=1, ego=(120.0, 1.75, 0.0)))
    for _ in range(300):
        assert not sim.observe().collision
        sim.apply(Control(0.0, 0.0))
    assert sim.traffic.velocity[0] < 0.1


def test_no_planning_problem_and_no_ego_is_an_error() -> None:
    bare = Scenario(0.1, "ZAM_Bare-1_1_T-1", lanelets=scenario().lanelets)
    with pytest.raises(SimulationError, match="planning problem"):
        Simulator(bare)


def test_traffic_modes_choose_replay_or_agents() -> None:
    path = commonroad_file("USA_US101-3_3_T-1.xml")
    recorded = read(path)
    assert len(Simulator(recorded).replay) == 12 and len(Simulator(recorded).traffic) == 0
    reactive = Simulator(recorded, config=SimulationConfig(traffic="agents"))
    assert len(reactive.replay) == 0 and len(reactive.traffic) > 0
    one_step = scenario([(7, "dynamic", "car", 80.0, 5.25, 0.0, 15.0)])
    assert len(Simulator(one_step).traffic) == 1


def test_replayed_circles_collide_as_circles() -> None:
    base = scenario(ego=(20.0, 1.75, 0.0))
    corner = (20.0 + 0.5 * BMW_320I.length + 0.3, 1.75 + 0.5 * BMW_320I.width + 0.3)
    states = tuple(State(k, position=np.array(corner), orientation=0.0, velocity=0.0) for k in range(1, 5))
    near = Obstacle(
        50, "dynamic", "pedestrian", Circle(0.4), State(0, position=np.array(corner), velocity=0.0), states
    )
    touching = Obstacle(
        51,
        "dynamic",
        "pedestrian",
        Circle(0.4),
        State(0, position=np.array([20.0 + 0.5 * BMW_320I.length + 0.3, 1.75]), velocity=0.0),
        tuple(
            State(k, position=np.array([20.0 + 0.5 * BMW_320I.length + 0.3, 1.75]), velocity=0.0)
            for k in range(1, 5)
        ),
    )
    sim = Simulator(
        Scenario(
            0.1,
            base.benchmark_id,
            lanelets=base.lanelets,
            obstacles={50: near, 51: touching},
            planning_problems=base.planning_problems,
        )
    )
    # The corner pedestrian's bounding box overlaps the ego's, the circle does not.
    assert sim.observe().collision == (51,)


def test_agent_types_follow_traffic_that_changes_at_equal_count() -> None:
    rows = [(100, "dynamic", "car", 80.0, 1.75, 0.0, 20.0), (101, "dynamic", "truck", 140.0, 5.25, 0.0, 20.0)]
    world = scenario(rows, length=2000.0)
    world = dataclasses.replace(
        world,
        obstacles={**world.obstacles, 300: Obstacle(300, "dynamic", "bus", world.obstacles[100].shape)},
    )
    sim = Simulator(world)
    assert sim.objects().obstacle_types == ("car", "truck")
    # Spawn a bus in place of the car: as many agents as before, other ids.
    traffic = sim.traffic
    traffic.ids = np.array([300, 101], dtype=np.int64)
    assert sim.objects().obstacle_types == ("bus", "truck")
    traffic.ids = np.array([101, 555], dtype=np.int64)  # not in the scenario: a car
    assert sim.objects().obstacle_types == ("truck", "car")


def test_an_absurd_world_is_refused_at_set_up() -> None:
    with pytest.raises(ImplausibleWorldError, match="simulation time step 1e\\+300"):
        Simulator(scenario(), config=SimulationConfig(dt=1e300))


def test_an_ego_off_the_road_is_a_warning() -> None:
    assert Simulator(scenario()).warnings == ()
    warnings = Simulator(scenario(ego=(20.0, 40.0, 0.0))).warnings
    assert len(warnings) == 1 and "off the road at (20.0, 40.0)" in warnings[0]


def _same_objects(fast: Objects, plain: Objects) -> None:
    assert fast.kinds == plain.kinds and fast.obstacle_types == plain.obstacle_types
    for name in ("ids", "x", "y", "heading", "velocity", "length", "width"):
        a, b = getattr(fast, name), getattr(plain, name)
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name


@pytest.mark.parametrize("world", ["recorded", "mixed", "walkers", "agents only"])
def test_objects_join_their_fixed_columns_once_and_equal_the_plain_join(world: str) -> None:
    """`objects` keeps the ids, kinds, types and sizes while the agents and the replayed ones
    present stay the same; each step it must equal the plain join bit for bit, through recorded
    obstacles appearing and leaving, agents leaving the road, walkers and static obstacles."""
    if world == "recorded":
        sim = Simulator(read(commonroad_file("USA_US101-3_3_T-1.xml")))
    elif world == "mixed":
        rows = [
            (9, "static", "parkedVehicle", 300.0, 5.25, 0.0, 0.0),
            (100, "dynamic", "car", 60.0, 1.75, 0.0, 15.0),
        ]
        base = scenario(rows, length=2000.0)
        late = Obstacle(  # recorded from 0.5 s to 4 s only
            60,
            "dynamic",
            "car",
            base.obstacles[100].shape,
            State(5, position=np.array([80.0, 5.25]), orientation=0.0, velocity=10.0),
            tuple(
                State(k, position=np.array([80.0 + (k - 5), 5.25]), orientation=0.0, velocity=10.0)
                for k in range(6, 41)
            ),
        )
        sim = Simulator(dataclasses.replace(base, obstacles={**base.obstacles, 60: late}))
        assert len(sim.replay) and len(sim.statics) and len(sim.traffic)
    elif world == "walkers":
        rows = [
            (8, "dynamic", "pedestrian", 60.0, -2.0, math.pi / 2, 1.5),
            (9, "static", "parkedVehicle", 300.0, 5.25, 0.0, 0.0),
            (100, "dynamic", "car", 40.0, 1.75, 0.0, 25.0),
        ]
        sim = Simulator(scenario(rows, length=120.0))
    else:
        sim = Simulator(traffic_scenario())
    sizes, presence = set(), set()
    for _ in range(120):
        fast = sim.objects()
        _same_objects(fast, sim._plain_objects())
        assert not fast.ids.flags.writeable or not sim._non_agents
        sizes.add(len(sim.traffic))
        presence.add(len(fast) - len(sim.traffic))
        sim.apply(IDLE)
    if world == "walkers":
        assert len(sizes) > 1  # the car drove off the short road
    if world in ("recorded", "mixed"):
        assert len(presence) > 1  # recorded obstacles appeared or left
