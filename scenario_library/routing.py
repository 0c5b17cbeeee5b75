"""Routing over lanelets with lane-change edges, and how many lane changes the route still needs.

The route is a cheapest path (Dijkstra on the cost-to-go from the goal) where following a
lanelet costs its length and changing into a same-direction neighbour costs a fixed penalty. Around
the route lies its *corridor*: the route's lanelets and every lanelet side by side with them. For
each corridor lanelet the route tells how many lane changes are still needed to reach the goal
(``n_LCNeeded`` of the paper's cost) and the distance from the lanelet's start within which they
are possible: the lane can be followed that far before the route is lost (Fig. 6:
``FollowEgoLane`` ends there).
"""

from __future__ import annotations

import heapq
import math
from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal, Protocol

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commonroad.model import (
    Circle,
    LaneletSet,
    PlanningProblem,
    Polygon,
    Rectangle,
    ShapeGroup,
    State,
)
from scenario_library.errors import ScenarioLibraryError
from scenario_library.geometry import headings_at
from scenario_library.network import RoadNetwork

__all__ = [
    "DEFAULT_LANE_CHANGE_COST",
    "GOAL_ACCESS_DISTANCE",
    "OPEN_GOAL_HORIZON",
    "LaneGraph",
    "LaneStatus",
    "NoRouteError",
    "Route",
    "RoutingError",
    "Transition",
    "access_route",
    "goal_lanelets",
    "plan_route",
    "route_for_problem",
    "start_lanelets",
]

DEFAULT_LANE_CHANGE_COST = 50.0
"""Cost (m of driving) of one lane change in the route search."""

OPEN_GOAL_HORIZON = 2000.0
"""How far (m) a route follows the lane when the goal has no position."""

GOAL_ACCESS_DISTANCE = 60.0
"""An off-road goal (a parking spot) is reached from the closest drivable lanelet this near (m)."""

Transition = Literal["start", "follow", "left", "right"]
"""How the route enters a lanelet: at the start, from its predecessor, or by a lane change."""


class LaneGraph(Protocol):
    """What routing needs of a road network; `RoadNetwork` has it, tests may fake it."""

    @property
    def ids(self) -> tuple[int, ...]: ...

    def successors(self, lanelet_id: int) -> tuple[int, ...]: ...

    def predecessors(self, lanelet_id: int) -> tuple[int, ...]: ...

    def left(self, lanelet_id: int) -> int | None: ...

    def right(self, lanelet_id: int) -> int | None: ...

    def length(self, lanelet_id: int) -> float: ...

    def is_drivable(self, lanelet_id: int) -> bool: ...


class RoutingError(ScenarioLibraryError, ValueError):
    """A route request that cannot be answered (bad start or goal)."""


class NoRouteError(RoutingError):
    """No sequence of lanelets and lane changes leads from the start to the goal."""

    def __init__(self, start: Iterable[int], goal: Iterable[int], detail: str = "") -> None:
        self.start = tuple(sorted(set(start)))
        self.goal = tuple(sorted(set(goal)))
        suffix = f" ({detail})" if detail else ""
        super().__init__(
            f"no route from lanelet(s) {list(self.start)} to goal lanelet(s) {list(self.goal)}" + suffix
        )


@dataclass(frozen=True, slots=True)
class LaneStatus:
    """What the route means for one lanelet of its corridor.

    ``lane_changes`` is the number of lane changes still needed from this lanelet to reach the goal,
    ``direction`` the side of the next one (``None`` when none is needed; it may be due only after
    a turn further on: a change here helps only where the neighbour needs fewer), and ``distance_left`` the
    length (m, from the lanelet's start) along which this lane can be followed on the route (its
    *stretch*); with no change needed, the distance to the end of the route. ``next_lanelet`` is
    the successor along which that distance runs (``None`` where it ends).

    ``stretch_lane_changes`` of the changes must be done within ``distance_left``: they lead to
    ``stretch_exit``, the lanelet beside the stretch's last one on which the route goes on, whose
    start lies ``exit_offset`` metres after this lanelet's start. ``on_route`` marks the route's
    own lanelets.
    """

    lanelet_id: int
    lane_changes: int
    direction: Literal["left", "right"] | None
    distance_left: float
    on_route: bool
    next_lanelet: int | None = None
    stretch_lane_changes: int = 0
    stretch_exit: int | None = None
    exit_offset: float = 0.0


