"""The worlds the simulator drives in: finite coordinates within a bound and a time step in range.

A well-formed file can still describe a world no vehicle model can drive in: a vertex at 1e308 m
overflows every distance, a time step of 1e300 s moves the ego past any float. The fallback's
command is only promised to work where the numbers are plausible, so such a world is refused at
set-up with a reason that names the element, instead of reaching an undefined state at run time.

The bounds are generous for real roads: CommonRoad maps are local metric frames (UTM-sized
coordinates of up to 1e7 m still pass), recordings use steps of 0.04 to 0.1 s.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from scenario_library.commonroad.model import (
    Circle,
    Interval,
    LaneletSet,
    PlanningProblem,
    Polygon,
    Rectangle,
    Scenario,
    Shape,
    ShapeGroup,
    State,
)
from simulation.errors import SimulationError

__all__ = [
    "COORDINATE_BOUND",
    "SIZE_BOUND",
    "SPEED_BOUND",
    "TIME_STEP_RANGE",
    "ImplausibleWorldError",
    "check_world",
    "implausibilities",
]

COORDINATE_BOUND = 1.0e7
"""Largest absolute coordinate (m) of any vertex, position or shape centre."""
SIZE_BOUND = 1.0e4
"""Largest length, width or radius (m) of an obstacle or goal shape."""
SPEED_BOUND = 200.0
"""Largest absolute velocity (m/s) of the ego or an obstacle (720 km/h)."""
TIME_STEP_RANGE = (1.0e-3, 1.0)
"""Closed range (s) of the simulation step and of the scenario's own time step."""

_SHOWN = 3


class ImplausibleWorldError(SimulationError):
    """A scenario or time step outside the plausible ranges; the message lists the first reasons."""


def _quantity(value: float | Interval | None) -> Iterator[float]:
    if value is None:
        return
    if isinstance(value, Interval):
        yield value.start
        yield value.end
    else:
        yield float(value)


def _shape_points(shape: Shape) -> tuple[list[np.ndarray], list[float]]:
    """The coordinates (arrays of points) and sizes (lengths, widths, radii) of a shape."""
    if isinstance(shape, Rectangle):
        return [np.asarray(shape.center, dtype=float)], [shape.length, shape.width]
    if isinstance(shape, Circle):
        return [np.asarray(shape.center, dtype=float)], [shape.radius]
    if isinstance(shape, Polygon):
        return [np.asarray(shape.vertices, dtype=float)], []
    assert isinstance(shape, ShapeGroup)
    points: list[np.ndarray] = []
    sizes: list[float] = []
    for part in shape.shapes:
        more_points, more_sizes = _shape_points(part)
        points += more_points
        sizes += more_sizes
    return points, sizes


def _coordinates(where: str, points: np.ndarray) -> Iterator[str]:
    values = np.asarray(points, dtype=float)
    if not np.isfinite(values).all():
        yield f"{where}: non-finite coordinate"
    elif values.size and float(np.abs(values).max()) > COORDINATE_BOUND:
        yield f"{where}: coordinate {float(np.abs(values).max()):g} m beyond +-{COORDINATE_BOUND:g} m"


def _shape(where: str, shape: Shape | None) -> Iterator[str]:
    if shape is None:
        return
    points, sizes = _shape_points(shape)
    if isinstance(shape, Rectangle) and not math.isfinite(shape.orientation):
        yield f"{where}: orientation {shape.orientation}"
    for array in points:
        yield from _coordinates(where, array)
    for size in sizes:
        if not math.isfinite(size) or abs(size) > SIZE_BOUND:
            yield f"{where}: shape size {size:g} outside +-{SIZE_BOUND:g} m"
            break


_QUANTITIES = ("orientation", "velocity", "acceleration", "yaw_rate", "steering_angle")


def _state(where: str, state: State) -> Iterator[str]:
    position = state.position
    if isinstance(position, np.ndarray):
        yield from _coordinates(f"{where} position", position)
    elif position is not None and not isinstance(position, LaneletSet):
        yield from _shape(f"{where} position", position)
    for name in _QUANTITIES:
        for value in _quantity(getattr(state, name, None)):
            if not math.isfinite(value):
                yield f"{where} {name}: {value}"
                break
            if name == "velocity" and abs(value) > SPEED_BOUND:
                yield f"{where} velocity {value:g} m/s beyond +-{SPEED_BOUND:g} m/s"
                break


