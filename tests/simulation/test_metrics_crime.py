"""The ego's gap, TTC and time headway cross-checked against ``commonroad-crime`` (a test-only oracle).

What the project reports per tick (`simulation.metrics.StepMetrics`, whose minima per run the campaign
and the reports keep), all for the lead, the closest object ahead in the ego's lane:
``lead_distance``, the bumper-to-bumper gap along the lane (m); ``ttc``, the gap over the closing
speed of the two lane-projected velocities (constant velocity, s; 0 once the boxes overlap along the
lane, ``inf`` when not closing); ``headway``, the gap over the ego's lane-projected speed (s). The
crime 0.4.5 measures nearest in meaning are HW, TTC and THW. Both sides read one CommonRoad scenario:
a real file of ``tests/data/commonroad`` whose recorded ego the simulator replays pose by pose, or a
closed-loop run of our simulator written as CommonRoad XML, the ego a dynamic obstacle and the leads
as the simulator observed them.

How crime's definitions differ from ours, precisely, and what is asserted (a lane is *straight* where
the lane headings under both vehicles differ by at most `STRAIGHT`, *along +x* where both are within
`STRAIGHT` of 0):

- HW (``measure.distance.hw``): the lead's rear minus the ego's front along crime's curvilinear frame,
  which is fixed by the ego's *initial* lanelet (its corner-cut, resampled centre line with two
  predecessors and successors; a ramp's ego is not followed onto the main road), rounded to 0.01 m,
  ``inf`` when negative or when the lead occupies none of the ego's lanelets and their neighbours
  along the road. It finds the fronts by adding half a length to *both* Cartesian coordinates
  of the centres (``position + length / 2``), a shift along the lane only on lanes along +x: where the
  lane under a vehicle has heading ``h`` that vehicle's end lies ``L / 2 * (1 - cos h - sin h)``
  farther than ours. Asserted on straight lanes: crime's HW is our gap plus both offsets, within
  `HW_TOLERANCE` (`REAL_LANES` on US101's real -41 degree lanes, where the offsets add about four
  metres), and ``inf`` where that sum is negative.
- TTC (``measure.time.ttc``): HW over the closing speed, each speed being the vehicle's speed times the
  cosine of the lane's *absolute* orientation, not of the vehicle's angle to the lane (so only on lanes
  along +x, and for vehicles heading along them, is it the speed along the lane). With accelerations
  from central differences of the recorded speeds (``numpy.gradient``) it keeps the constant-velocity
  model only while ``|a_lead| - a_ego`` is within 0.1 m/s^2 and otherwise solves constant
  acceleration; it drops the sign of the lead's acceleration (a braking lead counts as accelerating),
  and where that difference is a rounding error below zero it returns astronomically large finite
  values (1e8 s and up) instead of ``inf``. Rounded to 0.01 s. Asserted on lanes along +x with both
  vehicles heading along them within `STRAIGHT`: where ``|a_lead| - a_ego`` is within `CV_ACCELERATION`
  (below crime's switch) crime's equals ours within ``TTC_ROUNDING + HW_TOLERANCE / closing speed``
  plus the share of what is left of the two projections' difference; where ours is ``inf`` and that
  acceleration difference is not negative, crime's is ``inf`` (or beyond `NEVER`).
- THW (``measure.time.thw``): the time the ego's *recorded future* takes until its front passes the
  lead's rear as it is now, in whole time steps (the first step beyond), along the curvilinear frame
  with proper half-length shifts; ``inf`` when the recording ends first or the fronts already overlap.
  Ours divides the gap by the current speed along the lane. Asserted on every road geometry (lanes
  along +x, a 90 degree curve, US101): crime's step is the first by which the ego's recorded advance
  along its lane covers our gap (within `PATH_TOLERANCE`); crime's lies between our gap over the
  highest and over the lowest ego speed of that stretch, plus one step; crime's minus ours lies within
  that spread of the two (plus one step), so at constant speed crime's is ours plus 0 to one step; and
  crime's is ``inf`` exactly where the rest of the recording does not cover our gap or our gap is
  negative.
- PET and crime's other measures (reachable sets, required decelerations, potentials, indices) have no
  counterpart in what the project reports, so nothing is compared for them; nor is the RSS distance of
  the properties a crime measure.

Every check returns how many ticks it compared, and each test asserts at least a stated number.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from behaviors.graphs import automated_driving, situation
from scenario_library.commonroad import read, write
from scenario_library.commonroad.model import Obstacle, Rectangle, Scenario, State
from scenario_library.library.catalogue import load
from scenario_library.network import RoadNetwork
from scenario_library.vehicle import BMW_320I, state_from_center
from simulation.closed_loop import RunResult, simulate
from simulation.controller import Control
from simulation.metrics import StepMetrics, measure
from simulation.simulator import SimulationConfig, Simulator
from tests import worlds
from tests.data import commonroad_file

crime = pytest.importorskip(
    "commonroad_crime",
    reason="commonroad-crime (the test-only metrics oracle) is not installed; the `test` extra brings it on "
    "CPython 3.11 Linux x86_64 only, where its native dependencies have wheels",
)
from commonroad.common.file_reader import CommonRoadFileReader  # noqa: E402  (commonroad-io, crime's pin)
from commonroad_crime.data_structure.configuration import CriMeConfiguration  # noqa: E402
from commonroad_crime.measure.distance.hw import HW  # noqa: E402
from commonroad_crime.measure.time.thw import THW  # noqa: E402
from commonroad_crime.measure.time.ttc import TTC  # noqa: E402

CV_ACCELERATION = 0.08
"""``|a_lead| - a_ego`` (m/s^2) up to which crime's TTC is surely constant-velocity (its switch: 0.1)."""
HW_TOLERANCE = 0.02
"""Gap agreement (m): crime rounds to 0.01 m; its resampled frame and the lanes' own vertices add the rest."""
TTC_ROUNDING = 0.01
"""TTC and THW agreement (s) besides the share of the gap's tolerance: crime rounds both to 0.01 s."""
PATH_TOLERANCE = 0.05
"""Path length (m) by which the ego's travelled distance may differ from its advance along crime's frame."""
STRAIGHT = math.radians(1.0)
"""Two lane headings this close count as one straight lane; a heading this close to 0 as along +x."""
REAL_LANES = 0.1
"""Gap agreement (m) on a real road off +x, whose lane vertices wiggle under crime's resampled frame."""
CLOSED_LOOP_STRIDE = 4
"""Closed-loop runs compare every fourth tick (0.4 s): hundreds of ticks, crime's TTC is slow."""
NEVER = 1e6
"""A crime TTC (s) beyond this is its constant-acceleration formula on a rounding error: no collision."""