@dataclass(frozen=True, slots=True)
class Route:
    """A route: lanelet sequence with its transitions, and the status of every corridor lanelet.

    Examples
    --------
    >>> from scenario_library.commonroad.model import Lanelet
    >>> right = Lanelet(1, [[0, 0], [100, 0]], [[0, -3.5], [100, -3.5]], adjacent_left=2,
    ...                 adjacent_left_same_direction=True)
    >>> left = Lanelet(2, [[0, 3.5], [100, 3.5]], [[0, 0], [100, 0]], adjacent_right=1,
    ...                adjacent_right_same_direction=True, successors=(3,))
    >>> turn = Lanelet(3, [[100, 3.5], [150, 3.5]], [[100, 0], [150, 0]], predecessors=(2,))
    >>> route = plan_route(RoadNetwork({1: right, 2: left, 3: turn}), [1], [3])
    >>> route.lanelet_ids, route.transitions
    ((1, 2, 3), ('start', 'left', 'follow'))
    >>> route.lane_changes_needed(1), route.distance_left(1, s=30.0)
    (1, 70.0)
    """

    lanelet_ids: tuple[int, ...]
    transitions: tuple[Transition, ...]
    goal_lanelet_ids: frozenset[int]
    lanes: Mapping[int, LaneStatus] = field(compare=False)

    @property
    def start(self) -> int:
        """The lanelet the route starts on."""
        return self.lanelet_ids[0]

    @property
    def end(self) -> int:
        """The goal lanelet the route ends on."""
        return self.lanelet_ids[-1]

    @property
    def lane_change_count(self) -> int:
        """How many lane changes the route itself contains."""
        return sum(1 for t in self.transitions if t in ("left", "right"))

    def __contains__(self, lanelet_id: object) -> bool:
        return lanelet_id in self.lanes

    def on_route(self, lanelet_id: int) -> bool:
        """Whether the lanelet is one of the route's own lanelets."""
        status = self.lanes.get(lanelet_id)
        return status is not None and status.on_route

    def status(self, lanelet_id: int) -> LaneStatus:
        """The corridor status of a lanelet; `RoutingError` if it is off the route's corridor."""
        try:
            return self.lanes[lanelet_id]
        except KeyError:
            raise RoutingError(
                f"lanelet {lanelet_id} is not on the route {list(self.lanelet_ids)} or beside it"
            ) from None

    def lane_changes_needed(self, lanelet_id: int) -> int:
        """Lane changes still needed from this lanelet to the goal."""
        return self.status(lanelet_id).lane_changes

    def lane_changes_due(self, lanelet_id: int, s: float = 0.0, horizon: float = math.inf) -> int:
        """Lane changes that must be done within ``horizon`` metres from arc length ``s``.

        This is the paper's ``n_LCNeeded`` for a corridor of length ``horizon``: at point E the
        ``FollowEgoLane`` corridor ends where its lane change is due (1), while the
        ``ChangeLaneRight`` corridor ends before the changes needed after the next turn (0).
        """
        due, offset, here = 0, -s, lanelet_id
        seen: set[int] = set()
        while here not in seen:
            seen.add(here)
            status = self.status(here)
            if offset + status.distance_left > horizon + 1e-9:
                break
            due += status.stretch_lane_changes
            if status.stretch_exit is None:
                break
            offset += status.exit_offset
            here = status.stretch_exit
        return due

    def distance_left(self, lanelet_id: int, s: float = 0.0) -> float:
        """Distance (m) from arc length ``s`` on the lanelet in which lane changes are possible."""
        return max(0.0, self.status(lanelet_id).distance_left - s)


# --- search ---------------------------------------------------------------------------------


def _reverse_lane_changes(graph: LaneGraph) -> dict[int, list[tuple[int, str]]]:
    """For each lanelet, the lanelets that change into it and the side they change to."""
    into: dict[int, list[tuple[int, str]]] = {lid: [] for lid in graph.ids}
    for lid in graph.ids:
        for side, target in (("left", graph.left(lid)), ("right", graph.right(lid))):
            if target is not None and target in into:
                into[target].append((lid, side))
    return into


def _cost_to_go(graph: LaneGraph, goals: frozenset[int], lane_change_cost: float) -> dict[int, float]:
    """Dijkstra backwards from the goal lanelets: cost from each lanelet's start to reach a goal."""
    into = _reverse_lane_changes(graph)
    cost: dict[int, float] = {}
    heap = [(0.0, g) for g in sorted(goals)]
    heapq.heapify(heap)
    while heap:
        c, lid = heapq.heappop(heap)
        if lid in cost:
            continue
        cost[lid] = c
        for pred in graph.predecessors(lid):
            if pred not in cost and graph.is_drivable(pred):
                heapq.heappush(heap, (c + graph.length(pred), pred))
        for source, _side in into.get(lid, ()):
            if source not in cost and graph.is_drivable(source):
                heapq.heappush(heap, (c + lane_change_cost, source))
    return cost