def _plain_states_plausible(states: tuple[State, ...]) -> bool:
    """Whether `_state` finds nothing in any of ``states``, decided for a whole trajectory at once.

    Only for the usual states, a point and exact quantities: ``False`` for any other (or for one
    that fails) sends the caller to `_state` state by state, which names the reasons. A recorded
    trajectory holds hundreds of states, checked at every set-up. Agreement test:
    ``tests/simulation/test_plausibility.py``.
    """
    points: list[np.ndarray] = []
    numbers: list[float] = []
    speeds: list[float] = []
    for state in states:
        position = state.position
        if position is not None:
            if not (isinstance(position, np.ndarray) and position.shape == (2,)):
                return False
            points.append(position)
        for name in _QUANTITIES:
            value = getattr(state, name, None)
            if value is None:
                continue
            if type(value) is not float:
                return False
            numbers.append(value)
            if name == "velocity":
                speeds.append(value)
    if points:
        stacked = np.array(points, dtype=float)
        if not np.isfinite(stacked).all() or float(np.abs(stacked).max()) > COORDINATE_BOUND:
            return False
    if numbers and not np.isfinite(np.array(numbers)).all():
        return False
    return not speeds or max(map(abs, speeds)) <= SPEED_BOUND


def _time_step(name: str, value: float) -> Iterator[str]:
    low, high = TIME_STEP_RANGE
    if not (math.isfinite(value) and low <= value <= high):
        yield f"{name} {value:g} s outside [{low:g}, {high:g}] s"


_BOUNDS = ("left_vertices", "right_vertices", "center_vertices")


def _lanelets(scenario: Scenario) -> Iterator[str]:
    """The lanelets' vertices: all checked at once, each lanelet named only when some fail."""
    arrays = [
        np.asarray(getattr(lanelet, name), dtype=float).reshape(-1)
        for lanelet in scenario.lanelets.values()
        for name in _BOUNDS
    ]
    if not arrays:
        return
    every = np.concatenate(arrays)
    if np.isfinite(every).all() and (not every.size or float(np.abs(every).max()) <= COORDINATE_BOUND):
        return
    for lid, lanelet in scenario.lanelets.items():
        for name in _BOUNDS:
            yield from _coordinates(f"lanelet {lid} {name}", getattr(lanelet, name))


def implausibilities(scenario: Scenario, problem: PlanningProblem | None, dt: float) -> Iterator[str]:
    """Every reason why the simulator must not drive ``scenario`` at step ``dt`` (none: plausible)."""
    yield from _time_step("simulation time step", dt)
    yield from _time_step("scenario time step", scenario.time_step)
    yield from _lanelets(scenario)
    for oid, obstacle in scenario.obstacles.items():
        yield from _shape(f"obstacle {oid} shape", obstacle.shape)
        if obstacle.initial_state is not None:
            yield from _state(f"obstacle {oid} initial state", obstacle.initial_state)
        if not _plain_states_plausible(obstacle.trajectory):
            for state in obstacle.trajectory:
                yield from _state(f"obstacle {oid} state at time step {state.time_step}", state)
    problems = [problem] if problem is not None else list(scenario.planning_problems.values())
    for planning in problems:
        pid = planning.planning_problem_id
        yield from _state(f"planning problem {pid} initial state", planning.initial_state)
        for k, goal in enumerate(planning.goal_states):
            yield from _state(f"planning problem {pid} goal {k}", goal)


def check_world(scenario: Scenario, problem: PlanningProblem | None, dt: float) -> None:
    """`ImplausibleWorldError` naming the first reasons when `implausibilities` finds any."""
    reasons: list[str] = []
    for reason in implausibilities(scenario, problem, dt):
        reasons.append(reason)
        if len(reasons) > _SHOWN:
            break
    if reasons:
        shown = "; ".join(reasons[:_SHOWN])
        more = " (and more)" if len(reasons) > _SHOWN else ""
        name = scenario.benchmark_id or "scenario"
        raise ImplausibleWorldError(f"{name} is not a plausible world to drive in: {shown}{more}")