@pytest.fixture(autouse=True)
def _quiet_crime() -> Iterator[None]:
    """crime logs every measure at INFO and every projection failure at WARNING."""
    logging.disable(logging.WARNING)
    yield
    logging.disable(logging.NOTSET)


# --- both sides of one scenario -----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Tick:
    """One step as our metrics saw it: the step, the metrics, the ego's centre and speed."""

    step: int
    metrics: StepMetrics
    x: float
    y: float
    speed: float


@dataclass(frozen=True, slots=True)
class Track:
    """A vehicle as the CommonRoad file crime reads records it: length and (x, y, heading, speed) by step."""

    length: float
    states: dict[int, tuple[float, float, float, float]]

    def at(self, step: int) -> tuple[float, float, float, float]:
        """The recorded state at ``step`` (a static obstacle's one state at every step)."""
        return self.states[step] if len(self.states) > 1 else next(iter(self.states.values()))

    def acceleration(self, step: int, dt: float) -> float:
        """The acceleration crime derives: ``numpy.gradient`` of the recorded speeds (0 if static)."""
        steps = sorted(self.states)
        if len(steps) < 2:
            return 0.0
        grad = np.gradient(np.array([self.states[s][3] for s in steps]), np.array(steps) * dt)
        return float(grad[steps.index(step)])