def _options(graph: LaneGraph, lid: int) -> list[tuple[int, Transition]]:
    options: list[tuple[int, Transition]] = [(s, "follow") for s in graph.successors(lid)]
    left, right = graph.left(lid), graph.right(lid)
    if left is not None:
        options.append((left, "left"))
    if right is not None:
        options.append((right, "right"))
    return options


def _walk(
    graph: LaneGraph,
    start: int,
    cost: Mapping[int, float],
    goals: frozenset[int],
    lane_change_cost: float,
) -> tuple[list[int], list[Transition]]:
    ids: list[int] = [start]
    transitions: list[Transition] = ["start"]
    seen = {start}
    while ids[-1] not in goals:
        here = ids[-1]
        # Cheapest continuation; on a tie (to the micrometre) following beats changing lanes.
        candidates = [
            (
                round((graph.length(here) if how == "follow" else lane_change_cost) + cost[nxt], 6),
                how != "follow",
                rank,
                nxt,
                how,
            )
            for rank, (nxt, how) in enumerate(_options(graph, here))
            if nxt in cost and nxt not in seen
        ]
        if not candidates:
            raise NoRouteError([start], goals, f"stuck at lanelet {here}")
        *_, nxt, how = min(candidates)
        ids.append(nxt)
        transitions.append(how)
        seen.add(nxt)
    return ids, transitions


def _corridor(graph: LaneGraph, route: Iterable[int]) -> set[int]:
    corridor: set[int] = set()
    for lid in route:
        queue = deque([lid])
        while queue:
            here = queue.popleft()
            if here in corridor:
                continue
            corridor.add(here)
            for side in (graph.left(here), graph.right(here)):
                if side is not None and side not in corridor and graph.is_drivable(side):
                    queue.append(side)
    return corridor


def _lane_changes(graph: LaneGraph, corridor: set[int], goals: frozenset[int]) -> dict[int, int]:
    """0-1 breadth-first search backwards in the corridor: following is free, a change costs 1."""
    into = _reverse_lane_changes(graph)
    best: dict[int, int] = {}
    queue: deque[tuple[int, int]] = deque((0, g) for g in goals if g in corridor)
    while queue:
        n, lid = queue.popleft()
        if lid in best and best[lid] <= n:
            continue
        best[lid] = n
        for pred in graph.predecessors(lid):
            if pred in corridor and best.get(pred, math.inf) > n:
                queue.appendleft((n, pred))
        for source, _side in into.get(lid, ()):
            if source in corridor and best.get(source, math.inf) > n + 1:
                queue.append((n + 1, source))
    return best


def _statuses(graph: LaneGraph, route_ids: list[int], goals: frozenset[int]) -> dict[int, LaneStatus]:
    corridor = _corridor(graph, route_ids)
    needed = _lane_changes(graph, corridor, goals)
    on_route = set(route_ids)
    distance: dict[int, float] = {}
    direction: dict[int, Literal["left", "right"] | None] = {}
    tails: dict[int, int | None] = {}

    def same_level(lid: int) -> list[int]:
        if lid in goals:
            return []
        return [s for s in graph.successors(lid) if s in needed and needed[s] == needed[lid]]

    def resolve(root: int) -> None:
        # Iterative depth-first evaluation of the follow chains (no recursion limit on long roads).
        stack: list[tuple[int, bool]] = [(root, False)]
        active: set[int] = set()
        while stack:
            lid, expanded = stack.pop()
            if lid in distance:
                continue
            nexts = same_level(lid)
            if not expanded:
                active.add(lid)
                stack.append((lid, True))
                stack.extend((s, False) for s in nexts if s not in distance and s not in active)
                continue
            active.discard(lid)
            done = [s for s in nexts if s in distance]
            if done:
                tail = max(done, key=lambda s: distance[s])
                distance[lid] = graph.length(lid) + distance[tail]
                direction[lid] = direction[tail]
                tails[lid] = tail
            else:
                distance[lid] = graph.length(lid)
                direction[lid] = _change_side(graph, lid, needed)
                tails[lid] = None

    for lid in sorted(needed):
        resolve(lid)
    statuses: dict[int, LaneStatus] = {}
    for lid in sorted(needed):
        end = lid
        while (tail := tails[end]) is not None:
            end = tail
        exit_id = None if end in goals else _stretch_exit(graph, end, needed, tails, goals)
        statuses[lid] = LaneStatus(
            lanelet_id=lid,
            lane_changes=needed[lid],
            direction=direction[lid] if needed[lid] else None,
            distance_left=distance[lid],
            on_route=lid in on_route,
            next_lanelet=tails[lid],
            stretch_lane_changes=needed[lid] - (0 if exit_id is None else needed[exit_id]),
            stretch_exit=exit_id,
            exit_offset=distance[lid] - graph.length(end),
        )
    return statuses


