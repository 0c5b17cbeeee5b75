"""The gap search of MERGE_INTO_LANE (paper III-C): the most promising gap among the target lane's gaps.

Every gap between consecutive vehicles of the adjacent lane (and the open ones before the first and
after the last) is judged at the speed of its traffic: it is *feasible* when it holds the ego plus the
gaps `behaviors.change_lane.safe_gap` asks for ahead and behind, with the ego at that speed. Its
*target* is the station range where the ego's centre would then stand; the most promising gap is the
feasible one whose target is closest to the ego. ApproachGap adapts its speed towards that target,
IndicateIntention holds it there with the turn signal on, MergeIntoGap changes lanes once the gap is
safe.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from behaviors import parameters as p
from scenario_library.commands import CorridorCommand
from scenario_library.world import World

__all__ = [
    "ALIGN_SLACK",
    "APPROACH_GAIN",
    "APPROACH_MAX_DELTA",
    "Gap",
    "approach_speed",
    "gaps",
    "merge_facts",
    "most_promising_gap",
    "toward_gap",
]

ALIGN_SLACK = 10.0
"""The ego counts as level with the gap this far (m) outside its target range: IndicateIntention
holds it there while the gap settles (the gap conditions are checked at the ego's real speed)."""

APPROACH_GAIN = 0.3
"""ApproachGap's speed adaptation: m/s faster than the gap's traffic per metre the target lies ahead."""

APPROACH_MAX_DELTA = 5.0
"""...at most this much faster or slower (m/s) than the gap's traffic."""


@dataclass(frozen=True, slots=True)
class Gap:
    """A feasible gap of the target lane: where the ego's centre may stand in it (``low``..``high``,
    stations on the target lane, ``inf`` where it is open), its traffic's speed (m/s) and the signed
    distance (m) from the ego to the middle of that range (ahead > 0)."""

    side: str
    low: float
    high: float
    velocity: float
    offset: float

    @property
    def aligned(self) -> bool:
        """Whether the ego is level with the gap (within `ALIGN_SLACK` of its target range)."""
        return self.low - ALIGN_SLACK <= -self.offset + self._middle <= self.high + ALIGN_SLACK

    @property
    def _middle(self) -> float:
        return _middle(self.low, self.high)


def _middle(low: float, high: float) -> float:
    if math.isinf(low) and math.isinf(high):
        return 0.0
    if math.isinf(low):
        return high - 5.0
    if math.isinf(high):
        return low + 5.0
    return 0.5 * (low + high)


def _needed_ahead(v: float, v_front: float) -> float:
    """Bumper gap (m) to the leader that the gap conditions ask for with the ego at ``v``."""
    braking = v * v / (2.0 * p.B_GAP) - v_front * v_front / (2.0 * p.B_FRONT)
    return max(p.D_MIN_AHEAD, p.D_MIN_AHEAD + p.T_GAP_AHEAD * v + braking)


def _needed_behind(v: float, v_rear: float) -> float:
    """Bumper gap (m) to the follower that the gap conditions ask for with the ego at ``v``."""
    braking = v_rear * v_rear / (2.0 * p.B_GAP) - v * v / (2.0 * p.B_FRONT)
    return max(p.D_MIN_BEHIND, p.D_MIN_BEHIND + p.T_GAP_BEHIND * v_rear + braking)


def gaps(world: World, side: str) -> list[Gap]:
    """Every feasible gap of the lane on ``side`` (``left``/``right``), none without a lane frame."""
    lanes, on, ego_lane = world.lanes, world.object_lanes, world.ego_lane
    if lanes is None or on is None or ego_lane is None:
        return []
    _, station = ego_lane
    target_lanes, target_stations = lanes.adjacent_station(np.array([station]), 1 if side == "left" else -1)
    target = int(target_lanes[0])
    if target < 0:
        return []
    here = float(target_stations[0])
    objects = world.objects
    mask = on.lane == target
    order = np.argsort(on.station[mask])
    stations = on.station[mask][order]
    points = on.point[mask][order]
    half = 0.5 * world.ego.length
    cars = [
        (float(s), 0.5 * float(objects.length[i]), max(float(objects.velocity[i]), 0.0))
        for s, i in zip(stations.tolist(), points.tolist(), strict=True)
    ]
    found: list[Gap] = []
    for k in range(len(cars) + 1):
        rear = cars[k - 1] if k > 0 else None
        front = cars[k] if k < len(cars) else None
        speeds = [c[2] for c in (rear, front) if c is not None]
        v = min(speeds) if speeds else max(world.ego.velocity, 0.0)
        low = rear[0] + rear[1] + _needed_behind(v, rear[2]) + half if rear is not None else -math.inf
        high = front[0] - front[1] - _needed_ahead(v, front[2]) - half if front is not None else math.inf
        if low > high:
            continue
        found.append(Gap(side, low, high, v, _middle(low, high) - here))
    return found


def most_promising_gap(world: World, side: str) -> Gap | None:
    """The feasible gap on ``side`` whose target range is closest to the ego (this tick's, cached)."""
    slot = world.slot(_GapSlot)
    if side not in slot.by_side:
        candidates = gaps(world, side)
        slot.by_side[side] = min(candidates, key=lambda g: abs(g.offset)) if candidates else None
    return slot.by_side[side]


@dataclass(slots=True)
class _GapSlot:
    """This module's per-tick slot of a world: the most promising gap per side, once searched."""

    by_side: dict[str, Gap | None]

    def __init__(self) -> None:
        self.by_side = {}


def merge_facts(world: World, values: Mapping[str, bool | int | float | str]) -> tuple[bool, bool]:
    """``merge.gap_exists`` and ``merge.aligned``: whether the lane the route needs has a feasible gap,
    and whether the ego is level with the most promising one."""
    for side in ("left", "right"):
        if not values[f"{side}.helps_route"]:
            continue
        gap = most_promising_gap(world, side)
        return gap is not None, gap is not None and gap.aligned
    return False, False


def approach_speed(gap: Gap, limit: float) -> float:
    """The speed (m/s) ApproachGap aims at: the gap's traffic, faster while the target lies ahead and
    slower while it lies behind (at most `APPROACH_MAX_DELTA`), never above ``limit``."""
    delta = min(max(APPROACH_GAIN * gap.offset, -APPROACH_MAX_DELTA), APPROACH_MAX_DELTA)
    return min(max(gap.velocity + delta, 0.0), limit)


def toward_gap(world: World, command: CorridorCommand, side: str) -> CorridorCommand:
    """``command`` with its velocity objectives lowered to `approach_speed` of the most promising gap
    on ``side`` (unchanged without one): the speed adaptation of ApproachGap and IndicateIntention."""
    gap = most_promising_gap(world, side)
    if gap is None:
        return command
    limit = float(np.max(command.velocities)) if len(command.velocities) else 0.0
    return command.derive(velocities=np.minimum(command.velocities, approach_speed(gap, limit)))