@dataclass(frozen=True, slots=True)
class Shared:
    """A scenario both sides measure: our ticks, crime's three measures, the recorded tracks."""

    name: str
    ticks: tuple[Tick, ...]
    ego_id: int
    dt: float
    ttc: Any
    thw: Any
    hw: Any
    tracks: dict[int, Track]
    lane_heading: Callable[[float, float, float], float]
    stride: int = 1
    """Compare every ``stride``-th tick only: crime's TTC takes a good fraction of a second per call."""

    def heading(self, vehicle: int, step: int) -> float:
        """The heading of the lane under a vehicle's centre at ``step``."""
        x, y, h, _ = self.tracks[vehicle].at(step)
        return self.lane_heading(x, y, h)

    def misalignment(self, vehicle: int, step: int) -> float:
        """How far a vehicle's recorded heading is off its lane's (rad)."""
        return _angle(self.tracks[vehicle].at(step)[2], self.heading(vehicle, step))

    def with_lead(self) -> Iterator[tuple[Tick, int]]:
        """Every `stride`-th tick that has a lead, with its id."""
        for tick in self.ticks[:: self.stride]:
            if tick.metrics.lead_id is not None:
                yield tick, tick.metrics.lead_id


def _tracks(scenario: Any) -> dict[int, Track]:
    """Every obstacle of a commonroad-io scenario as a `Track`."""
    tracks = {}
    for obstacle in scenario.obstacles:
        states = [obstacle.initial_state]
        prediction = getattr(obstacle, "prediction", None)
        if prediction is not None:
            states += list(prediction.trajectory.state_list)
        tracks[obstacle.obstacle_id] = Track(
            float(obstacle.obstacle_shape.length),
            {
                s.time_step: (
                    float(s.position[0]),
                    float(s.position[1]),
                    float(s.orientation),
                    float(getattr(s, "velocity", 0.0)),
                )
                for s in states
            },
        )
    return tracks


def _shared(
    name: str, path: Path, ego_id: int, ticks: list[Tick], dt: float, network: RoadNetwork, stride: int = 1
) -> Shared:
    """crime's side of a scenario file, joined to our ticks."""
    scenario, _ = CommonRoadFileReader(str(path)).open(lanelet_assignment=True)
    config = CriMeConfiguration()
    config.update(ego_id=ego_id, sce=scenario)

    def lane_heading(x: float, y: float, heading: float) -> float:
        return float(network.locate(x, y, heading).heading)

    return Shared(
        name,
        tuple(ticks),
        ego_id,
        dt,
        TTC(config),
        THW(config),
        HW(config),
        _tracks(scenario),
        lane_heading,
        stride,
    )


def replayed_ego(name: str, ego_id: int) -> Shared:
    """A real file's recorded vehicle ``ego_id`` as the ego, following its recording exactly.

    The simulator replays every other recording; each step the ego is put where its own recording
    says before the world is observed, so our metrics come from the closed loop's own code path
    (`Simulator.observe`, `measure`) on exactly the poses crime reads from the unchanged file.
    """
    path = commonroad_file(name)
    scenario = read(path)
    recorded = scenario.obstacles[ego_id]
    assert isinstance(recorded.shape, Rectangle)
    vehicle = dataclasses.replace(BMW_320I, length=recorded.shape.length, width=recorded.shape.width)
    others = {oid: o for oid, o in scenario.obstacles.items() if oid != ego_id}
    alone = dataclasses.replace(scenario, obstacles=others, planning_problems={})
    states = [recorded.initial_state, *recorded.trajectory]

    def pose(state: State | None) -> Any:
        assert state is not None and state.point is not None
        assert isinstance(state.orientation, float) and isinstance(state.velocity, float)
        x, y = (float(v) for v in state.point)
        return state_from_center(x, y, state.orientation, state.velocity, vehicle)

    sim = Simulator(alone, ego=pose(states[0]), config=SimulationConfig(vehicle=vehicle, traffic="replay"))
    ticks = []
    for state in states:
        assert state is not None and state.time_step == sim.steps
        sim.ego = pose(state)
        seen = sim.observe()
        metrics = measure(sim.network, seen.ego, seen.collision, seen.lead)
        ticks.append(Tick(sim.steps, metrics, seen.ego.x, seen.ego.y, seen.ego.velocity))
        sim.apply(Control(0.0, 0.0))
    return _shared(name, path, ego_id, ticks, sim.dt, sim.network)


