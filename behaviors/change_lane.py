"""ChangeLane(direction) (paper III-C): change into the adjacent lane when the gap there is safe.

One class, instantiated once per direction. The gap conditions are the paper's minimum distances and
times to collision plus a speed-dependent braking distance, all symbolic: the test suite proves with
Z3 that they imply the RSS safe longitudinal distance to both the leader and the follower.
"""

from __future__ import annotations

from typing import Any

from arbitration import Condition
from behaviors import parameters as p
from behaviors.maneuvers import (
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
    ON_HIGHWAY,
    ON_ROUTE,
    SideLane,
)
from scenario_library.corridor import Corridor, follow_lane_corridor, lane_change_corridor
from scenario_library.world import World

__all__ = [
    "ChangeLane",
    "safe_gap",
]


def safe_gap(lane: SideLane, *, headway_ahead: float = p.T_GAP_AHEAD) -> Condition:
    """The target lane has a gap the ego can change into (paper: d_min and TTC_min, ahead and behind).

    Besides the constant minimum gaps and TTCs, each gap must exceed a braking distance of the rear car
    minus that of the front car: ``d + T v_rear + v_rear^2 / (2 b) - v_front^2 / (2 b_front)``. Each
    side binds only when its object is there, and a TTC only when the rear car closes in (`situation`).
    """
    v = EGO_VELOCITY
    v_ahead, v_behind = lane.velocity_ahead, lane.velocity_behind
    braking_ahead = (
        p.D_MIN_AHEAD
        + headway_ahead * v
        + v * v * (1.0 / (2.0 * p.B_GAP))
        - v_ahead * v_ahead * (1.0 / (2.0 * p.B_FRONT))
    )
    braking_behind = (
        p.D_MIN_BEHIND
        + p.T_GAP_BEHIND * v_behind
        + v_behind * v_behind * (1.0 / (2.0 * p.B_GAP))
        - v * v * (1.0 / (2.0 * p.B_FRONT))
    )
    ahead = (
        (lane.gap_ahead >= p.D_MIN_AHEAD)
        & lane.ahead_closing.implies(lane.ttc_ahead >= p.TTC_MIN_AHEAD)
        & (lane.gap_ahead >= braking_ahead)
    )
    behind = (
        (lane.gap_behind >= p.D_MIN_BEHIND)
        & lane.behind_closing.implies(lane.ttc_behind >= p.TTC_MIN_BEHIND)
        & (lane.gap_behind >= braking_behind)
    )
    return lane.available & lane.ahead_present.implies(ahead) & lane.behind_present.implies(behind)


class ChangeLane(CorridorBehavior):
    """Change lanes to ``direction`` where that reduces the lane changes the route needs.

    Committed until the full ego shape is within one lane again: the target lane (done) or, when the gap
    closes during the change, the starting lane (properly aborted: the command then steers back).
    """

    def __init__(
        self, direction: Side, name: str | None = None, *, invocation: Condition | None = None
    ) -> None:
        self.direction: Side = direction
        lane = LANES[direction]
        if invocation is None:
            invocation = ON_ROUTE & ~ON_HIGHWAY & lane.helps_route & safe_gap(lane)
        super().__init__(
            name or f"ChangeLane{direction.capitalize()}",
            invocation=invocation,
            commitment=EGO_ON_ROAD & EGO_BETWEEN_LANES,
        )
        self.variant_name = f"change_{direction}"
        self._safe_gap = safe_gap(lane)
        self._start: int | None = None

    def aborting(self, world: World) -> bool:
        """Whether the change must be aborted: its centre is still in the starting lane and the gap closed."""
        return (
            self._start is not None and world.ego_lanelet == self._start and not holds(self._safe_gap, world)
        )

    def crossed(self, world: World) -> bool:
        """Whether the ego's centre has left the starting lane: the change is then completed."""
        return self._start is not None and world.ego_lanelet not in (None, self._start)

    def key(self, world: World) -> tuple[object, ...]:
        return (world.ego_lanelet, id(world.route), self.aborting(world), self.crossed(world))

    def open_end(self, world: World, corridor: Corridor) -> bool:
        if self.aborting(world) or self.crossed(world):
            return lane_follow_open_end(world, corridor)
        return lane_change_open_end(world, corridor)

    def corridor(self, world: World) -> Corridor:
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        if self.aborting(world) or self.crossed(world):
            # Back to the middle of the starting lane, or on into the middle of the target lane.
            route = world.route if world.route is not None and where.lanelet_id in world.route else None
            return follow_lane_corridor(
                world.network, where, route, horizon=p.CORRIDOR_HORIZON, default_speed=self.default_speed
            )
        return lane_change_corridor(
            world.network,
            where,
            self.direction,
            world.route,
            d_max_lane_change=p.D_MAX_LANE_CHANGE,
            horizon=p.CORRIDOR_HORIZON,
            default_speed=self.default_speed,
        )

    def command(self, context: World) -> Any:
        if self._start is not None and not holds(EGO_BETWEEN_LANES, context):
            self._start = context.ego_lanelet  # one change is done; a next one starts from here
        return super().command(context)

    def gain_control(self, context: Any) -> None:
        self._start = context.ego_lanelet if isinstance(context, World) else None

    def lose_control(self, context: Any) -> None:
        super().lose_control(context)
        self._start = None
