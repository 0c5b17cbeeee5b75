"""Hybrid A*: a search over (x, y, heading) of the rear axle with Reeds-Shepp analytic expansion.

Nodes are reached by short arcs of a few curvatures up to ``1 / radius``, driven forward or
backward, so every path is kinematically feasible by construction; the continuous pose is kept
while a coarse (x, y, heading) cell closes duplicates. The cost charges backward driving and gear
changes, the heuristic is the obstacle-aware distance of a point robot. Whenever a node is close
enough, the collision-free Reeds-Shepp curves to the goal are tried; a free one ends the path
exactly at the goal. The search goes on for at most ``refine_expansions`` while a cheaper
solution may still exist (the first curve found is often a detour).
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from behaviors.planning.errors import NoPathError
from behaviors.planning.occupancy import Footprint, OccupancyGrid
from behaviors.planning.pose import Pose
from behaviors.planning.reeds_shepp import (
    STRAIGHT,
    ReedsSheppPath,
    Samples,
    Segment,
    reeds_shepp_paths,
    sample,
)

FloatArray = npt.NDArray[np.float64]

__all__ = ["SearchParameters", "search"]


@dataclass(frozen=True, slots=True)
class SearchParameters:
    """Resolution, motion primitives and costs of the search (SI units)."""

    radius: float = 5.0
    step: float = 1.2
    steer_levels: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
    cell: float = 0.5
    heading_bins: int = 72
    reverse_factor: float = 1.5
    cusp_penalty: float = 4.0
    steer_change_penalty: float = 0.5
    sample_step: float = 0.15
    coarse_step: float = 0.6
    max_expansions: int = 3000
    analytic_range: float = 25.0
    analytic_every: int = 5
    analytic_candidates: int = 4
    refine_expansions: int = 80
    final_straights: tuple[float, ...] = (2.0, 1.0)
    final_straight_penalty: float = 1.0
    min_leg: float = 1.0
    short_leg_penalty: float = 6.0


@dataclass(frozen=True, slots=True, eq=False)
class _Primitives:
    """Arc samples in the frame of the node they start from: ``(p, k)`` arrays, end at column -1."""

    dx: FloatArray
    dy: FloatArray
    dh: FloatArray
    curvature: FloatArray
    direction: FloatArray

    @staticmethod
    def of(p: SearchParameters) -> _Primitives:
        n = max(1, math.ceil(p.step / p.sample_step))
        s = np.linspace(0.0, p.step, n + 1)[1:]
        rows: list[tuple[FloatArray, FloatArray, FloatArray, float, float]] = []
        for direction in (1.0, -1.0):
            for level in p.steer_levels:
                k = level / p.radius
                d = direction * s
                if k == 0.0:
                    rows.append((d, np.zeros(n), np.zeros(n), k, direction))
                else:
                    h = k * d
                    rows.append((np.sin(h) / k, (1.0 - np.cos(h)) / k, h, k, direction))
        return _Primitives(
            np.array([r[0] for r in rows]),
            np.array([r[1] for r in rows]),
            np.array([r[2] for r in rows]),
            np.array([r[3] for r in rows]),
            np.array([r[4] for r in rows]),
        )


def _distance_field(grid: OccupancyGrid, goal: Pose, cell: float) -> tuple[FloatArray, int]:
    """Shortest 8-connected distance (m) of a point robot to the goal on a coarse raster.

    A coarse cell is passable if any of its fine cells is free, so the estimate never exceeds the
    true distance of the rear axle.
    """
    factor = max(1, round(cell / grid.resolution))
    ny, nx = grid.blocked.shape
    cy, cx = math.ceil(ny / factor), math.ceil(nx / factor)
    padded = np.ones((cy * factor, cx * factor), dtype=bool)
    padded[:ny, :nx] = grid.blocked
    blocked: npt.NDArray[np.bool_] = np.asarray(padded.reshape(cy, factor, cx, factor).all(axis=(1, 3)))
    size = grid.resolution * factor
    dist = np.full((cy, cx), np.inf)
    gr = int((goal.y - grid.y0) / size)
    gc = int((goal.x - grid.x0) / size)
    if 0 <= gr < cy and 0 <= gc < cx:
        dist[gr, gc] = 0.0
        blocked[gr, gc] = False
    moves = [(dr, dc, size * math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    big = np.full((cy + 2, cx + 2), np.inf)
    for _ in range(4 * (cy + cx)):
        big[1:-1, 1:-1] = dist
        relaxed = dist.copy()
        for dr, dc, w in moves:
            np.minimum(relaxed, big[1 + dr : 1 + dr + cy, 1 + dc : 1 + dc + cx] + w, out=relaxed)
        relaxed[blocked] = np.inf
        if np.array_equal(relaxed, dist):
            break
        dist = relaxed
    return dist, factor


@dataclass(slots=True)
class _Node:
    x: float
    y: float
    heading: float
    g: float
    parent: int
    primitive: int
    direction: float
    curvature: float


def search(
    start: Pose,
    goal: Pose,
    grid: OccupancyGrid,
    footprint: Footprint,
    parameters: SearchParameters = SearchParameters(),
    initial_direction: int = 0,
    deadline: float = math.inf,
) -> Samples:
    """A feasible, collision-free path of rear-axle poses from ``start`` exactly to ``goal``.

    ``initial_direction`` (+1, -1 or 0) is how the vehicle moves now: leaving in the other
    direction costs a gear change. At ``deadline`` (`time.perf_counter` seconds) the search
    stops with the best solution so far.

    Raises
    ------
    NoPathError
        If the goal pose collides or the search exhausts its expansions or its time; names both
        poses.
    """
    p = parameters
    if grid.collides(footprint, np.array([goal.x]), np.array([goal.y]), np.array([goal.heading]))[0]:
        raise NoPathError(start, goal, "the goal pose is blocked")
    prims = _Primitives.of(p)
    field, factor = _distance_field(grid, goal, p.cell)
    size = grid.resolution * factor

    def heuristic(x: float, y: float) -> float:
        r, c = int((y - grid.y0) / size), int((x - grid.x0) / size)
        if not (0 <= r < field.shape[0] and 0 <= c < field.shape[1]):
            return math.inf
        return max(float(field[r, c]), math.hypot(goal.x - x, goal.y - y))

    def key(x: float, y: float, h: float) -> tuple[int, int, int]:
        b = round(h / (2.0 * math.pi) * p.heading_bins) % p.heading_bins
        return math.floor(x / p.cell), math.floor(y / p.cell), b

    nodes = [_Node(start.x, start.y, start.heading, 0.0, -1, -1, float(initial_direction), 0.0)]
    best: dict[tuple[int, int, int], float] = {key(start.x, start.y, start.heading): 0.0}
    closed: set[tuple[int, int, int]] = set()
    heap: list[tuple[float, int]] = [(heuristic(start.x, start.y), 0)]
    expansions = 0
    found: tuple[float, int, tuple[ReedsSheppPath, Samples]] | None = None
    found_at = 0
    timed_out = False
    while heap and expansions < p.max_expansions:
        f, index = heapq.heappop(heap)
        if found is not None and (f >= found[0] or expansions - found_at >= p.refine_expansions):
            break
        if expansions % 16 == 0 and time.perf_counter() > deadline:
            timed_out = True
            break
        node = nodes[index]
        k = key(node.x, node.y, node.heading)
        if k in closed:
            continue
        closed.add(k)
        near = math.hypot(goal.x - node.x, goal.y - node.y) <= p.analytic_range
        if near and (expansions % p.analytic_every == 0 or index == 0):
            shot = _analytic(node, goal, grid, footprint, p)
            if shot is not None and (found is None or node.g + shot[0] < found[0]):
                if found is None:
                    found_at = expansions
                found = (node.g + shot[0], index, (shot[1], shot[2]))
        expansions += 1
        c, s = math.cos(node.heading), math.sin(node.heading)
        wx = node.x + c * prims.dx - s * prims.dy
        wy = node.y + s * prims.dx + c * prims.dy
        wh = node.heading + prims.dh
        hit = grid.collides(footprint, wx.ravel(), wy.ravel(), wh.ravel()).reshape(wx.shape).any(axis=1)
        for j in np.nonzero(~hit)[0]:
            x, y, h = float(wx[j, -1]), float(wy[j, -1]), float(wh[j, -1])
            kj = key(x, y, h)
            if kj in closed:
                continue
            direction = float(prims.direction[j])
            curvature = float(prims.curvature[j])
            g = node.g + p.step * (p.reverse_factor if direction < 0 else 1.0)
            if node.direction != 0.0 and direction != node.direction:
                g += p.cusp_penalty
            g += p.steer_change_penalty * abs(curvature - node.curvature) * p.radius
            if g >= best.get(kj, math.inf):
                continue
            estimate = heuristic(x, y)
            if not math.isfinite(estimate):
                continue
            best[kj] = g
            nodes.append(_Node(x, y, h, g, index, int(j), direction, curvature))
            heapq.heappush(heap, (g + estimate, len(nodes) - 1))
    if found is not None:
        return _assemble(nodes, found[1], found[2], prims)
    if timed_out:
        reason = "out of planning time"
    elif not heap:
        reason = "search space exhausted"
    else:
        reason = f"no path within {p.max_expansions} expansions"
    raise NoPathError(start, goal, reason)


def _approaches(node: _Node, goal: Pose, p: SearchParameters) -> list[tuple[float, ReedsSheppPath]]:
    """Reeds-Shepp curves to the goal, each with its cost, preferring a straight final approach.

    A curve may end with a straight of each of ``final_straights`` metres, forward or backward:
    the tracking controller settles on a straight, so a path that ends turning is charged
    ``final_straight_penalty`` per metre of straight it lacks. A stretch between gear changes
    shorter than ``min_leg`` is hard to track (stop, shift, creep a few centimetres): each costs
    ``short_leg_penalty``.
    """
    here = Pose(node.x, node.y, node.heading)
    longest = max(p.final_straights, default=0.0)
    found: list[tuple[float, ReedsSheppPath]] = []
    for straight in (*p.final_straights, 0.0):
        for direction in (1.0, -1.0) if straight > 0 else (1.0,):
            entry = goal.ahead(-direction * straight)
            tail = (Segment(STRAIGHT, direction * straight),) if straight > 0 else ()
            for path in reeds_shepp_paths(here, entry, p.radius):
                full = ReedsSheppPath(path.segments + tail, p.radius)
                cost = full.cost(p.reverse_factor, p.cusp_penalty)
                cost += p.short_leg_penalty * sum(1 for leg in full.legs() if leg < p.min_leg)
                if node.direction != 0.0 and full.segments and full.segments[0].direction != node.direction:
                    cost += p.cusp_penalty
                found.append((cost + p.final_straight_penalty * (longest - straight), full))
    found.sort(key=lambda item: item[0])
    return found


def _analytic(
    node: _Node, goal: Pose, grid: OccupancyGrid, footprint: Footprint, p: SearchParameters
) -> tuple[float, ReedsSheppPath, Samples] | None:
    """The cheapest collision-free Reeds-Shepp curve from ``node`` to the goal with its cost, if any."""
    here = Pose(node.x, node.y, node.heading)
    for cost, path in _approaches(node, goal, p)[: p.analytic_candidates]:
        coarse = sample(path, here, p.coarse_step)
        if grid.collides(footprint, coarse.x, coarse.y, coarse.heading).any():
            continue
        samples = sample(path, here, p.sample_step)
        if not grid.collides(footprint, samples.x, samples.y, samples.heading).any():
            return cost, path, samples
    return None


def _assemble(
    nodes: list[_Node], index: int, shot: tuple[ReedsSheppPath, Samples], prims: _Primitives
) -> Samples:
    chain: list[_Node] = []
    i = index
    while i >= 0:
        chain.append(nodes[i])
        i = nodes[i].parent
    chain.reverse()
    root = chain[0]
    first_direction = chain[1].direction if len(chain) > 1 else float(shot[1].direction[0])
    xs: list[FloatArray] = [np.array([root.x])]
    ys: list[FloatArray] = [np.array([root.y])]
    hs: list[FloatArray] = [np.array([root.heading])]
    ds: list[FloatArray] = [np.array([first_direction])]
    ks: list[FloatArray] = [np.array([chain[1].curvature if len(chain) > 1 else shot[1].curvature[0]])]
    for parent, child in itertools.pairwise(chain):
        j = child.primitive
        c, s = math.cos(parent.heading), math.sin(parent.heading)
        xs.append(parent.x + c * prims.dx[j] - s * prims.dy[j])
        ys.append(parent.y + s * prims.dx[j] + c * prims.dy[j])
        hs.append(parent.heading + prims.dh[j])
        ds.append(np.full(prims.dx.shape[1], child.direction))
        ks.append(np.full(prims.dx.shape[1], child.curvature))
    tail = shot[1]
    xs.append(tail.x[1:])
    ys.append(tail.y[1:])
    hs.append(tail.heading[1:])
    ds.append(tail.direction[1:])
    ks.append(tail.curvature[1:])
    return Samples(
        np.concatenate(xs), np.concatenate(ys), np.concatenate(hs), np.concatenate(ds), np.concatenate(ks)
    )