def _free_id(scenario: Scenario) -> int:
    used = [*scenario.lanelets, *scenario.traffic_signs, *scenario.traffic_lights, *scenario.obstacles]
    used += list(scenario.planning_problems)
    for intersection in scenario.intersections.values():
        used += [intersection.intersection_id, *(i.incoming_id for i in intersection.incomings)]
    return max(used, default=0) + 1


def run_as_commonroad(
    scenario: Scenario, run: RunResult, ego_id: int, keep: set[int] | None = None
) -> Scenario:
    """A closed-loop run as a CommonRoad scenario: the lanelets, the ego and the road users as observed.

    Each object (of ``keep`` only, if given) becomes an obstacle with the observed box centre, heading
    and speed at every tick it was seen (static ones keep their one state); the ego a dynamic car of
    its own size. The planning problems go: the ego is an obstacle now.
    """
    tracks: dict[int, list[State]] = {}
    kinds: dict[int, tuple[str, Rectangle, bool]] = {}
    for record, objects in zip(run.ticks, run.objects, strict=True):
        for i, object_id in enumerate(objects.ids.tolist()):
            if keep is not None and object_id not in keep:
                continue
            position = np.array([float(objects.x[i]), float(objects.y[i])])
            state = State(
                record.step,
                position=position,
                orientation=float(objects.heading[i]),
                velocity=float(objects.velocity[i]),
            )
            tracks.setdefault(object_id, []).append(state)
            shape = Rectangle(float(objects.length[i]), float(objects.width[i]))
            kinds.setdefault(object_id, (objects.obstacle_types[i], shape, objects.kinds[i] == "static"))
    obstacles = {}
    for object_id, states in tracks.items():
        obstacle_type, shape, static = kinds[object_id]
        if static:
            obstacles[object_id] = Obstacle(object_id, "static", obstacle_type, shape, states[0])
        else:
            obstacles[object_id] = Obstacle(
                object_id, "dynamic", obstacle_type, shape, states[0], trajectory=tuple(states[1:])
            )
    ego = [
        State(
            t.step, position=np.array([t.ego.x, t.ego.y]), orientation=t.ego.heading, velocity=t.ego.velocity
        )
        for t in run.ticks
    ]
    size = Rectangle(run.ticks[0].ego.length, run.ticks[0].ego.width)
    obstacles[ego_id] = Obstacle(ego_id, "dynamic", "car", size, ego[0], trajectory=tuple(ego[1:]))
    return dataclasses.replace(scenario, obstacles=obstacles, planning_problems={})


def closed_loop(name: str, scenario: Scenario, duration: float, tmp_path: Path) -> Shared:
    """The full graph in closed loop on ``scenario``; crime reads the run written as CommonRoad.

    Only the objects that were the lead at some tick are written: the three measures are pairwise,
    and crime copies the whole scenario per measure and projects every state when reading.
    """
    run = simulate(scenario, automated_driving(), situation, duration=duration)
    assert run.outcome in ("duration", "goal"), run.summary()
    ego_id = _free_id(scenario)
    path = tmp_path / f"{name}.xml"
    leads = {t.metrics.lead_id for t in run.ticks if t.metrics.lead_id is not None}
    write(run_as_commonroad(scenario, run, ego_id, leads), path)
    ticks = [Tick(t.step, t.metrics, t.ego.x, t.ego.y, t.ego.velocity) for t in run.ticks]
    return _shared(name, path, ego_id, ticks, run.dt, worlds.network_of(scenario), stride=CLOSED_LOOP_STRIDE)


