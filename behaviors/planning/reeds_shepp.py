"""Reeds-Shepp curves: shortest paths for a car that drives forward and backward.

A path is at most five segments of full-lock turns (radius ``radius``) and straights, each driven
forward or backward (Reeds and Shepp, 1990). The closed-form families (CSC, CCC, CCCC, CCSC, CCSCC
with their time-flip, reflection and backwards symmetries) are solved in the start's frame scaled
to a unit radius; every candidate is then integrated and kept only if it really ends at the goal,
so a degenerate case can lose a candidate but never yield a wrong path. The hybrid A* search uses
these curves as its analytic expansion.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from behaviors.planning.pose import Pose, wrap_angle

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "LEFT",
    "RIGHT",
    "STRAIGHT",
    "Family",
    "ReedsSheppPath",
    "Samples",
    "Segment",
    "Word",
    "reeds_shepp_paths",
    "sample",
    "shortest",
]

LEFT, STRAIGHT, RIGHT = 1, 0, -1
"""Steering of a segment: its curvature in units of ``1 / radius``."""

_EPS = 1e-9
"""Tolerance of the closed-form conditions (unit-radius lengths)."""

_END_TOLERANCE = 1e-6
"""How close (unit radius) an integrated candidate must end to the goal to be kept."""

_HALF_PI = 0.5 * math.pi


@dataclass(frozen=True, slots=True)
class Segment:
    """One piece of a path: ``steer`` is +1 left, 0 straight, -1 right; ``length`` (m) is signed,
    negative when driven backwards."""

    steer: int
    length: float

    @property
    def direction(self) -> int:
        """+1 forward, -1 backward."""
        return 1 if self.length >= 0 else -1


@dataclass(frozen=True, slots=True)
class ReedsSheppPath:
    """A sequence of segments, all with the same turning radius (m)."""

    segments: tuple[Segment, ...]
    radius: float

    @property
    def length(self) -> float:
        """Total driven distance (m)."""
        return sum(abs(s.length) for s in self.segments)

    @property
    def reverse_length(self) -> float:
        """Distance driven backwards (m)."""
        return sum(-s.length for s in self.segments if s.length < 0)

    @property
    def cusps(self) -> int:
        """Number of changes of the driving direction."""
        return sum(1 for a, b in itertools.pairwise(self.segments) if a.direction != b.direction)

    def cost(self, reverse_factor: float = 1.0, cusp_penalty: float = 0.0) -> float:
        """Length with backward driving weighted and each change of gear charged (m)."""
        return self.length + (reverse_factor - 1.0) * self.reverse_length + cusp_penalty * self.cusps

    def legs(self) -> tuple[float, ...]:
        """Lengths (m) of the stretches driven in one direction, between gear changes."""
        lengths: list[float] = []
        previous = 0
        for s in self.segments:
            if s.direction == previous:
                lengths[-1] += abs(s.length)
            else:
                lengths.append(abs(s.length))
                previous = s.direction
        return tuple(lengths)

    def end(self, start: Pose) -> Pose:
        """Where the path ends when driven from ``start``."""
        x, y, h = start.x, start.y, start.heading
        for s in self.segments:
            x, y, h = _advance(x, y, h, s.steer / self.radius, s.length)
        return Pose(x, y, h)


@dataclass(frozen=True, slots=True, eq=False)
class Samples:
    """Poses along a path of the reference point (rear axle) and the driving direction of each.

    ``direction[i]`` is the direction driven to reach pose ``i`` (the first pose takes the first
    segment's); ``curvature[i]`` likewise. At a cusp the pose repeats with the new direction.
    """

    x: FloatArray
    y: FloatArray
    heading: FloatArray
    direction: FloatArray
    curvature: FloatArray

    def __len__(self) -> int:
        return len(self.x)


def _advance(x: float, y: float, h: float, curvature: float, distance: float) -> tuple[float, float, float]:
    if abs(curvature) < 1e-12:
        return x + distance * math.cos(h), y + distance * math.sin(h), h
    h1 = h + curvature * distance
    return (
        x + (math.sin(h1) - math.sin(h)) / curvature,
        y + (math.cos(h) - math.cos(h1)) / curvature,
        h1,
    )


# --- the closed-form families (unit radius, start at the origin heading along x) -------------

Word = list[tuple[int, float]]
Family = Callable[[float, float, float], Word | None]


def _polar(x: float, y: float) -> tuple[float, float]:
    return math.hypot(x, y), math.atan2(y, x)


def _tau_omega(u: float, v: float, xi: float, eta: float, phi: float) -> tuple[float, float]:
    delta = wrap_angle(u - v)
    a = math.sin(u) - math.sin(delta)
    b = math.cos(u) - math.cos(delta) - 1.0
    t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0
    tau = wrap_angle(t1 + math.pi) if t2 < 0 else wrap_angle(t1)
    omega = wrap_angle(tau - u + v - phi)
    return tau, omega


def _lsl(x: float, y: float, phi: float) -> Word | None:
    u, t = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if t < -_EPS:
        return None
    v = wrap_angle(phi - t)
    if v < -_EPS:
        return None
    return [(LEFT, t), (STRAIGHT, u), (LEFT, v)]


def _lsr(x: float, y: float, phi: float) -> Word | None:
    rho, t1 = _polar(x + math.sin(phi), y - 1.0 - math.cos(phi))
    if rho * rho < 4.0:
        return None
    u = math.sqrt(rho * rho - 4.0)
    t = wrap_angle(t1 + math.atan2(2.0, u))
    v = wrap_angle(t - phi)
    if t < -_EPS or v < -_EPS:
        return None
    return [(LEFT, t), (STRAIGHT, u), (RIGHT, v)]


def _lrl(x: float, y: float, phi: float) -> Word | None:
    rho, theta = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if rho > 4.0:
        return None
    u = -2.0 * math.asin(0.25 * rho)
    t = wrap_angle(theta + 0.5 * u + math.pi)
    v = wrap_angle(phi - t + u)
    if t < -_EPS or u > _EPS:
        return None
    return [(LEFT, t), (RIGHT, u), (LEFT, v)]


def _lrlr_equal(x: float, y: float, phi: float) -> Word | None:
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho = 0.25 * (2.0 + math.hypot(xi, eta))
    if rho > 1.0:
        return None
    u = math.acos(rho)
    t, v = _tau_omega(u, -u, xi, eta, phi)
    if t < -_EPS or v > _EPS:
        return None
    return [(LEFT, t), (RIGHT, u), (LEFT, -u), (RIGHT, v)]


def _lrlr_back(x: float, y: float, phi: float) -> Word | None:
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho = (20.0 - xi * xi - eta * eta) / 16.0
    if not 0.0 <= rho <= 1.0:
        return None
    u = -math.acos(rho)
    if u < -_HALF_PI:
        return None
    t, v = _tau_omega(u, u, xi, eta, phi)
    if t < -_EPS or v < -_EPS:
        return None
    return [(LEFT, t), (RIGHT, u), (LEFT, u), (RIGHT, v)]


def _lrsl(x: float, y: float, phi: float) -> Word | None:
    rho, theta = _polar(x - math.sin(phi), y - 1.0 + math.cos(phi))
    if rho < 2.0:
        return None
    r = math.sqrt(rho * rho - 4.0)
    u = 2.0 - r
    t = wrap_angle(theta + math.atan2(r, -2.0))
    v = wrap_angle(phi - _HALF_PI - t)
    if t < -_EPS or u > _EPS or v > _EPS:
        return None
    return [(LEFT, t), (RIGHT, -_HALF_PI), (STRAIGHT, u), (LEFT, v)]


def _lrsr(x: float, y: float, phi: float) -> Word | None:
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho, theta = _polar(-eta, xi)
    if rho < 2.0:
        return None
    t = theta
    u = 2.0 - rho
    v = wrap_angle(t + _HALF_PI - phi)
    if t < -_EPS or u > _EPS or v > _EPS:
        return None
    return [(LEFT, t), (RIGHT, -_HALF_PI), (STRAIGHT, u), (RIGHT, v)]


def _lrslr(x: float, y: float, phi: float) -> Word | None:
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    rho, _ = _polar(xi, eta)
    if rho < 2.0:
        return None
    u = 4.0 - math.sqrt(rho * rho - 4.0)
    if u > _EPS:
        return None
    t = wrap_angle(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = wrap_angle(t - phi)
    if t < -_EPS or v < -_EPS:
        return None
    return [(LEFT, t), (RIGHT, -_HALF_PI), (STRAIGHT, u), (LEFT, -_HALF_PI), (RIGHT, v)]


def _backwards(family: Family) -> Family:
    """The family driven in reverse order: solve for the goal seen from its own frame."""

    def solve(x: float, y: float, phi: float) -> Word | None:
        xb = x * math.cos(phi) + y * math.sin(phi)
        yb = x * math.sin(phi) - y * math.cos(phi)
        word = family(xb, yb, phi)
        return None if word is None else word[::-1]

    return solve


_FAMILIES: tuple[Family, ...] = (
    _lsl,
    _lsr,
    _lrl,
    _backwards(_lrl),
    _lrlr_equal,
    _lrlr_back,
    _lrsl,
    _lrsr,
    _backwards(_lrsl),
    _backwards(_lrsr),
    _lrslr,
)


def _words(x: float, y: float, phi: float) -> list[Word]:
    """Every candidate word with its time-flip and reflection images."""
    words: list[Word] = []
    for flip in (False, True):
        for reflect in (False, True):
            xx = -x if flip else x
            yy = -y if reflect else y
            pp = -phi if flip != reflect else phi
            for family in _FAMILIES:
                word = family(xx, yy, pp)
                if word is None:
                    continue
                words.append([(-s if reflect else s, -d if flip else d) for s, d in word])
    return words


def _ends_at(word: Word, x: float, y: float, phi: float) -> bool:
    px = py = ph = 0.0
    for steer, d in word:
        px, py, ph = _advance(px, py, ph, float(steer), d)
    return math.hypot(px - x, py - y) < _END_TOLERANCE and abs(wrap_angle(ph - phi)) < _END_TOLERANCE


def reeds_shepp_paths(start: Pose, goal: Pose, radius: float) -> list[ReedsSheppPath]:
    """All Reeds-Shepp candidates from ``start`` to ``goal``, shortest first.

    Examples
    --------
    >>> best = reeds_shepp_paths(Pose(0.0, 0.0, 0.0), Pose(10.0, 0.0, 0.0), 5.0)[0]
    >>> round(best.length, 6), best.cusps
    (10.0, 0)
    """
    if not radius > 0:
        raise ValueError(f"turning radius must be positive, got {radius}")
    dx, dy = goal.x - start.x, goal.y - start.y
    c, s = math.cos(start.heading), math.sin(start.heading)
    x = (c * dx + s * dy) / radius
    y = (-s * dx + c * dy) / radius
    phi = wrap_angle(goal.heading - start.heading)
    found: list[ReedsSheppPath] = []
    seen: set[tuple[tuple[int, float], ...]] = set()
    for word in _words(x, y, phi):
        if not _ends_at(word, x, y, phi):
            continue
        kept = [(steer, d) for steer, d in word if abs(d) > _EPS]
        signature = tuple((steer, round(d, 9)) for steer, d in kept)
        if signature in seen:
            continue
        seen.add(signature)
        found.append(ReedsSheppPath(tuple(Segment(steer, d * radius) for steer, d in kept), radius))
    found.sort(key=lambda p: p.length)
    return found


def shortest(start: Pose, goal: Pose, radius: float) -> ReedsSheppPath:
    """The shortest Reeds-Shepp path (one always exists between any two poses)."""
    candidates = reeds_shepp_paths(start, goal, radius)
    if not candidates:
        raise ArithmeticError(f"no Reeds-Shepp path from {start} to {goal} (radius {radius} m)")
    return candidates[0]


def sample(path: ReedsSheppPath, start: Pose, step: float) -> Samples:
    """Poses every at most ``step`` metres along ``path`` driven from ``start``, both ends included."""
    xs: list[FloatArray] = [np.array([start.x])]
    ys: list[FloatArray] = [np.array([start.y])]
    hs: list[FloatArray] = [np.array([start.heading])]
    first = path.segments[0] if path.segments else Segment(STRAIGHT, 0.0)
    ds: list[FloatArray] = [np.array([float(first.direction)])]
    ks: list[FloatArray] = [np.array([first.steer / path.radius])]
    x, y, h = start.x, start.y, start.heading
    for seg in path.segments:
        n = max(1, math.ceil(abs(seg.length) / step))
        d = np.linspace(0.0, seg.length, n + 1)[1:]
        k = seg.steer / path.radius
        if k == 0.0:
            px, py, ph = x + d * math.cos(h), y + d * math.sin(h), np.full(n, h)
        else:
            ph = h + k * d
            px = x + (np.sin(ph) - math.sin(h)) / k
            py = y + (math.cos(h) - np.cos(ph)) / k
        xs.append(px)
        ys.append(py)
        hs.append(ph)
        ds.append(np.full(n, float(seg.direction)))
        ks.append(np.full(n, k))
        x, y, h = _advance(x, y, h, k, seg.length)
    return Samples(
        np.concatenate(xs), np.concatenate(ys), np.concatenate(hs), np.concatenate(ds), np.concatenate(ks)
    )
