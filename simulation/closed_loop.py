"""Closed-loop runs: tick an arbitration graph on the environment model, execute its command.

Per tick the environment model is built from the scenario and the simulator state, the situation
is extracted from it, the graph decides, the decision path and the step's metrics are recorded and
the chosen command is executed by the tracking controller. A run ends at the goal, at a collision,
after a standstill timeout or at the duration, or when the caller's ``should_stop`` says so
(Ctrl-C in the command line: outcome ``interrupted``, every tick so far kept). An undefined state,
or any exception escaping the set-up, the observation, the graph, the situation extraction, the
metrics or the command, ends the run with that outcome and its message: a run never crashes the
harness. A world outside the plausible ranges of `simulation.plausibility` is refused at set-up.
"""

from __future__ import annotations

import math
import time as wallclock
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal, Protocol

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from arbitration import Decision, Situation, UndefinedStateError
from scenario_library.commands import CorridorCommand, TrajectoryCommand
from scenario_library.commonroad.model import (
    Interval,
    LaneletSet,
    PlanningProblem,
    Scenario,
)
from scenario_library.geometry import interpolate
from scenario_library.network import LanePosition, RoadNetwork
from scenario_library.routing import (
    Route,
    RoutingError,
    access_route,
    goal_lanelets,
    plan_route,
    route_for_problem,
)
from scenario_library.world import EgoState, Objects, World
from simulation.metrics import StepMetrics, measure
from simulation.simulator import SimulationConfig, Simulator

__all__ = [
    "DEFAULT_DURATION",
    "Experiment",
    "Graph",
    "Outcome",
    "RunResult",
    "SituationFunction",
    "TickRecord",
    "default_duration",
    "goal_reached",
    "route_position",
    "simulate",
]

Outcome = Literal["goal", "collision", "standstill", "duration", "undefined_state", "error", "interrupted"]

DEFAULT_DURATION = 60.0
"""Simulated seconds of a run whose goal sets no time interval."""


class Graph(Protocol):
    """What a run needs of an arbitration graph: its root's ``tick``."""

    def tick(self, situation: Situation | Mapping[str, Any], context: Any = None) -> Decision: ...


SituationFunction = Callable[[World], Situation | Mapping[str, Any]]


@dataclass(frozen=True, slots=True)
class Experiment:
    """A graph together with the function that extracts its situation from the environment model."""

    graph: Graph
    situation: SituationFunction
    name: str = ""


@dataclass(frozen=True, slots=True)
class TickRecord:
    """One tick: time, decision path (empty if none was made), metrics and ego state.

    ``situation`` is what the graph saw and ``decision`` what it returned (with its trace), kept for
    explanations and reports; neither is needed to replay the metrics.
    """

    t: float
    step: int
    path: tuple[str, ...]
    metrics: StepMetrics
    ego: EgoState
    command: str = ""
    domain_violations: tuple[str, ...] = ()
    situation: Mapping[str, Any] | None = None
    decision: Decision | None = field(default=None, compare=False, repr=False)

    @property
    def behavior(self) -> str:
        """The leaf behavior in control (``""`` when no decision was made)."""
        return self.path[-1] if self.path else ""

    def to_dict(self) -> dict[str, Any]:
        """The JSON line of this tick: ``t``, ``path``, the metrics and the ego state."""
        return {
            "t": round(self.t, 9),
            "step": self.step,
            "path": list(self.path),
            "behavior": self.behavior,
            "command": self.command,
            **self.metrics.to_dict(),
            "ego": {
                "x": self.ego.x,
                "y": self.ego.y,
                "heading": self.ego.heading,
                "velocity": self.ego.velocity,
                "acceleration": self.ego.acceleration,
            },
            "domain_violations": list(self.domain_violations),
            "situation": None if self.situation is None else _json_values(self.situation),
        }


def _json_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """Situation values for JSON: non-finite numbers (an infinite TTC, say) become ``None``."""
    return {
        name: None if isinstance(value, float) and not math.isfinite(value) else value
        for name, value in values.items()
    }