# --- the comparisons ------------------------------------------------------------------------------


def _angle(a: float, b: float = 0.0) -> float:
    return abs(math.remainder(a - b, 2 * math.pi))


def _offset(length: float, heading: float) -> float:
    """How much farther crime's HW reaches than ours for one vehicle on a lane of ``heading``."""
    return 0.5 * length * (1 - math.cos(heading) - math.sin(heading))


def check_gap(shared: Shared, tolerance: float = HW_TOLERANCE) -> int:
    """crime's HW is our gap plus its half-length offsets on straight lanes; ticks compared."""
    compared = 0
    for tick, lead in shared.with_lead():
        h_ego, h_lead = shared.heading(shared.ego_id, tick.step), shared.heading(lead, tick.step)
        if _angle(h_ego, h_lead) > STRAIGHT:
            continue
        expected = tick.metrics.lead_distance + _offset(shared.tracks[shared.ego_id].length, h_ego)
        expected += _offset(shared.tracks[lead].length, h_lead)
        theirs = shared.hw.compute(lead, tick.step, verbose=False)
        where = (shared.name, tick.step, lead, tick.metrics.lead_distance, expected)
        if expected < -tolerance:
            assert theirs == math.inf, where
        elif expected > tolerance:
            assert theirs == pytest.approx(expected, abs=tolerance), where
        else:
            continue
        compared += 1
    return compared


def _projection_error(shared: Shared, vehicles: tuple[int, int], step: int) -> float:
    """The most by which crime's speed along the lane (speed times the cosine of the lane's heading) and
    ours (speed times the cosine of the vehicle's angle to the lane) differ, summed over both (m/s)."""
    error = 0.0
    for vehicle in vehicles:
        speed = abs(shared.tracks[vehicle].at(step)[3])
        heading = shared.heading(vehicle, step)
        error += speed * abs(math.cos(heading) - math.cos(shared.misalignment(vehicle, step)))
    return error


def check_ttc(shared: Shared) -> tuple[int, int]:
    """Our TTC is crime's on lanes along +x where crime's is constant-velocity too; (finite, inf) compared.

    Only ticks where both vehicles head along their lanes within `STRAIGHT` compare; what is left of
    the two projections' difference widens the tolerance by its share (`_projection_error`).
    """
    finite = infinite = 0
    for tick, lead in shared.with_lead():
        pair = (shared.ego_id, lead)
        if any(_angle(shared.heading(v, tick.step)) > STRAIGHT for v in pair):
            continue
        if any(shared.misalignment(v, tick.step) > STRAIGHT for v in pair):
            continue
        a_ego = shared.tracks[shared.ego_id].acceleration(tick.step, shared.dt)
        relative = abs(shared.tracks[lead].acceleration(tick.step, shared.dt)) - a_ego
        ours = tick.metrics.ttc
        where = (shared.name, tick.step, lead, ours, relative)
        if math.isfinite(ours) and ours > 0 and abs(relative) <= CV_ACCELERATION:
            closing = tick.metrics.lead_distance / ours
            theirs = shared.ttc.compute(lead, tick.step, verbose=False)
            slack = ours * _projection_error(shared, pair, tick.step) / closing
            assert theirs == pytest.approx(ours, abs=TTC_ROUNDING + HW_TOLERANCE / closing + slack), where
            finite += 1
        elif math.isinf(ours) and relative >= 0:
            assert shared.ttc.compute(lead, tick.step, verbose=False) > NEVER, where
            infinite += 1
    return finite, infinite


