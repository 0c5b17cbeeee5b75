"""ChangeLane(direction) (paper III-C): change into the adjacent lane when the gap there is safe.

One class, instantiated once per direction. The gap conditions are the paper's minimum distances and
times to collision plus a speed-dependent braking distance, all symbolic: the test suite proves with
Z3 that they imply the RSS safe longitudinal distance to both the leader and the follower.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from arbitration import Condition
from behaviors import parameters as p
from behaviors.maneuvers import (
    ENTERING_MARGIN,
    CorridorBehavior,
    NoCorridorError,
    Side,
    holds,
    lane_change_open_end,
    lane_follow_open_end,
)
from behaviors.situation import (
    EGO_BETWEEN_LANES,
    EGO_ON_ROAD,
    EGO_VELOCITY,
    LANES,
    LEAD_DISTANCE,
    LEAD_PRESENT,
    LEAD_VELOCITY,
    ON_HIGHWAY,
    ON_ROUTE,
    SideLane,
)
from scenario_library.corridor import Corridor, follow_lane_corridor, lane_change_corridor
from scenario_library.network import LanePosition
from scenario_library.routing import Route
from scenario_library.world import World

__all__ = [
    "LANE_CHANGE_MIN_LENGTH",
    "LANE_CHANGE_TIME",
    "PULL_OUT_FRACTION",
    "PULL_OUT_STOP_GAP",
    "ChangeLane",
    "begun_or_between_lanes",
    "clears_lead",
    "room_to_pull_out",
    "safe_gap",
    "smooth_lane_change",
]


def safe_gap(lane: SideLane, *, headway_ahead: float | None = None) -> Condition:
    """The target lane has a gap the ego can change into (paper: d_min and TTC_min, ahead and behind).

    Besides the constant minimum gaps and TTCs, each gap must exceed a braking distance of the rear car
    minus that of the front car: ``d + T v_rear + v_rear^2 / (2 b) - v_front^2 / (2 b_front)``. Each
    side binds only when its object is there, and a TTC only when the rear car closes in (`situation`).
    ``headway_ahead`` is ``T`` ahead (default `T_GAP_AHEAD`). The parameters are read when the
    condition is built; conditions are immutable values, so graphs built with the same parameters
    share one per lane (cached by lane and parameter values).
    """
    headway = p.T_GAP_AHEAD if headway_ahead is None else headway_ahead
    return _safe_gap(lane, headway, _GapParameters.now())


@dataclass(frozen=True, slots=True)
class _GapParameters:
    d_min_ahead: float
    d_min_behind: float
    ttc_min_ahead: float
    ttc_min_behind: float
    t_gap_behind: float
    b_gap: float
    b_front: float

    @staticmethod
    def now() -> _GapParameters:
        return _GapParameters(
            p.D_MIN_AHEAD,
            p.D_MIN_BEHIND,
            p.TTC_MIN_AHEAD,
            p.TTC_MIN_BEHIND,
            p.T_GAP_BEHIND,
            p.B_GAP,
            p.B_FRONT,
        )


@functools.lru_cache(maxsize=64)
def _safe_gap(lane: SideLane, headway_ahead: float, g: _GapParameters) -> Condition:
    v = EGO_VELOCITY
    v_ahead, v_behind = lane.velocity_ahead, lane.velocity_behind
    braking_ahead = (
        g.d_min_ahead
        + headway_ahead * v
        + v * v * (1.0 / (2.0 * g.b_gap))
        - v_ahead * v_ahead * (1.0 / (2.0 * g.b_front))
    )
    braking_behind = (
        g.d_min_behind
        + g.t_gap_behind * v_behind
        + v_behind * v_behind * (1.0 / (2.0 * g.b_gap))
        - v * v * (1.0 / (2.0 * g.b_front))
    )
    ahead = (
        (lane.gap_ahead >= g.d_min_ahead)
        & lane.ahead_closing.implies(lane.ttc_ahead >= g.ttc_min_ahead)
        & (lane.gap_ahead >= braking_ahead)
    )
    behind = (
        (lane.gap_behind >= g.d_min_behind)
        & lane.behind_closing.implies(lane.ttc_behind >= g.ttc_min_behind)
        & (lane.gap_behind >= braking_behind)
    )
    return lane.available & lane.ahead_present.implies(ahead) & lane.behind_present.implies(behind)


LANE_CHANGE_TIME = 3.0
"""A lane change's reference line moves across over this long (s) at the ego's speed..."""
LANE_CHANGE_MIN_LENGTH = 25.0
"""...and never over less than this (m): at low speed a jump to the target lane's centre line makes
the pursuit steer so sharply that the car overshoots the lane."""


PULL_OUT_FRACTION = 0.6
"""Share of a lane change's length (`LANE_CHANGE_TIME` at the ego's speed, at least
`LANE_CHANGE_MIN_LENGTH`) the ego drives before its shape has cleared a car ahead in its own lane: the
smoothstep has moved 60 % of a 3.5 m lane, 2.1 m (two half widths of 1.8 m cars and a margin), at 0.57
of the length."""
PULL_OUT_STOP_GAP = 2.0
"""The bumper gap (m) the ego keeps when it stops behind a car (the ACC's standstill gap)."""


def room_to_pull_out() -> Condition:
    """The car ahead in the ego's lane leaves room for a lane change to clear it, even if it brakes.

    Where that car would stop braking at `B_FRONT` (the front car's braking of the gap conditions),
    less the ego's standstill gap, must lie beyond `PULL_OUT_FRACTION` of the change's length; else the
    ego, following it, stops half across the boundary (the ``lane_change_stuck`` regression).
    """
    return _room_to_pull_out(p.B_FRONT)


@functools.lru_cache(maxsize=8)
def _room_to_pull_out(b_front: float) -> Condition:
    room = LEAD_DISTANCE + LEAD_VELOCITY * LEAD_VELOCITY * (1.0 / (2.0 * b_front)) - PULL_OUT_STOP_GAP
    shortest = PULL_OUT_FRACTION * LANE_CHANGE_MIN_LENGTH
    per_speed = PULL_OUT_FRACTION * LANE_CHANGE_TIME
    return ~LEAD_PRESENT | ((room >= shortest) & (room >= EGO_VELOCITY * per_speed))


def begun_or_between_lanes(lane: SideLane) -> Condition:
    """ChangeLane's commitment: on the road, and either straddling the boundary or just begun (its
    signal on for at most `LANE_CHANGE_START`) with the gap kept to `T_GAP_AHEAD_KEEP`.

    Straddling alone is false on the ticks before the shape reaches the boundary, so a change started
    at the edge of its gap condition would be dropped and started again tick by tick (a found
    four-lane highway run flip-flopped so behind a stopped car)."""
    begun = (lane.signalled > 0.0) & (lane.signalled <= p.LANE_CHANGE_START)
    return EGO_ON_ROAD & (EGO_BETWEEN_LANES | (begun & safe_gap(lane, headway_ahead=p.T_GAP_AHEAD_KEEP)))


def clears_lead(world: World, reference: np.ndarray) -> bool:
    """Whether the ego, driving ``reference``, gets its shape past the car ahead in its lane before it
    would have to stop behind it (that car braking at `B_FRONT`); true without such a car.

    The ego must stop `PULL_OUT_STOP_GAP` short of where the car stops; the reference's offset from
    the car's centre line there must exceed the two half widths and `ENTERING_MARGIN`.
    """
    lead = world.lead
    if lead is None or len(reference) < 2:
        return True
    try:
        index = world.objects.index_of(lead.object_id)
    except (KeyError, ValueError):
        return True
    objects, ego = world.objects, world.ego
    heading = float(objects.heading[index])
    along, across = (
        np.array([np.cos(heading), np.sin(heading)]),
        np.array([-np.sin(heading), np.cos(heading)]),
    )
    centre = np.array([float(objects.x[index]), float(objects.y[index])])
    needed = 0.5 * (ego.width + float(objects.width[index])) + ENTERING_MARGIN
    if abs(float((np.array([ego.x, ego.y]) - centre) @ across)) >= needed:
        return True
    speed = max(float(lead.velocity), 0.0)
    room = lead.distance + speed * speed / (2.0 * p.B_FRONT) - PULL_OUT_STOP_GAP
    if room <= 0.0:
        return False
    here = np.array([ego.x, ego.y]) - centre
    relative = reference - centre
    longitudinal, lateral = relative @ along, relative @ across
    # From the ego on: the line's points behind it (its first point lies on the target lane) are past.
    start = float(here @ along)
    ahead = np.flatnonzero(longitudinal > start)
    longitudinal = np.concatenate([[start], longitudinal[ahead]])
    lateral = np.concatenate([[float(here @ across)], lateral[ahead]])
    turning = np.flatnonzero(np.diff(longitudinal) <= 0.0)
    end = int(turning[0]) + 1 if len(turning) else len(longitudinal)
    there = start + room
    if end < 2 or longitudinal[end - 1] < there:
        return True  # the line bends away from the car's heading before there: nothing to judge by
    return bool(abs(float(np.interp(there, longitudinal[:end], lateral[:end]))) >= needed)


def smooth_lane_change(world: World, corridor: Corridor) -> Corridor:
    """The lane-change corridor with its reference line blended from the ego's position onto the
    target lane's centre line (a smoothstep over `LANE_CHANGE_TIME` or `LANE_CHANGE_MIN_LENGTH`)."""
    reference = corridor.reference
    if len(reference) < 2:
        return corridor
    ego = world.ego
    offset = np.array([ego.x, ego.y]) - reference[0]
    length = max(LANE_CHANGE_TIME * max(ego.velocity, 0.0), LANE_CHANGE_MIN_LENGTH)
    where, route = world.lane_position, world.route
    if where is not None and route is not None and where.lanelet_id in route:
        # Across before the last point where the change is possible, however little room is left.
        left = route.distance_left(where.lanelet_id, where.s)
        if route.lane_changes_needed(where.lanelet_id) > 0 and left > 0.0:
            length = min(length, max(left - 2.0, 5.0))
    t = np.clip(corridor.stations / length, 0.0, 1.0)
    keep = 1.0 - t * t * (3.0 - 2.0 * t)
    keep[0] = 0.0  # the line still starts on the target lane: the cost reads the lane it ends in there
    blended = reference + keep[:, None] * offset[None, :]
    if np.any(np.hypot(*np.diff(blended, axis=0).T) <= 1e-9):
        return corridor
    return replace(corridor, reference=blended)


class ChangeLane(CorridorBehavior):
    """Change lanes to ``direction`` where the adjacent lane is available with safe gaps (paper III-C).

    Whether the change pays is URBAN_DRIVING's cost, where the route enters (``n_LCNeeded``): a change
    the route needs, or overtaking a slow leader, not a change away from the route.

    Not invocable where the car ahead in the ego's lane leaves no room to pull out past it
    (`room_to_pull_out`). Committed from its start (`begun_or_between_lanes`) until the full ego shape is
    within one lane again: the target lane
    (done) or the starting lane (aborted: the command then steers back) when the change cannot complete,
    because the gap closes or because the car ahead slows so that the ego would have to stop behind it
    before it has cleared it (`clears_lead`, then the abort holds until the ego is back in its lane).
    """

    def __init__(
        self,
        direction: Side,
        name: str | None = None,
        *,
        invocation: Condition | None = None,
        commitment: Condition | None = None,
    ) -> None:
        self.direction: Side = direction
        lane = LANES[direction]
        if invocation is None:
            invocation = ON_ROUTE & ~ON_HIGHWAY & safe_gap(lane) & room_to_pull_out()
        super().__init__(
            name or f"ChangeLane{direction.capitalize()}",
            invocation=invocation,
            commitment=begun_or_between_lanes(lane) if commitment is None else commitment,
        )
        self.variant_name = f"change_{direction}"
        self._safe_gap = safe_gap(lane, headway_ahead=p.T_GAP_AHEAD_KEEP)
        self._start: int | None = None
        self._blocked = False

    def aborting(self, world: World) -> bool:
        """Whether the change must be aborted: its centre is still in the starting lane and the gap
        closed, or the car ahead blocks it (see `clears_lead`)."""
        return (
            self._start is not None
            and world.ego_lanelet == self._start
            and (self._blocked or not holds(self._safe_gap, world))
        )

    def crossed(self, world: World) -> bool:
        """Whether the ego's centre has left the starting lane: the change is then completed."""
        return self._start is not None and world.ego_lanelet not in (None, self._start)

    def key(self, world: World) -> tuple[object, ...]:
        return (
            world.ego_lanelet,
            id(world.route),
            self.aborting(world),
            self.crossed(world),
            self.continues(world),
        )

    def open_end(self, world: World, corridor: Corridor) -> bool:
        # Back in the starting lane the car may stop where that lane's change point is; across the
        # boundary it must not, or it would stand there straddling both lanes, committed for good.
        if self.aborting(world):
            return lane_follow_open_end(world, corridor)
        return lane_change_open_end(world, corridor)

    def continues(self, world: World) -> bool:
        """Whether, across the boundary, the route needs the next change to the same side so soon
        (within `D_MAX_LANE_CHANGE`) that the car must go on into the next lane without settling: handing
        over to another behavior only once the full shape is within the lane would come too late."""
        where, route = world.lane_position, world.route
        if not self.crossed(world) or where is None or route is None or where.lanelet_id not in route:
            return False
        beside = world.network.neighbour(where.lanelet_id, self.direction)
        if beside is None or beside not in route or not world.network.is_drivable(beside):
            return False
        helps = route.lane_changes_needed(beside) < route.lane_changes_needed(where.lanelet_id)
        return helps and route.distance_left(where.lanelet_id, where.s) < p.D_MAX_LANE_CHANGE

    def corridor(self, world: World) -> Corridor:
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        if self.aborting(world) or (self.crossed(world) and not self.continues(world)):
            # Back to the middle of the starting lane, or on into the middle of the target lane.
            route = world.route if world.route is not None and where.lanelet_id in world.route else None
            return follow_lane_corridor(
                world.network, where, route, horizon=p.CORRIDOR_HORIZON, default_speed=self.default_speed
            )
        return self.change_corridor(world, where, world.route, p.D_MAX_LANE_CHANGE)

    def change_corridor(
        self, world: World, where: LanePosition, route: Route | None, d_max_lane_change: float
    ) -> Corridor:
        """The smoothed corridor from ``where`` into the adjacent lane, along ``route`` if given."""
        return smooth_lane_change(
            world,
            lane_change_corridor(
                world.network,
                where,
                self.direction,
                route,
                d_max_lane_change=d_max_lane_change,
                horizon=p.CORRIDOR_HORIZON,
                default_speed=self.default_speed,
            ),
        )

    def command(self, context: World) -> Any:
        if self._start is not None and not holds(EGO_BETWEEN_LANES, context):
            self._start = context.ego_lanelet  # one change is done; a next one starts from here
            self._blocked = False
        built = self._built
        if (
            not self._blocked
            and self._start is not None
            and context.ego_lanelet == self._start
            and built is not None
            and built.command.variant.is_lane_change
        ):
            self._blocked = not clears_lead(context, built.command.reference)
        return super().command(context)

    def gain_control(self, context: Any) -> None:
        self._start = context.ego_lanelet if isinstance(context, World) else None
        self._blocked = False

    def lose_control(self, context: Any) -> None:
        super().lose_control(context)
        self._start = None
        self._blocked = False