@dataclass(frozen=True, slots=True, eq=False)
class RunResult:
    """A finished run: why it ended, every tick, and the objects seen (for plots).

    ``wall_time`` is the closed loop's wall-clock time, ``setup_time`` that of building the
    simulator, road network and route before it. ``warnings`` are what set-up noticed without
    refusing the world (an ego starting off the road).
    """

    scenario_id: str
    outcome: Outcome
    message: str
    ticks: tuple[TickRecord, ...]
    dt: float
    wall_time: float
    setup_time: float = 0.0
    objects: tuple[Objects, ...] = ()
    failure: dict[str, Any] | None = field(default=None)
    warnings: tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        """Simulated time covered (s)."""
        return self.ticks[-1].t if self.ticks else 0.0

    @property
    def steps_per_second(self) -> float:
        """Closed-loop steps per wall-clock second: simulation, situation, arbitration, metrics."""
        return len(self.ticks) / self.wall_time if self.wall_time > 0 else math.inf

    def behaviors(self) -> tuple[str, ...]:
        """Leaf behavior per tick."""
        return tuple(t.behavior for t in self.ticks)

    def summary(self) -> str:
        """A few lines for people: outcome, time, distance, behaviors used."""
        counts: dict[str, int] = {}
        for record in self.ticks:
            counts[record.behavior or "-"] = counts.get(record.behavior or "-", 0) + 1
        used = ", ".join(f"{name} {n * self.dt:.1f} s" for name, n in counts.items())
        distance = sum(
            math.hypot(b.ego.x - a.ego.x, b.ego.y - a.ego.y)
            for a, b in zip(self.ticks, self.ticks[1:], strict=False)
        )
        collisions = sum(1 for t in self.ticks if t.metrics.collided)
        return "\n".join(
            [
                f"scenario {self.scenario_id}: {self.outcome} after {self.duration:.1f} s "
                f"({len(self.ticks)} ticks, {self.steps_per_second:.0f} steps/s)",
                f"  {self.message}",
                *(f"  warning: {warning}" for warning in self.warnings),
                f"  distance driven {distance:.1f} m; ticks in collision {collisions}",
                f"  behaviors: {used}",
            ]
        )


def _within(value: float, interval: float | Interval | None, angle: bool = False) -> bool:
    if interval is None:
        return True
    if isinstance(interval, Interval):
        if angle:
            mid = interval.midpoint
            delta = math.atan2(math.sin(value - mid), math.cos(value - mid))
            return abs(delta) <= 0.5 * interval.length + 1e-9
        return interval.start <= value <= interval.end
    if angle:
        return abs(math.atan2(math.sin(value - interval), math.cos(value - interval))) < 1e-3
    return abs(value - interval) < 1e-6


_GOAL_SHAPES: dict[int, tuple[object, BaseGeometry, tuple[float, float, float, float]]] = {}
"""Goal shapes as polygons with their bounds, by shape object: a run asks about the same goal every
tick."""


def _goal_shape(position: Any) -> tuple[BaseGeometry, tuple[float, float, float, float]]:
    """``position.geometry()`` and its bounds, built once per (immutable) goal shape."""
    found = _GOAL_SHAPES.get(id(position))
    if found is not None and found[0] is position:
        return found[1], found[2]
    geometry: BaseGeometry = position.geometry()
    x0, y0, x1, y1 = geometry.bounds
    bounds = (float(x0), float(y0), float(x1), float(y1))
    if len(_GOAL_SHAPES) > 64:
        _GOAL_SHAPES.clear()
    _GOAL_SHAPES[id(position)] = (position, geometry, bounds)
    return geometry, bounds


def _covers_point(position: Any, x: float, y: float) -> bool:
    """Whether the goal shape covers the point; a point outside its bounds is not covered, which
    spares building a point geometry on most ticks (the goal lies far ahead)."""
    geometry, (x0, y0, x1, y1) = _goal_shape(position)
    if not (x0 <= x <= x1 and y0 <= y <= y1):
        return False
    return bool(geometry.covers(shapely.Point(x, y)))


def goal_reached(problem: PlanningProblem, world: World) -> bool:
    """Whether the ego satisfies every condition of some goal state (CommonRoad's rule).

    Time step, position (the ego's centre in the shape or on one of the lanelets), orientation and
    velocity: each must hold where the goal state gives it.
    """
    ego = world.ego
    scenario_step = world.time / world.scenario.time_step if world.scenario.time_step > 0 else 0.0
    for goal in problem.goal_states:
        if not _within(
            scenario_step, goal.time_step if isinstance(goal.time_step, Interval) else float(goal.time_step)
        ):
            continue
        position = goal.position
        if isinstance(position, LaneletSet):
            if world.ego_lanelet not in position.lanelet_ids:
                continue
        elif isinstance(position, np.ndarray):
            if math.hypot(ego.x - float(position[0]), ego.y - float(position[1])) > 0.5:
                continue
        elif position is not None and not _covers_point(position, ego.x, ego.y):
            continue
        if not _within(ego.heading, goal.orientation, angle=True):
            continue
        if not _within(ego.velocity, goal.velocity):
            continue
        return True
    return False


def default_duration(scenario: Scenario, problem: PlanningProblem | None) -> float:
    """End of the goal's time interval (s), or `DEFAULT_DURATION` when no goal gives one."""
    ends = []
    if problem is not None:
        for goal in problem.goal_states:
            step = goal.time_step
            ends.append(step.end if isinstance(step, Interval) else float(step))
    return max(ends) * scenario.time_step if ends else DEFAULT_DURATION