def check_headway(shared: Shared) -> tuple[int, int]:
    """crime's THW against our gap and headway on any road; (finite, infinite) ticks compared.

    The ego's advance is its recorded path projected on its lane's heading step by step, its speed
    along the lane its speed times the cosine of its angle to the lane.
    """
    finite = infinite = 0
    ticks = sorted(shared.ticks, key=lambda t: t.step)
    ego = shared.ego_id
    headings = [shared.heading(ego, t.step) for t in ticks]
    steps = [
        (b.x - a.x) * math.cos(h) + (b.y - a.y) * math.sin(h)
        for a, b, h in zip(ticks, ticks[1:], headings, strict=False)
    ]
    advance = np.concatenate([[0.0], np.cumsum(steps)])
    along = [t.speed * math.cos(shared.misalignment(ego, t.step)) for t in ticks]
    index = {t.step: k for k, t in enumerate(ticks)}
    for tick, lead in shared.with_lead():
        k = index[tick.step]
        gap = tick.metrics.lead_distance
        theirs = shared.thw.compute(lead, tick.step, verbose=False)
        where = (shared.name, tick.step, lead, gap, tick.metrics.headway, theirs)
        if gap < -PATH_TOLERANCE:
            assert theirs == math.inf, where  # the fronts overlap already
            infinite += 1
            continue
        if gap < PATH_TOLERANCE:
            continue
        if math.isinf(theirs):
            assert advance[-1] - advance[k] <= gap + PATH_TOLERANCE, where
            infinite += 1
            continue
        n = round(theirs / shared.dt)
        assert advance[k + n] - advance[k] >= gap - PATH_TOLERANCE, where
        assert advance[k + n - 1] - advance[k] <= gap + PATH_TOLERANCE, where
        speeds = along[k : k + n + 1]
        low = gap / max(speeds) - TTC_ROUNDING
        high = gap / max(min(speeds), 1e-9) + shared.dt + TTC_ROUNDING
        assert low <= theirs <= high, (*where, low, high)
        # ours is the gap over a speed of that stretch too: at constant speed crime's is ours plus 0..dt
        spread = gap / max(min(speeds), 1e-9) - gap / max(speeds)
        late = theirs - tick.metrics.headway
        assert -spread - TTC_ROUNDING <= late <= spread + shared.dt + TTC_ROUNDING, where
        finite += 1
    return finite, infinite


# --- shared scenarios -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "ego_id", "least"),
    [("OSC_CutIn-1_2_T-1.xml", 3, (60, 20, 60)), ("ZAM-Ramp-1_1-T-1.xml", 14, (20, 4, 20))],
    ids=["OSC_CutIn-ego3", "ZAM-Ramp-ego14"],
)
def test_real_file_along_x(name: str, ego_id: int, least: tuple[int, int, int]) -> None:
    """Real lanes along +x, a recorded ego: the gap, TTC and THW as crime has them.

    ``OSC_CutIn`` is crime's own example (its ego 3, a car cutting in from the left and braking hard,
    so crime's TTC is its constant-acceleration one throughout and only the infinite cases compare);
    on ``ZAM-Ramp`` the ego follows a faster car along the main road.
    """
    shared = replayed_ego(name, ego_id)
    compared = (check_gap(shared), sum(check_ttc(shared)), sum(check_headway(shared)))
    assert all(n >= k for n, k in zip(compared, least, strict=True)), (name, compared, least)


@pytest.mark.parametrize("ego_id", [376, 395, 399, 400, 402, 405])
def test_real_road_off_x(ego_id: int) -> None:
    """US101's lanes run at -41 degrees: crime's HW is ours plus its offset, about four metres; THW agrees.

    No TTC is compared: crime projects the speeds by the cosine of -41 degrees.
    """
    shared = replayed_ego("USA_US101-3_3_T-1.xml", ego_id)
    offsets = [
        _offset(shared.tracks[ego_id].length, shared.heading(ego_id, t.step)) for t, _ in shared.with_lead()
    ]
    assert offsets and min(offsets) > 1.5  # the difference is there, and large
    assert check_gap(shared, REAL_LANES) >= 20
    assert sum(check_headway(shared)) >= 30


