"""Replay of recorded obstacle trajectories, interpolated to the simulation step.

All trajectories are laid out once on a grid of the scenario's time steps (obstacle by step), so
the poses of every replayed obstacle at any time are two array look-ups and a linear blend. At the
scenario's own sample times the recorded states come back exactly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from scenario_library.commonroad.model import (
    Circle,
    Interval,
    Obstacle,
    Polygon,
    Rectangle,
    Shape,
    State,
)
from simulation.errors import SimulationError

__all__ = [
    "MOTION_TOLERANCE",
    "Footprint",
    "Replay",
    "ReplayError",
    "footprint",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class ReplayError(SimulationError):
    """An obstacle that cannot be replayed (no exact positions to follow)."""


@dataclass(frozen=True, slots=True)
class Footprint:
    """Box approximation of a shape in the obstacle's frame: centre offset, length and width.

    Rectangles are exact; circles and polygons get their bounding box in the shape's frame.
    """

    length: float
    width: float
    offset_x: float = 0.0
    offset_y: float = 0.0
    radius: float = 0.0


def footprint(shape: Shape | None) -> Footprint:
    """The box that stands in for ``shape`` in collision checks and lane occupancy."""
    if shape is None:
        return Footprint(0.5, 0.5)
    if isinstance(shape, Rectangle):
        return Footprint(shape.length, shape.width, float(shape.center[0]), float(shape.center[1]))
    if isinstance(shape, Circle):
        r = shape.radius
        return Footprint(2 * r, 2 * r, float(shape.center[0]), float(shape.center[1]), radius=r)
    if isinstance(shape, Polygon):
        points = np.asarray(shape.vertices)
    else:
        parts = [_outline(s) for s in shape.shapes]
        points = np.concatenate(parts) if parts else np.zeros((1, 2))
    low, high = points.min(axis=0), points.max(axis=0)
    center = 0.5 * (low + high)
    size = np.maximum(high - low, 0.1)
    return Footprint(float(size[0]), float(size[1]), float(center[0]), float(center[1]))


def _outline(shape: Rectangle | Circle | Polygon) -> FloatArray:
    if isinstance(shape, Rectangle):
        return np.asarray(shape.vertices)
    if isinstance(shape, Circle):
        c = np.asarray(shape.center)
        return np.array([c - shape.radius, c + shape.radius])
    return np.asarray(shape.vertices)


def _value(value: float | Interval | None) -> float | None:
    if value is None:
        return None
    if isinstance(value, Interval):
        return value.midpoint
    return float(value)


def _point(state: State) -> tuple[float, float] | None:
    position = state.position
    if isinstance(position, np.ndarray):
        return float(position[0]), float(position[1])
    if isinstance(position, Rectangle | Circle):
        return float(position.center[0]), float(position.center[1])
    if isinstance(position, Polygon):
        c = np.asarray(position.vertices).mean(axis=0)
        return float(c[0]), float(c[1])
    return None


def _states(obstacle: Obstacle) -> list[tuple[int, State]]:
    states = [] if obstacle.initial_state is None else [obstacle.initial_state]
    states.extend(obstacle.trajectory)
    exact: dict[int, State] = {}
    for state in states:
        step = state.time_step
        if isinstance(step, Interval):
            step = round(step.midpoint)
        exact.setdefault(int(step), state)
    return sorted(exact.items())


class Replay:
    """Poses of obstacles with recorded trajectories at any simulation time."""

    def __init__(self, obstacles: Sequence[Obstacle], scenario_dt: float) -> None:
        if scenario_dt <= 0:
            raise ReplayError(f"scenario time step must be positive, got {scenario_dt}")
        self.scenario_dt = scenario_dt
        tracks = []
        for obstacle in obstacles:
            samples = [(k, s, _point(s)) for k, s in _states(obstacle)]
            samples = [(k, s, p) for k, s, p in samples if p is not None]
            if not samples:
                raise ReplayError(f"obstacle {obstacle.obstacle_id}: no exact positions to replay")
            tracks.append((obstacle, samples))
        self.ids = np.array([o.obstacle_id for o, _ in tracks], dtype=np.int64)
        self.obstacle_types: tuple[str, ...] = tuple(o.obstacle_type for o, _ in tracks)
        prints = [footprint(o.shape) for o, _ in tracks]
        self.length = np.array([f.length for f in prints])
        self.width = np.array([f.width for f in prints])
        self.offset = np.array([[f.offset_x, f.offset_y] for f in prints]).reshape(-1, 2)
        self.radius = np.array([f.radius for f in prints])
        first = min((s[0][0] for _, s in tracks), default=0)
        last = max((s[-1][0] for _, s in tracks), default=0)
        self.first_step = first
        size = last - first + 1
        n = len(tracks)
        self._x = np.full((n, size), np.nan)
        self._y = np.full((n, size), np.nan)
        self._heading = np.full((n, size), np.nan)
        self._velocity = np.full((n, size), np.nan)
        self.contradicted: list[tuple[int, int, int]] = []
        """Obstacles whose recorded velocities their positions contradict: id, how many states, of how
        many (`_motion_speeds`)."""
        for i, (obstacle, samples) in enumerate(tracks):
            steps = np.array([k for k, _, _ in samples]) - first
            xy = np.array([p for _, _, p in samples])
            heading = [_value(s.orientation) for _, s, _ in samples]
            velocity = [_value(s.velocity) for _, s, _ in samples]
            filled = _fill_headings(xy, heading)
            speeds, wrong = _motion_speeds(
                xy, _fill_velocities(xy, velocity, steps, scenario_dt), steps, scenario_dt
            )
            if wrong:
                self.contradicted.append((obstacle.obstacle_id, wrong, len(samples)))
            # Fill the gaps between samples linearly so the grid is dense between first and last.
            dense = np.arange(steps[0], steps[-1] + 1)
            self._x[i, dense] = np.interp(dense, steps, xy[:, 0])
            self._y[i, dense] = np.interp(dense, steps, xy[:, 1])
            self._heading[i, dense] = np.interp(dense, steps, np.unwrap(filled))
            self._velocity[i, dense] = np.interp(dense, steps, speeds)

        self._table: tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray] | None = None

    def __len__(self) -> int:
        return len(self.ids)

    def at(self, time: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
        """Reference positions, headings, velocities and presence of every obstacle at ``time``.

        An obstacle is present from its first to its last recorded state.
        """
        n, size = self._x.shape
        if n == 0 or size == 0:
            empty = np.zeros(0)
            return empty, empty, empty, empty, np.zeros(0, dtype=bool)
        tau = time / self.scenario_dt - self.first_step
        lower = math.floor(tau + 1e-9)
        fraction = min(max(tau - lower, 0.0), 1.0) if lower < tau else 0.0
        if lower < 0 or lower >= size:
            nothing = np.full(n, np.nan)
            return nothing, nothing, nothing, nothing, np.zeros(n, dtype=bool)
        upper = min(lower + 1, size - 1)
        if fraction == 0.0 or upper == lower:
            upper, fraction = lower, 0.0

        def blend(grid: FloatArray) -> FloatArray:
            if fraction == 0.0:
                result: FloatArray = grid[:, lower].copy()
                return result
            mixed: FloatArray = (1.0 - fraction) * grid[:, lower] + fraction * grid[:, upper]
            return mixed

        x, y = blend(self._x), blend(self._y)
        heading, velocity = blend(self._heading), blend(self._velocity)
        present = np.isfinite(x) & np.isfinite(y)
        return x, y, heading, velocity, present

    def boxes(self, time: float) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
        """Box centres (reference position plus the shape's offset) and headings at ``time``."""
        cx, cy, heading, _, present = self.moving_boxes(time)
        return cx, cy, heading, present

    def moving_boxes(self, time: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
        """`boxes` with the velocities of `at` beside them, from one interpolation (the simulator's
        objects need both every step).

        At a recorded step (no blending: the simulator's step is the scenario's, the usual case) the
        columns come from `_step_table`, computed once for every recorded step; elsewhere from
        `_moving_boxes_reference`. Agreement test: ``tests/simulation/test_replay.py``.
        """
        n, size = self._x.shape
        if n and size:
            tau = time / self.scenario_dt - self.first_step
            lower = math.floor(tau + 1e-9)
            fraction = min(max(tau - lower, 0.0), 1.0) if lower < tau else 0.0
            if 0 <= lower < size and (fraction == 0.0 or lower + 1 >= size):
                cx, cy, heading, velocity, present = self._step_table()
                return (
                    cx[:, lower].copy(),
                    cy[:, lower].copy(),
                    heading[:, lower].copy(),
                    velocity[:, lower].copy(),
                    present[:, lower].copy(),
                )
        return self._moving_boxes_reference(time)

    def _step_table(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
        """`_moving_boxes_reference` at every recorded step at once, ``(n, steps)`` each: the same
        element-wise arithmetic on the whole grid, made on first use (the grid is fixed)."""
        table = self._table
        if table is None:
            x, y = self._x, self._y
            present = np.isfinite(x) & np.isfinite(y)
            h = np.where(present, self._heading, 0.0)
            cos, sin = np.cos(h), np.sin(h)
            along, across = self.offset[:, 0:1], self.offset[:, 1:2]
            cx = x + along * cos - across * sin
            cy = y + along * sin + across * cos
            table = self._table = (cx, cy, self._heading, self._velocity, present)
        return table

    def _moving_boxes_reference(
        self, time: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, BoolArray]:
        """`moving_boxes` from `at` at each call: the plain way."""
        x, y, heading, velocity, present = self.at(time)
        h = np.where(present, heading, 0.0)
        cos, sin = np.cos(h), np.sin(h)
        along, across = self.offset[:, 0], self.offset[:, 1]
        cx = x + along * cos - across * sin
        cy = y + along * sin + across * cos
        return cx, cy, heading, velocity, present


def _fill_headings(xy: FloatArray, heading: list[float | None]) -> FloatArray:
    """Recorded orientations; where absent, the direction of motion (or the previous heading)."""
    out = np.zeros(len(xy))
    previous = 0.0
    for k, value in enumerate(heading):
        if value is None:
            j = min(k + 1, len(xy) - 1)
            i = j - 1 if j > 0 else 0
            d = xy[j] - xy[i]
            value = math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-9 else previous
        out[k] = value
        previous = value
    return out


def _fill_velocities(
    xy: FloatArray, velocity: list[float | None], steps: npt.NDArray[np.int64], dt: float
) -> FloatArray:
    """Recorded velocities; where absent, the finite-difference speed."""
    speed = np.hypot(*np.gradient(xy, steps * dt, axis=0).T) if len(xy) > 1 else np.zeros(len(xy))
    return np.array([speed[k] if v is None else v for k, v in enumerate(velocity)])


MOTION_TOLERANCE = 0.5
"""How much slower (m/s, or half the speed if more) than its positions show an object may be recorded
before the positions are believed."""

_PLAUSIBLE_SPEED = 70.0
"""Faster than this (m/s) between two states is a jump (a vehicle coming into view), not motion."""


def _motion_speeds(
    xy: FloatArray, speeds: FloatArray, steps: npt.NDArray[np.int64], dt: float
) -> tuple[FloatArray, int]:
    """``speeds`` with each one its positions show to be too slow replaced by the speed they show
    (signed as recorded, forwards if recorded standing), and how many were.

    A state's positions show a speed where the motion into it and out of it agree (within
    `MOTION_TOLERANCE` of each other, below `_PLAUSIBLE_SPEED`). Only a recorded speed below that by
    more than `MOTION_TOLERANCE` is replaced: a walker recorded as standing while it walks onto the
    road is then predicted walking, as a tracker would see it; a speed recorded too high is the
    cautious error and stays, as do a jump (a vehicle that comes into view) and the first and last
    state.
    """
    if len(xy) < 3:
        return speeds, 0
    times = steps * dt
    moved = np.hypot(*np.diff(xy, axis=0).T) / np.diff(times)
    into, out = moved[:-1], moved[1:]
    shown = 0.5 * (into + out)
    tolerance = np.maximum(MOTION_TOLERANCE, 0.5 * shown)
    smooth = (np.abs(into - out) <= tolerance) & (np.maximum(into, out) < _PLAUSIBLE_SPEED)
    recorded = speeds[1:-1]
    wrong = smooth & (shown - np.abs(recorded) > tolerance)
    if not wrong.any():
        return speeds, 0
    corrected = speeds.copy()
    sign = np.where(recorded < -0.1, -1.0, 1.0)
    corrected[1:-1] = np.where(wrong, sign * shown, recorded)
    return corrected, int(np.count_nonzero(wrong))