def _describe(command: object) -> str:
    if isinstance(command, CorridorCommand):
        return f"corridor:{command.variant.name}"
    if isinstance(command, TrajectoryCommand):
        return f"trajectory:{command.variant.name}"
    return type(command).__name__


@dataclass(frozen=True, slots=True)
class _Ending:
    """Why a run stops: its outcome, a message for people and the failure details, if any."""

    outcome: Outcome
    message: str
    failure: dict[str, Any] | None = None


def route_position(
    network: RoadNetwork, route: Route | None, ego: EgoState, position: LanePosition | None
) -> LanePosition | None:
    """The ego's lane position, preferring a route lanelet where lanelets overlap (intersections).

    The simulator locates the ego by heading alone; inside an intersection the branch the route takes
    may overlap others, and the environment model must see the ego on its route there.
    """
    if route is None or (position is not None and position.lanelet_id in route):
        return position
    on_route = [lid for lid in network.lanelets_at(ego.x, ego.y) if lid in route]
    if not on_route:
        return position
    best: LanePosition | None = None
    for lid in on_route:
        s, d = network.project(lid, [[ego.x, ego.y]])
        center = network.center(lid)
        ahead = interpolate(center, float(s[0]) + 0.5)
        behind = interpolate(center, max(float(s[0]) - 0.5, 0.0))
        heading = math.atan2(float(ahead[1] - behind[1]), float(ahead[0] - behind[0]))
        candidate = LanePosition(lid, float(s[0]), float(d[0]), heading, True)
        if best is None or abs(candidate.d) < abs(best.d):
            best = candidate
    return best


def _world(sim: Simulator, scenario: Scenario, network: RoadNetwork, route: Route | None) -> World:
    """The environment model of the simulator's current step."""
    observed = sim.observe()
    return World(
        scenario=scenario,
        network=network,
        route=route,
        problem=sim.problem,
        time=sim.time,
        step=sim.steps,
        dt=sim.dt,
        ego=observed.ego,
        objects=observed.objects,
        lane_position=route_position(network, route, observed.ego, observed.lane_position),
        lead=observed.lead,
        lanes=sim.frame,
        object_lanes=observed.object_lanes(),
        ego_lane=observed.ego_lane,
        turn_signal=sim.turn_signal,
    )


def _decide(
    graph: Graph, situation_fn: SituationFunction, world: World
) -> tuple[Decision | None, Situation | Mapping[str, Any] | None, _Ending | None]:
    """Extract the situation and tick the graph; a failure of either becomes the run's ending."""
    situation: Situation | Mapping[str, Any] | None = None
    stage = "situation extraction"
    at = f"t={world.time:.2f} s"
    try:
        situation = situation_fn(world)
        stage = "arbitration"
        return graph.tick(situation, context=world), situation, None
    except UndefinedStateError as error:
        trace = getattr(error, "trace", None)
        details = trace.to_dict() if trace is not None and hasattr(trace, "to_dict") else None
        return None, situation, _Ending("undefined_state", f"undefined state at {at}: {error}", details)
    except Exception as error:
        message = f"{stage} raised {type(error).__name__} at {at}: {error}"
        return None, situation, _Ending("error", message, {"traceback": traceback.format_exc()})


def _stop_reason(
    world: World,
    collision: tuple[int, ...],
    stop_at_goal: bool,
    standing: float,
    standstill_timeout: float,
    limit: float,
) -> _Ending | None:
    """Why the run ends after this tick, if it does: collision, goal, standstill or duration."""
    at = f"t={world.time:.2f} s"
    if collision:
        return _Ending("collision", f"collision with object(s) {', '.join(map(str, collision))} at {at}")
    if stop_at_goal and world.problem is not None and goal_reached(world.problem, world):
        return _Ending("goal", f"goal reached at {at}")
    if standing >= standstill_timeout:
        return _Ending("standstill", f"standing still for {standstill_timeout:.0f} s at {at}")
    if world.time >= limit - 1e-9:
        return _Ending("duration", f"duration of {limit:.1f} s reached")
    return None


def _route(network: RoadNetwork, problem: PlanningProblem) -> Route | None:
    """The problem's route; from a start on no drivable lanelet (a garage, a parking lot) the route
    on the goal's road, as a navigation system plans it, and the behaviors bring the car onto it."""
    try:
        return route_for_problem(network, problem)
    except (RoutingError, ValueError):
        pass
    try:
        found = access_route(network, problem)
    except (RoutingError, ValueError):
        found = None
    if found is not None:
        return found
    try:
        goals = goal_lanelets(network, problem)
        return plan_route(network, sorted(goals), sorted(goals)) if goals else None
    except (RoutingError, ValueError):
        return None


