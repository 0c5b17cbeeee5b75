"""The kinematic traffic simulator: ego, IDM/MOBIL agents, replayed obstacles, walkers, statics.

Fixed time step (the scenario's own by default), deterministic given the seed. Every other road
user lives in numpy arrays; one step is: locate the non-agent road users on the lanes, step all
agents together, move the ego under the controller's inputs, advance replay and walkers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from scenario_library.boxes import box_circle_overlap, box_overlap
from scenario_library.commands import DrivingCommand
from scenario_library.commonroad.model import Interval, Lanelet, Obstacle, PlanningProblem, Scenario, State
from scenario_library.lane_frame import LaneFrame, LanePoints
from scenario_library.network import LanePosition, RoadNetwork
from scenario_library.vehicle import (
    BMW_320I,
    VehicleParameters,
    VehicleState,
    state_from_center,
    step,
)
from scenario_library.world import EgoState, Lead, Objects, TurnSignal
from simulation.agents import Occupants, Traffic
from simulation.controller import Control, TrackingController
from simulation.errors import SimulationError
from simulation.idm import IDMParameters, MOBILParameters
from simulation.pedestrians import Pedestrians
from simulation.plausibility import check_world
from simulation.replay import Replay, footprint

__all__ = [
    "DEFAULT_DT",
    "VEHICLE_TYPES",
    "WALKER_TYPES",
    "Observation",
    "SimulationConfig",
    "Simulator",
    "TrafficMode",
    "speed_limits",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Obstacle types driven as IDM/MOBIL agents when they have no recorded trajectory.
VEHICLE_TYPES: frozenset[str] = frozenset(
    {"car", "truck", "bus", "motorcycle", "taxi", "priorityVehicle", "train", "unknown"}
)
#: Obstacle types that walk at constant velocity when they have no recorded trajectory.
WALKER_TYPES: frozenset[str] = frozenset({"pedestrian", "bicycle"})

DEFAULT_DT = 0.1

TrafficMode = Literal["auto", "replay", "agents"]


@dataclass(frozen=True, slots=True)
class SimulationConfig:
    """Simulator settings; ``dt=None`` takes the scenario's time step.

    ``desired_speed_spread`` scatters the agents' desired velocities above their initial ones
    (uniform, seeded); ``walker_delay`` is the longest seeded wait before a walker starts.
    ``traffic`` decides who drives the vehicles: ``auto`` replays recorded trajectories of at least
    ``min_replay_states`` states and drives the others by IDM/MOBIL (a built-in scenario's one-step
    trajectories only satisfy the format), ``replay`` replays every recording, ``agents`` drives
    every vehicle by IDM/MOBIL (reactive traffic from a recorded scenario). Pedestrians and
    cyclists replay under the same rule and otherwise walk at constant velocity.
    """

    dt: float | None = None
    seed: int = 0
    vehicle: VehicleParameters = BMW_320I
    idm: IDMParameters = field(default_factory=IDMParameters)
    mobil: MOBILParameters = field(default_factory=MOBILParameters)
    desired_speed_spread: float = 0.1
    walker_delay: float = 0.0
    traffic: TrafficMode = "auto"
    min_replay_states: int = 2


def _number(value: float | Interval | None, default: float = 0.0) -> float:
    if value is None:
        return default
    if isinstance(value, Interval):
        return value.midpoint
    return float(value)


def _position(state: State) -> tuple[float, float]:
    point = state.point
    if point is not None:
        return float(point[0]), float(point[1])
    position = state.position
    center = getattr(position, "center", None)
    if center is not None:
        return float(center[0]), float(center[1])
    raise SimulationError(f"state at time step {state.time_step} has no usable position")


@dataclass(frozen=True, slots=True, eq=False)
class Observation:
    """What is observed at one step: ego, objects, their lane locations, collisions, lead.

    ``located`` holds point 0 for the ego and point ``i`` for ``objects[agent_count + i - 1]``;
    agents are on the lanes by construction (``agent_lane``, ``agent_station``, ``agent_offset``)
    and need no locating.
    """

    step: int
    ego: EgoState
    objects: Objects
    agent_count: int
    located: LanePoints
    collision: tuple[int, ...]
    lead: Lead | None
    lane_position: LanePosition | None
    ego_lane: tuple[int, float] | None
    agent_lane: IntArray
    agent_station: FloatArray
    agent_offset: FloatArray

    def object_lanes(self) -> LanePoints:
        """Every object on the lanes, point ``i`` being ``objects[i]`` (agents included)."""
        n = self.agent_count
        if not any(self.located.point.tolist()):
            # Only the ego is located (the usual case on a highway): the agents are all there is.
            return LanePoints(
                np.arange(n, dtype=np.int64),
                self.agent_lane,
                self.agent_station,
                self.agent_offset,
                self.objects.heading[:n],
            )
        others = np.nonzero(self.located.point > 0)[0]
        agents = np.arange(n, dtype=np.int64)
        located = self.located
        return LanePoints(
            np.concatenate([agents, n + located.point[others] - 1]),
            np.concatenate([self.agent_lane, located.lane[others]]),
            np.concatenate([self.agent_station, located.station[others]]),
            np.concatenate([self.agent_offset, located.offset[others]]),
            np.concatenate([self.objects.heading[:n], located.heading[others]]),
        )


class Simulator:
    """One simulated scenario; call `execute` (or `apply`) once per step."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        problem: PlanningProblem | None = None,
        ego: VehicleState | None = None,
        config: SimulationConfig = SimulationConfig(),
        network: RoadNetwork | None = None,
        controller: TrackingController | None = None,
    ) -> None:
        self.scenario = scenario
        self.config = config
        self.vehicle = config.vehicle
        self.dt = float(config.dt if config.dt is not None else scenario.time_step or DEFAULT_DT)
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise SimulationError(f"time step must be positive, got {self.dt}")
        if problem is None and scenario.planning_problems:
            problem = next(iter(scenario.planning_problems.values()))
        self.problem = problem
        check_world(scenario, problem, self.dt)
        self.network = network if network is not None else RoadNetwork.from_scenario(scenario)
        self.frame = LaneFrame(_drivable(scenario, self.network), speed_limits(self.network))
        self.controller = controller or TrackingController(self.vehicle)
        self.rng = np.random.default_rng(config.seed)
        if ego is None:
            if problem is None:
                raise SimulationError("the scenario has no planning problem to place the ego")
            initial = problem.initial_state
            x, y = _position(initial)
            ego = state_from_center(
                x, y, _number(initial.orientation), _number(initial.velocity), self.vehicle
            )
        self.ego = ego
        self.time = 0.0
        self.steps = 0
        self.last_control = Control(0.0, 0.0)
        self.turn_signal = TurnSignal()
        self._observation: Observation | None = None
        self._types_cache: tuple[IntArray, tuple[str, ...], tuple[str, ...]] | None = None
        self._fixed_cache: tuple[_FixedKey, _FixedColumns] | None = None
        self._split_obstacles()
        # Replayed, static and walking road users (fixed in number): objects beyond the agents.
        self._non_agents = bool(len(self.replay) or len(self.statics) or len(self.walkers))
        self._circle_radius = {
            int(i): float(r) for i, r in zip(self.replay.ids, self.replay.radius, strict=True) if r > 0
        }
        self.warnings: tuple[str, ...] = self._start_warnings()

    def _start_warnings(self) -> tuple[str, ...]:
        """What a run should be told about its start: an ego off every drivable lane, recorded
        velocities that the recorded positions contradict."""
        found = [
            f"obstacle {obstacle_id}: the recorded velocity of {wrong} of its {total} states contradicts "
            "its positions; the speed they show is used"
            for obstacle_id, wrong, total in self.replay.contradicted
        ]
        x, y = self.ego.center(self.vehicle)
        if not len(self.frame.locate_floats([x], [y], [0.0]).point):
            found.append(
                f"the ego starts off the road at ({x:.1f}, {y:.1f}): no drivable lanelet contains it"
            )
        return tuple(found)

    # --- set-up -----------------------------------------------------------------------------

    def _split_obstacles(self) -> None:
        agents: list[Obstacle] = []
        walkers: list[Obstacle] = []
        recorded: list[Obstacle] = []
        statics: list[Obstacle] = []
        for obstacle in self.scenario.obstacles.values():
            if obstacle.kind == "static" and obstacle.initial_state is not None:
                statics.append(obstacle)
            elif obstacle.kind != "dynamic" or obstacle.initial_state is None:
                continue
            elif obstacle.obstacle_type in WALKER_TYPES:
                (recorded if self._replayed(obstacle, walker=True) else walkers).append(obstacle)
            elif self._replayed(obstacle):
                recorded.append(obstacle)
            else:
                agents.append(obstacle)
        self.traffic = self._agents(agents, statics)
        self.replay = Replay(recorded, self.scenario.time_step or self.dt)
        self.walkers = self._walkers(walkers)
        sx, sy, sh, sl, sw, sids, stypes = [], [], [], [], [], [], []
        for obstacle in statics:
            assert obstacle.initial_state is not None
            x, y = _position(obstacle.initial_state)
            h = _number(obstacle.initial_state.orientation)
            f = footprint(obstacle.shape)
            sx.append(x + f.offset_x * math.cos(h) - f.offset_y * math.sin(h))
            sy.append(y + f.offset_x * math.sin(h) + f.offset_y * math.cos(h))
            sh.append(h)
            sl.append(f.length)
            sw.append(f.width)
            sids.append(obstacle.obstacle_id)
            stypes.append(obstacle.obstacle_type)
        self.statics = Objects(
            np.array(sids, dtype=np.int64),
            ("static",) * len(sids),
            tuple(stypes),
            np.array(sx, dtype=float),
            np.array(sy, dtype=float),
            np.array(sh, dtype=float),
            np.zeros(len(sids)),
            np.array(sl, dtype=float),
            np.array(sw, dtype=float),
        )
        self._agent_types = {o.obstacle_id: o.obstacle_type for o in agents}

    def _replayed(self, obstacle: Obstacle, walker: bool = False) -> bool:
        """Whether a dynamic obstacle follows its recording (see `SimulationConfig.traffic`)."""
        mode = self.config.traffic
        if mode == "replay":
            return bool(obstacle.trajectory)
        if mode == "agents" and not walker:
            return False
        return len(obstacle.trajectory) >= self.config.min_replay_states

    def _agents(self, obstacles: list[Obstacle], statics: list[Obstacle]) -> Traffic:
        """Place vehicles on their lanes; those off every lane become static obstacles."""
        rows = []
        for obstacle in obstacles:
            assert obstacle.initial_state is not None
            x, y = _position(obstacle.initial_state)
            h = _number(obstacle.initial_state.orientation)
            located = self.frame.locate([x], [y])
            aligned = np.cos(located.heading - h) > 0.0
            if not aligned.any():
                statics.append(obstacle)
                continue
            k = int(np.argmin(np.where(aligned, np.abs(located.offset), np.inf)))
            f = footprint(obstacle.shape)
            v = max(_number(obstacle.initial_state.velocity), 0.0)
            rows.append(
                (
                    obstacle.obstacle_id,
                    located.lane[k],
                    located.station[k],
                    located.offset[k],
                    v,
                    f.length,
                    f.width,
                )
            )
        spread = self.rng.uniform(0.0, self.config.desired_speed_spread, len(rows))
        table = np.array(rows, dtype=float).reshape(len(rows), 7)
        velocity = table[:, 4]
        return Traffic(
            self.frame,
            table[:, 0].astype(np.int64),
            table[:, 1].astype(np.int64),
            table[:, 2],
            table[:, 3],
            velocity,
            np.maximum(velocity * (1.0 + spread), 1.0),
            table[:, 5],
            table[:, 6],
            idm=self.config.idm,
            mobil=self.config.mobil,
        )

    def _walkers(self, obstacles: list[Obstacle]) -> Pedestrians:
        xs, ys, hs, vs, ls, ws = [], [], [], [], [], []
        for obstacle in obstacles:
            assert obstacle.initial_state is not None
            x, y = _position(obstacle.initial_state)
            f = footprint(obstacle.shape)
            xs.append(x)
            ys.append(y)
            hs.append(_number(obstacle.initial_state.orientation))
            vs.append(_number(obstacle.initial_state.velocity))
            ls.append(f.length)
            ws.append(f.width)
        delay = self.rng.uniform(0.0, self.config.walker_delay, len(obstacles))
        return Pedestrians(
            np.array([o.obstacle_id for o in obstacles], dtype=np.int64),
            tuple(o.obstacle_type for o in obstacles),
            np.array(xs, dtype=float),
            np.array(ys, dtype=float),
            np.array(hs, dtype=float),
            np.array(vs, dtype=float),
            np.array(ls, dtype=float),
            np.array(ws, dtype=float),
            delay,
        )

    # --- state ------------------------------------------------------------------------------

    def ego_state(self) -> EgoState:
        """The ego's motion state (box centre) for the environment model."""
        x, y = self.ego.center(self.vehicle)
        return EgoState(
            x,
            y,
            self.ego.heading,
            self.ego.velocity,
            self.ego.acceleration,
            self.ego.steering,
            self.vehicle.length,
            self.vehicle.width,
        )

    def objects(self) -> Objects:
        """Every other road user now (box centres): agents, replayed, static, walkers, in that order."""
        traffic = self.traffic
        ax, ay, ah = traffic.poses()
        kinds, types = self._traffic_kinds_and_types()
        if not self._non_agents:
            return Objects(
                traffic.ids, kinds, types, ax, ay, ah, traffic.velocity, traffic.length, traffic.width
            )
        xs, ys, headings, velocities = [ax], [ay], [ah], [traffic.velocity]
        replay = self.replay
        keep: IntArray | None = None
        if len(replay):
            rx, ry, rh, rv, present = replay.moving_boxes(self.time)
            if present.all():
                xs.append(rx)
                ys.append(ry)
                headings.append(rh)
                velocities.append(rv)
            else:
                keep = np.nonzero(present)[0]
                xs.append(rx[keep])
                ys.append(ry[keep])
                headings.append(rh[keep])
                velocities.append(rv[keep])
        statics = self.statics
        if len(statics):
            xs.append(statics.x)
            ys.append(statics.y)
            headings.append(statics.heading)
            velocities.append(statics.velocity)
        w = self.walkers
        if len(w):
            xs.append(w.x)
            ys.append(w.y)
            headings.append(w.heading)
            velocities.append(w.velocity(self.time))
        ids, all_kinds, all_types, length, width = self._fixed_columns(kinds, types, keep)
        return Objects(
            ids,
            all_kinds,
            all_types,
            np.concatenate(xs),
            np.concatenate(ys),
            np.concatenate(headings),
            np.concatenate(velocities),
            length,
            width,
        )

    def _fixed_columns(
        self, kinds: tuple[str, ...], types: tuple[str, ...], keep: IntArray | None
    ) -> tuple[IntArray, tuple[str, ...], tuple[str, ...], FloatArray, FloatArray]:
        """Ids, kinds, types, lengths and widths of `objects` beyond the agents included: they change
        only when the agents do (`Traffic` then replaces its arrays) or a replayed obstacle appears or
        leaves (``keep``, the present ones; ``None``: all), so they are joined once for many steps.
        They are read-only: every step's objects share them."""
        traffic = self.traffic
        key = (traffic.ids, traffic.length, traffic.width, None if keep is None else keep.tobytes())
        cached = self._fixed_cache
        if cached is not None and _same_key(cached[0], key):
            return cached[1]
        replay, statics, w = self.replay, self.statics, self.walkers
        chosen = np.arange(len(replay)) if keep is None else keep
        parts = [
            (traffic.ids, kinds, types, traffic.length, traffic.width),
            (
                replay.ids[chosen],
                ("replay",) * len(chosen),
                tuple(replay.obstacle_types[i] for i in chosen),
                replay.length[chosen],
                replay.width[chosen],
            ),
            (statics.ids, statics.kinds, statics.obstacle_types, statics.length, statics.width),
            (w.ids, ("pedestrian",) * len(w), w.obstacle_types, w.length, w.width),
        ]
        ids = np.concatenate([part[0] for part in parts])
        length = np.concatenate([part[3] for part in parts])
        width = np.concatenate([part[4] for part in parts])
        for array in (ids, length, width):
            array.flags.writeable = False
        columns = (
            ids,
            tuple(k for part in parts for k in part[1]),
            tuple(t for part in parts for t in part[2]),
            length,
            width,
        )
        self._fixed_cache = (key, columns)
        return columns

    def _plain_objects(self) -> Objects:
        """`objects` the plain way, every column joined anew each step: the reference of its fast
        path (`_fixed_columns`). Agreement test: ``tests/simulation/test_simulator.py``."""
        traffic = self.traffic
        ax, ay, ah = traffic.poses()
        parts = [
            Objects(
                traffic.ids,
                *self._traffic_kinds_and_types(),
                ax,
                ay,
                ah,
                traffic.velocity,
                traffic.length,
                traffic.width,
            )
        ]
        replay = self.replay
        if len(replay):
            rx, ry, rh, rv, present = replay.moving_boxes(self.time)
            keep = np.nonzero(present)[0]
            if len(keep):
                parts.append(
                    Objects(
                        replay.ids[keep],
                        ("replay",) * len(keep),
                        tuple(replay.obstacle_types[i] for i in keep),
                        rx[keep],
                        ry[keep],
                        rh[keep],
                        rv[keep],
                        replay.length[keep],
                        replay.width[keep],
                    )
                )
        if len(self.statics):
            parts.append(self.statics)
        w = self.walkers
        if len(w):
            parts.append(
                Objects(
                    w.ids,
                    ("pedestrian",) * len(w),
                    w.obstacle_types,
                    w.x,
                    w.y,
                    w.heading,
                    w.velocity(self.time),
                    w.length,
                    w.width,
                )
            )
        return parts[0] if len(parts) == 1 else Objects.concatenate(parts)

    def observe(self) -> Observation:
        """Everything observed at the current step, computed once per step."""
        cached = self._observation
        if cached is not None and cached.step == self.steps:
            return cached
        ego = self.ego_state()
        objects = self.objects()
        n_agents = len(self.traffic)
        x, y, reach = [ego.x], [ego.y], [0.5 * ego.width]
        if len(objects) > n_agents:
            x += objects.x[n_agents:].tolist()
            y += objects.y[n_agents:].tolist()
            reach += (0.5 * objects.width[n_agents:]).tolist()
        located = self.frame.locate_floats(x, y, reach)
        lane_position, lane, station, lane_heading = self._ego_on_lane(ego, located)
        observation = Observation(
            step=self.steps,
            ego=ego,
            objects=objects,
            agent_count=n_agents,
            located=located,
            collision=self.collisions(ego, objects),
            lead=self._lead(ego, objects, located, lane, station, lane_heading),
            lane_position=lane_position,
            ego_lane=(lane, station) if lane >= 0 else None,
            agent_lane=self.traffic.lane,
            agent_station=self.traffic.station,
            agent_offset=self.traffic.offset,
        )
        self._observation = observation
        return observation

    def _ego_on_lane(
        self, ego: EgoState, located: LanePoints
    ) -> tuple[LanePosition | None, int, float, float]:
        """The ego's lanelet position and its lane on the global axis (-1 off every lane)."""
        # Lanes within 60 degrees of the ego's heading (either way: it may be reversing).
        # Few entries (the ego's come first): plain floats are cheaper than numpy here.
        points = located.point.tolist()
        headings = located.heading.tolist()
        offsets = located.offset.tolist()
        mine = [
            i
            for i, (point, heading) in enumerate(zip(points, headings, strict=True))
            if point == 0 and abs(math.cos(heading - ego.heading)) > 0.5
        ]
        if not mine:
            try:
                return self.network.locate(ego.x, ego.y, ego.heading), -1, 0.0, 0.0
            except (KeyError, ValueError):
                return None, -1, 0.0, 0.0
        k = mine[0] if len(mine) == 1 else min(mine, key=lambda i: abs(offsets[i]))
        station = float(located.station[k])
        lane = int(located.lane[k])
        index, start = self.frame.lanelet_of(station)
        offset = offsets[k]
        half = self.frame.half_width_at(station, lane)
        position = LanePosition(
            lanelet_id=self.frame.lanelet_ids[index],
            s=station - start,
            d=offset,
            heading=headings[k],
            inside=abs(offset) <= half,
        )
        return position, lane, station, headings[k]

    def _traffic_kinds_and_types(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """Kinds and obstacle types of the agents, recomputed only when the agents change.

        `Traffic` replaces its arrays instead of writing into them, so the same ids array means
        the same agents; a new array with other ids (agents left, or were spawned) is looked up.
        """
        ids = self.traffic.ids
        cached = self._types_cache
        if cached is None or (cached[0] is not ids and not np.array_equal(cached[0], ids)):
            types = tuple(self._obstacle_type(int(i)) for i in ids)
            cached = (ids, ("agent",) * len(ids), types)
            self._types_cache = cached
        return cached[1], cached[2]

    def _obstacle_type(self, obstacle_id: int) -> str:
        """An agent's obstacle type: from set-up, else from the scenario, else ``car``."""
        known = self._agent_types.get(obstacle_id)
        if known is not None:
            return known
        obstacle = self.scenario.obstacles.get(obstacle_id)
        return obstacle.obstacle_type if obstacle is not None else "car"

    def collisions(self, ego: EgoState, objects: Objects) -> tuple[int, ...]:
        """Ids of the objects whose box overlaps the ego's."""
        if len(objects) == 0:
            return ()
        box = ego.box
        # Only objects within the sum of the two half diagonals can touch the ego.
        reach = 0.5 * (math.hypot(box[3], box[4]) + np.hypot(objects.length, objects.width))
        near = ((objects.x - box[0]) ** 2 + (objects.y - box[1]) ** 2 <= reach * reach).nonzero()[0]
        if len(near) == 0:
            return ()
        # Rarely more than one or two objects are near: their boxes are checked in plain floats.
        hit: list[int] = []
        for i in near.tolist():
            x, y = float(objects.x[i]), float(objects.y[i])
            other = (x, y, float(objects.heading[i]), float(objects.length[i]), float(objects.width[i]))
            if not box_overlap(box, other):
                continue
            # Circles (from replayed circle shapes) are checked exactly.
            object_id = int(objects.ids[i])
            r = self._circle_radius.get(object_id)
            if r is None or bool(box_circle_overlap(box, x, y, r)):
                hit.append(object_id)
        return tuple(hit)

    def _lead(
        self,
        ego: EgoState,
        objects: Objects,
        located: LanePoints,
        lane: int,
        station: float,
        lane_heading: float,
    ) -> Lead | None:
        """The closest object ahead in the ego's lane (bumper gap, TTC, time headway)."""
        if lane < 0:
            return None
        n_agents = len(self.traffic)
        # The first closest of the agents, then of the other located objects, in the ego's lane.
        best, i = math.inf, -1
        for agent, (on, at) in enumerate(
            zip(self.traffic.lane.tolist(), self.traffic.station.tolist(), strict=True)
        ):
            if on == lane and station < at < best:
                best, i = at, agent
        for point, on, at in zip(
            located.point.tolist(), located.lane.tolist(), located.station.tolist(), strict=True
        ):
            if on == lane and point > 0 and station < at < best:
                best, i = at, n_agents + point - 1
        if i < 0:
            return None
        if i < n_agents:
            v_obj = float(self.traffic.velocity[i])
        else:
            v_obj = float(objects.velocity[i] * math.cos(objects.heading[i] - lane_heading))
        gap = best - station - 0.5 * (ego.length + float(objects.length[i]))
        v_ego = ego.velocity * math.cos(ego.heading - lane_heading)
        closing = v_ego - v_obj
        ttc = gap / closing if closing > 1e-9 else math.inf
        if gap <= 0:
            ttc = 0.0
        headway = max(gap, 0.0) / v_ego if v_ego > 1e-9 else math.inf
        return Lead(int(objects.ids[i]), gap, v_obj, ttc, headway)

    # --- stepping ---------------------------------------------------------------------------

    def _occupants(self) -> Occupants:
        """Non-agent road users (and the ego) as the agents see them on the lanes."""
        seen = self.observe()
        located = seen.located
        objects = seen.objects
        n = seen.agent_count
        ego = seen.ego
        p = located.point
        if not any(p.tolist()):
            # The ego alone is on the lanes (the usual case on a highway): plain floats.
            speeds = [max(ego.velocity * math.cos(ego.heading - h), 0.0) for h in located.heading.tolist()]
            return Occupants(located.lane, located.station, np.array(speeds), np.array([ego.length] * len(p)))
        velocity = np.concatenate([[ego.velocity], objects.velocity[n:]])[p]
        heading = np.concatenate([[ego.heading], objects.heading[n:]])[p]
        length = np.concatenate([[ego.length], objects.length[n:]])[p]
        return Occupants(
            located.lane,
            located.station,
            np.maximum(velocity * np.cos(heading - located.heading), 0.0),
            length,
        )

    def apply(self, control: Control) -> None:
        """Advance the world by one step with the ego driven by ``control``."""
        self.traffic.step(self.dt, self.time, self._occupants())
        self.ego = step(
            self.ego,
            control.acceleration,
            control.steering_rate,
            self.dt,
            self.vehicle,
            reverse=control.reverse,
        )
        self.walkers.step(self.dt, self.time)
        self.steps += 1
        self.time = self.steps * self.dt
        self.last_control = control

    def execute(self, command: DrivingCommand) -> Control:
        """Track ``command`` for one step (its maneuver sets the turn signal); returns the inputs."""
        control = self.controller.control(self.ego, command, self.dt)
        self.apply(control)
        self.turn_signal = self.turn_signal.after(command.variant.signal, self.dt)
        return control


_FixedKey = tuple[IntArray, FloatArray, FloatArray, bytes | None]
_FixedColumns = tuple[IntArray, tuple[str, ...], tuple[str, ...], FloatArray, FloatArray]


def _same_key(a: _FixedKey, b: _FixedKey) -> bool:
    """The same agents' arrays (by identity: `Traffic` replaces them on change) and replayed ones."""
    return a[0] is b[0] and a[1] is b[1] and a[2] is b[2] and a[3] == b[3]


def _drivable(scenario: Scenario, network: RoadNetwork) -> Mapping[int, Lanelet]:
    """The lanelets cars drive along (no sidewalks, crosswalks, parking lots); all if none is."""
    drivable = {lid: lanelet for lid, lanelet in scenario.lanelets.items() if network.is_drivable(lid)}
    return drivable or dict(scenario.lanelets)


def speed_limits(network: RoadNetwork) -> Mapping[int, float | None]:
    """Speed limit of every lanelet of a network (m/s, ``None`` where unknown)."""
    return {lid: network.speed_limit(lid) for lid in network.ids}