def _straight_road(*rows: worlds.ObstacleRow, speed: float = 20.0) -> Scenario:
    """One lane of 1 km along +x limited to the ego's speed, so that it cruises until something is near."""
    return worlds.scenario(worlds.road(1, 1000.0, speed=speed), rows, ego=(20.0, 1.75, speed))


def _braking_leader(x: float, v0: float, v1: float, deceleration: float, steps: int) -> Obstacle:
    """A recorded car that drives at ``v0``, brakes at ``deceleration`` from step 20 down to ``v1``."""
    states, position, speed = [], x, v0
    for step in range(steps + 1):
        states.append(State(step, position=np.array([position, 1.75]), orientation=0.0, velocity=speed))
        braking = deceleration if step >= 20 and speed > v1 else 0.0
        new_speed = max(v1, speed - braking * 0.1)
        position += 0.05 * (speed + new_speed)
        speed = new_speed
    return Obstacle(7, "dynamic", "car", Rectangle(4.5, 1.8), states[0], trajectory=tuple(states[1:]))


CLOSED_LOOP: dict[str, tuple[Callable[[], Scenario], float, tuple[int, int, int]]] = {
    # name: (scenario, duration in s, least ticks compared for the gap, TTC and THW)
    # cruising up to a car at 12 m/s 230 m ahead, then following it: TTC at constant velocity for long
    "slower_leader": (
        lambda: _straight_road((7, "dynamic", "car", 250.0, 1.75, 0.0, 12.0)),
        25.0,
        (50, 25, 50),
    ),
    # a standing car ahead: crime's THW is inf throughout (the ego stops short of it), TTC until braking
    "stopped_car": (
        lambda: _straight_road((7, "static", "car", 250.0, 1.75, 0.0, 0.0), speed=15.0),
        25.0,
        (50, 5, 50),
    ),
    # a recorded car braking at 0.5 m/s^2 from 15 to 5 m/s, the ego following: crime counts the braking
    # lead as accelerating, so its TTC is constant-acceleration and hardly any TTC compares
    "braking_leader": (
        lambda: worlds.scenario(
            worlds.road(1, 600.0, speed=30.0),
            [_braking_leader(60.0, 15.0, 5.0, 0.5, 200)],
            ego=(20.0, 1.75, 15.0),
        ),
        20.0,
        (40, 0, 40),
    ),
    # built-in scenarios: a close cut-in that then brakes, and dense IDM/MOBIL traffic on three lanes
    "cut_in": (lambda: load("cut_in"), 12.0, (10, 2, 10)),
    "highway_dense": (lambda: load("highway_dense"), 15.0, (30, 4, 30)),
}


@pytest.mark.parametrize("name", sorted(CLOSED_LOOP))
def test_closed_loop_along_x(name: str, tmp_path: Path) -> None:
    """Our simulator in closed loop on straight lanes along +x, written as CommonRoad: all three agree."""
    make, duration, least = CLOSED_LOOP[name]
    shared = closed_loop(name, make(), duration, tmp_path)
    compared = (check_gap(shared), sum(check_ttc(shared)), sum(check_headway(shared)))
    assert all(n >= k for n, k in zip(compared, least, strict=True)), (name, compared, least)


def test_closed_loop_curve(tmp_path: Path) -> None:
    """Following a slower car into a 90 degree left curve of 120 m radius: THW agrees there too."""
    road = worlds.road(1, 100.0, speed=30.0, turn=(120.0, 90.0))
    scenario = worlds.scenario(road, [(7, "dynamic", "car", 60.0, 0.0, 0.0, 10.0)], ego=(10.0, 0.0, 15.0))
    shared = closed_loop("curve", scenario, 20.0, tmp_path)
    on_curve = [
        t for t, _ in shared.with_lead() if _angle(shared.heading(shared.ego_id, t.step)) > math.radians(10)
    ]
    assert len(on_curve) >= 10
    assert sum(check_headway(shared)) >= 30