def _stretch_exit(
    graph: LaneGraph,
    end: int,
    needed: Mapping[int, int],
    tails: Mapping[int, int | None],
    goals: frozenset[int],
) -> int | None:
    """The nearest lanelet beside ``end`` from which the route goes on (or which is a goal)."""
    candidates: list[tuple[int, int, int]] = []
    for step in (graph.left, graph.right):
        here: int | None = step(end)
        distance = 1
        while here is not None and here in needed and distance < 16:
            if tails[here] is not None or here in goals:
                candidates.append((distance, needed[here], here))
            here = step(here)
            distance += 1
    if not candidates:
        return None
    return min(candidates)[2]


def _change_side(graph: LaneGraph, lid: int, needed: Mapping[int, int]) -> Literal["left", "right"] | None:
    target = needed[lid] - 1
    left, right = graph.left(lid), graph.right(lid)
    if left is not None and needed.get(left) == target:
        return "left"
    if right is not None and needed.get(right) == target:
        return "right"
    return None


def _follow_open_end(graph: LaneGraph, start: int, horizon: float) -> frozenset[int]:
    """The lanelet reached by following the first successor ``horizon`` metres (open goals)."""
    here, travelled, seen = start, 0.0, {start}
    while travelled < horizon:
        nexts = [s for s in graph.successors(here) if s not in seen and graph.is_drivable(s)]
        if not nexts:
            break
        travelled += graph.length(here)
        here = nexts[0]
        seen.add(here)
    return frozenset({here})


def plan_route(
    graph: LaneGraph,
    start: Iterable[int],
    goal: Iterable[int],
    *,
    lane_change_cost: float = DEFAULT_LANE_CHANGE_COST,
) -> Route:
    """Cheapest route from one of the ``start`` lanelets to any ``goal`` lanelet.

    Raises
    ------
    NoRouteError
        If no goal lanelet can be reached from any start lanelet; names both.
    RoutingError
        If ``start`` or ``goal`` is empty or names lanelets the graph does not have.
    """
    starts = tuple(start)
    goals = frozenset(goal)
    known = set(graph.ids)
    if not starts or not goals:
        raise RoutingError(f"a route needs start and goal lanelets, got {starts} and {set(goals)}")
    unknown = [lid for lid in (*starts, *goals) if lid not in known]
    if unknown:
        raise RoutingError(f"route endpoints {unknown} are not lanelets of the road network")
    cost = _cost_to_go(graph, goals, lane_change_cost)
    reachable = [s for s in starts if s in cost]
    if not reachable:
        raise NoRouteError(starts, goals)
    first = min(reachable, key=lambda s: (cost[s], starts.index(s)))
    ids, transitions = _walk(graph, first, cost, goals, lane_change_cost)
    return Route(
        lanelet_ids=tuple(ids),
        transitions=tuple(transitions),
        goal_lanelet_ids=goals,
        lanes=MappingProxyType(_statuses(graph, ids, goals)),
    )


# --- planning problems ----------------------------------------------------------------------


def _shape_geometry(position: object) -> BaseGeometry | None:
    if isinstance(position, Rectangle | Circle | Polygon | ShapeGroup):
        return position.geometry()
    return None


def goal_lanelets(network: RoadNetwork, problem: PlanningProblem) -> frozenset[int] | None:
    """Lanelets that reach the problem's goal (any goal state); ``None`` for goals without position
    (or a problem without goal states, which real files have).

    Lanelet references are taken as they are. A goal shape maps to the drivable lanelets it
    overlaps; a shape off the road (a parking spot in a lot) maps to the closest drivable lanelet
    within `GOAL_ACCESS_DISTANCE`: the route ends there and the rest is driven unstructured.
    """
    found: set[int] = set()
    open_goal = False
    for state in problem.goal_states:
        position = state.position
        if isinstance(position, LaneletSet):
            found.update(position.lanelet_ids)
            continue
        if isinstance(position, np.ndarray):
            geometry: BaseGeometry | None = shapely.Point(position)
        else:
            geometry = _shape_geometry(position)
        if geometry is None:
            open_goal = True
            continue
        hits = [lid for lid in network.lanelets_intersecting(geometry) if network.is_drivable(lid)]
        if hits:
            found.update(hits)
            continue
        found.update(_access_lanelets(network, geometry, problem))
    if found:
        return frozenset(found)
    if open_goal or not problem.goal_states:
        return None
    raise RoutingError(
        f"planning problem {problem.planning_problem_id}: no drivable lanelet within "
        f"{GOAL_ACCESS_DISTANCE} m of the goal"
    )