def simulate(
    scenario: Scenario,
    graph: Graph,
    situation_fn: SituationFunction,
    duration: float | None = None,
    seed: int = 0,
    *,
    dt: float | None = None,
    problem: PlanningProblem | None = None,
    config: SimulationConfig | None = None,
    standstill_timeout: float = 30.0,
    stop_at_goal: bool = True,
    record_objects: bool = True,
    on_tick: Callable[[TickRecord], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    network: RoadNetwork | None = None,
    route: Route | None = None,
) -> RunResult:
    """Run ``graph`` in closed loop on ``scenario``; see the module docstring for the stop rules.

    ``duration`` defaults to the end of the goal's time interval (or `DEFAULT_DURATION`);
    ``route`` to the planning problem's route (``None`` when it has none). ``on_tick`` sees every
    tick as soon as it is recorded (a trace streams from it); ``should_stop`` is asked after every
    tick and ends the run as ``interrupted`` when it returns true. Exceptions of these two
    callbacks are the caller's and propagate.
    """
    if duration is not None and not (math.isfinite(duration) and duration >= 0):
        raise ValueError(f"simulate: duration must be finite and >= 0 (0: one tick), got {duration!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"simulate: seed must be a non-negative integer, got {seed!r}")
    started = wallclock.perf_counter()
    base = config if config is not None else SimulationConfig()
    settings = replace(base, dt=dt if dt is not None else base.dt, seed=seed)
    try:
        network = network if network is not None else RoadNetwork.from_scenario(scenario)
        sim = Simulator(scenario, problem=problem, config=settings, network=network)
        if route is None and sim.problem is not None:
            route = _route(network, sim.problem)
        limit = duration if duration is not None else default_duration(scenario, sim.problem)
        if not limit > 0:  # a goal interval ending at step 0 still gets its one tick
            limit = 0.0
    except Exception as error:  # a scenario that cannot be driven ends the run, never the harness
        return RunResult(
            scenario_id=scenario.benchmark_id or "scenario",
            outcome="error",
            message=f"cannot set up the simulation: {type(error).__name__}: {error}",
            ticks=(),
            dt=settings.dt if settings.dt is not None else scenario.time_step,
            wall_time=0.0,
            setup_time=wallclock.perf_counter() - started,
            failure={"stage": "setup", "error": type(error).__name__, "message": str(error)},
        )
    looping = wallclock.perf_counter()
    ticks: list[TickRecord] = []
    seen: list[Objects] = []
    standing = 0.0
    ending: _Ending | None = None
    while True:
        try:
            world = _world(sim, scenario, network, route)
            collision = sim.observe().collision
        except Exception as error:
            ending = _failed("observing the world", sim.time, error)
            break
        decision, situation, ending = _decide(graph, situation_fn, world)
        try:
            metrics = measure(network, world.ego, collision, world.lead, world.ego_lanelets())
        except Exception as error:
            ending = ending or _failed("measuring the metrics", sim.time, error)
            break
        record = TickRecord(
            t=sim.time,
            step=sim.steps,
            path=decision.path if decision is not None else (),
            metrics=metrics,
            ego=world.ego,
            command=_describe(decision.command) if decision is not None else "",
            domain_violations=decision.domain_violations if decision is not None else (),
            situation=situation,
            decision=decision,
        )
        ticks.append(record)
        if record_objects:
            seen.append(world.objects)
        if on_tick is not None:
            on_tick(record)
        standing = standing + sim.dt if abs(world.ego.velocity) < 0.05 else 0.0
        if ending is None:
            try:
                ending = _stop_reason(world, collision, stop_at_goal, standing, standstill_timeout, limit)
            except Exception as error:
                ending = _failed("checking the goal", sim.time, error)
        if ending is None and should_stop is not None and should_stop():
            ending = _Ending("interrupted", f"interrupted at t={sim.time:.2f} s")
        if ending is not None:
            break
        assert decision is not None
        try:
            sim.execute(decision.command)
        except Exception as error:
            ending = _failed(f"executing {record.command}", sim.time, error)
            break
    assert ending is not None
    return RunResult(
        scenario_id=scenario.benchmark_id or "scenario",
        outcome=ending.outcome,
        message=ending.message,
        ticks=tuple(ticks),
        dt=sim.dt,
        wall_time=wallclock.perf_counter() - looping,
        setup_time=looping - started,
        objects=tuple(seen),
        failure=ending.failure,
        warnings=sim.warnings,
    )


def _failed(stage: str, time: float, error: Exception) -> _Ending:
    """The ``error`` ending of an exception raised while ``stage`` ran at ``time``."""
    message = f"{stage} raised {type(error).__name__} at t={time:.2f} s: {error}"
    return _Ending("error", message, {"stage": stage, "traceback": traceback.format_exc()})