def _access_lanelets(network: RoadNetwork, geometry: BaseGeometry, problem: PlanningProblem) -> list[int]:
    drivable = [lid for lid in network.ids if network.is_drivable(lid)]
    if not drivable:
        return []
    distances = shapely.distance(np.array([network.polygon(lid) for lid in drivable], dtype=object), geometry)
    nearest = float(np.min(distances))
    if nearest > GOAL_ACCESS_DISTANCE:
        return []
    return [lid for lid, dist in zip(drivable, distances, strict=True) if dist <= nearest + 1e-3]


def start_lanelets(network: RoadNetwork, state: State) -> tuple[int, ...]:
    """Candidate start lanelets for an initial state, best first.

    Lanelets containing the position whose direction is within 90 degrees of the state's orientation
    come first, closest center line first; with none, the closest lanelet.
    """
    point = state.point
    if point is None:
        raise RoutingError("the initial state has no exact position to start a route from")
    x, y = float(point[0]), float(point[1])
    heading = state.orientation if isinstance(state.orientation, float | int) else None
    inside = [lid for lid in network.lanelets_at(x, y) if network.is_drivable(lid)]
    ranked: list[tuple[float, int]] = []
    for lid in inside:
        s, d = network.project(lid, [[x, y]])
        score = abs(float(d[0]))
        if heading is not None:
            lane_heading = float(headings_at(network.center(lid), s[0]))
            diff = abs((heading - lane_heading + math.pi) % (2 * math.pi) - math.pi)
            score += diff + (1000.0 if diff > math.pi / 2 else 0.0)
        ranked.append((score, lid))
    if ranked:
        return tuple(lid for _, lid in sorted(ranked))
    return (network.locate(x, y, heading).lanelet_id,)


def access_route(
    network: RoadNetwork,
    problem: PlanningProblem,
    *,
    lane_change_cost: float = DEFAULT_LANE_CHANGE_COST,
) -> Route | None:
    """The route of a problem that starts on no drivable lanelet (parked in a garage or a lot), as
    a navigation system plans it: from the nearest drivable lanelet within `GOAL_ACCESS_DISTANCE`
    of the start from which the goal can be reached (the car is brought onto it unstructured);
    ``None`` if there is none.

    The nearest, not the cheapest: the cheapest start would be a lanelet further down the road,
    nearer the goal, and a heading in a lot says nothing of the road's direction.
    """
    point = problem.initial_state.point
    goals = goal_lanelets(network, problem)
    drivable = [lid for lid in network.ids if network.is_drivable(lid)]
    if point is None or not goals or not drivable:
        return None
    polygons = np.array([network.polygon(lid) for lid in drivable], dtype=object)
    distances = shapely.distance(polygons, shapely.Point(float(point[0]), float(point[1])))
    for index in np.argsort(distances, kind="stable"):
        if not distances[index] <= GOAL_ACCESS_DISTANCE:
            break
        try:
            return plan_route(network, (drivable[index],), goals, lane_change_cost=lane_change_cost)
        except NoRouteError:
            continue
    return None


def route_for_problem(
    network: RoadNetwork,
    problem: PlanningProblem,
    *,
    lane_change_cost: float = DEFAULT_LANE_CHANGE_COST,
) -> Route:
    """The route of a planning problem: from its initial state to its goal.

    A goal without any position is open: the route follows the lane for `OPEN_GOAL_HORIZON` metres.

    Raises
    ------
    NoRouteError
        If the goal cannot be reached from the initial state's lanelet.
    """
    starts = start_lanelets(network, problem.initial_state)
    goals = goal_lanelets(network, problem)
    if goals is None:
        goals = _follow_open_end(network, starts[0], OPEN_GOAL_HORIZON)
    try:
        return plan_route(network, starts, goals, lane_change_cost=lane_change_cost)
    except NoRouteError as error:
        raise NoRouteError(
            error.start, error.goal, f"planning problem {problem.planning_problem_id}"
        ) from None
