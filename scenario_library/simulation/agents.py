"""IDM/MOBIL traffic: all agents in numpy arrays on a ``LaneFrame``, stepped together.

Each agent is a lane index, a global station, a lateral offset and a velocity. Other road users
(the ego, replayed and static obstacles, pedestrians) enter each step as ``Occupants`` located on
the lanes, so agents follow and make room for them as for each other. A lane change switches the
agent to the target lane at once, keeping its position as a lateral offset that then decays: it
occupies the target lane for everyone behind it from the start, as in highway-env.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from scenario_library.simulation.idm import (
    IDMParameters,
    MOBILParameters,
    idm_acceleration,
)
from scenario_library.simulation.lanes import LANE_GAP, LaneFrame

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

_NEAR = 0.1 * LANE_GAP
_AGENT_ARRAYS = (
    "ids",
    "lane",
    "station",
    "offset",
    "velocity",
    "desired_velocity",
    "length",
    "width",
    "offset_rate",
    "acceleration",
)


@dataclass(frozen=True, slots=True)
class Occupants:
    """Non-agent road users on lanes: lane, global station, velocity along the lane, length."""

    lane: IntArray
    station: FloatArray
    velocity: FloatArray
    length: FloatArray

    @staticmethod
    def none() -> Occupants:
        """No other road users."""
        return Occupants(np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0), np.zeros(0))


@dataclass(frozen=True, slots=True)
class LateralParameters:
    """How a lane change moves sideways: offset decay time and the lateral speed bound."""

    time_constant: float = 1.0
    max_speed: float = 1.5


@dataclass(slots=True)
class Traffic:
    """State of all IDM/MOBIL agents; ``step`` advances them in place."""

    frame: LaneFrame
    ids: IntArray
    lane: IntArray
    station: FloatArray
    offset: FloatArray
    velocity: FloatArray
    desired_velocity: FloatArray
    length: FloatArray
    width: FloatArray
    idm: IDMParameters = field(default_factory=IDMParameters)
    mobil: MOBILParameters = field(default_factory=MOBILParameters)
    lateral: LateralParameters = field(default_factory=LateralParameters)
    offset_rate: FloatArray = field(default_factory=lambda: np.zeros(0))
    acceleration: FloatArray = field(default_factory=lambda: np.zeros(0))
    lane_changes: int = 0
    _next_decision: float = 0.0

    def __post_init__(self) -> None:
        n = len(self.ids)
        if len(self.offset_rate) != n:
            self.offset_rate = np.zeros(n)
        if len(self.acceleration) != n:
            self.acceleration = np.zeros(n)

    def __len__(self) -> int:
        return len(self.ids)

    def poses(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Centre positions and headings of all agents."""
        x, y, heading = self.frame.pose(self.station, self.lane, self.offset)
        slip = np.arctan2(self.offset_rate, np.maximum(self.velocity, 0.5))
        return x, y, heading + slip

    def _speed_limit(self) -> FloatArray:
        result: FloatArray = self.frame.lanelet_speed_limit[self.frame.lanelet_at(self.station)]
        return result

    def step(self, dt: float, time: float, others: Occupants) -> None:
        """Advance every agent by ``dt`` at simulation ``time`` among ``others``."""
        n = len(self.ids)
        if n == 0:
            return
        desired = np.minimum(self.desired_velocity, self._speed_limit())
        queue = _Queue.build(self, others, desired)
        leader, gap, lead_v = queue.ahead_of(self.station, self.length, queue.rank[:n] + 1)
        accel = idm_acceleration(self.velocity, desired, gap, lead_v, self.idm)
        if time + 1e-9 >= self._next_decision:
            self._next_decision = time + self.mobil.decision_period
            if self._change_lanes(queue, desired, leader, gap, lead_v, accel):
                queue = _Queue.build(self, others, desired)
                _, gap, lead_v = queue.ahead_of(self.station, self.length, queue.rank[:n] + 1)
                accel = idm_acceleration(self.velocity, desired, gap, lead_v, self.idm)
        v_new = np.maximum(self.velocity + accel * dt, 0.0)
        self.station = self.station + 0.5 * (self.velocity + v_new) * dt
        self.acceleration = (v_new - self.velocity) / dt
        self.velocity = v_new
        lat = self.lateral
        self.offset_rate = -np.minimum(
            np.maximum(self.offset / lat.time_constant, -lat.max_speed), lat.max_speed
        )
        self.offset = self.offset + self.offset_rate * dt
        self._leave_lanes()

    def _change_lanes(
        self,
        queue: _Queue,
        desired: FloatArray,
        leader: IntArray,
        gap: FloatArray,
        lead_v: FloatArray,
        accel: FloatArray,
    ) -> bool:
        """MOBIL for all agents not changing lanes already; apply each one's best change."""
        n = len(self.ids)
        m = self.mobil
        p = self.idm
        settled = np.abs(self.offset) < 0.2
        follower = queue.entry(queue.rank[:n] - 1, self.station, ahead=False)
        of = np.maximum(follower, 0)
        has_of = (follower >= 0) & queue.is_agent[of]
        of_v = queue.velocity[of]
        of_gap = np.where(
            has_of,
            self.station - queue.station[of] - 0.5 * (queue.length[of] + self.length),
            np.inf,
        )
        a_of_old = idm_acceleration(of_v, queue.desired[of], of_gap, self.velocity, p)
        a_of_new = idm_acceleration(of_v, queue.desired[of], of_gap + self.length + gap, lead_v, p)
        old_follower_gain = np.where(has_of, a_of_new - a_of_old, 0.0)
        best_gain = np.full(n, -np.inf)
        best_lane = np.full(n, -1, dtype=np.int64)
        best_station = np.zeros(n)
        for side in (1, -1):
            lane, target = self.frame.adjacent_station(self.station, side)
            target = np.where(lane >= 0, target, -1e12)
            at = np.searchsorted(queue.sorted_station, target, side="left")
            _, new_gap, nl_v = queue.ahead_of(target, self.length, at)
            a_self = idm_acceleration(self.velocity, desired, new_gap, nl_v, p)
            new_follower = queue.entry(at - 1, target, ahead=False)
            nf = np.maximum(new_follower, 0)
            has_nf = new_follower >= 0
            nf_gap = np.where(
                has_nf, target - queue.station[nf] - 0.5 * (queue.length[nf] + self.length), np.inf
            )
            nf_gap_old = np.where(has_nf, new_gap + nf_gap + self.length, np.inf)
            nf_v, nf_desired = queue.velocity[nf], queue.desired[nf]
            a_nf_new = idm_acceleration(nf_v, nf_desired, nf_gap, self.velocity, p)
            a_nf_old = idm_acceleration(nf_v, nf_desired, nf_gap_old, nl_v, p)
            polite = np.where(has_nf, a_nf_new - a_nf_old, 0.0) + old_follower_gain
            gain = a_self - accel + m.politeness * polite
            safe = (~has_nf | (a_nf_new >= -m.max_imposed_braking)) & (nf_gap > 0) & (new_gap > 0)
            ok = (lane >= 0) & settled & safe & (gain >= m.gain_threshold) & (gain > best_gain)
            best_gain = np.where(ok, gain, best_gain)
            best_lane = np.where(ok, lane, best_lane)
            best_station = np.where(ok, target, best_station)
        change = np.nonzero(best_lane >= 0)[0]
        if len(change) == 0:
            return False
        x, y, _ = self.frame.pose(self.station[change], self.lane[change], self.offset[change])
        cx, cy, heading = self.frame.pose(best_station[change], best_lane[change], np.zeros(len(change)))
        self.offset[change] = -(x - cx) * np.sin(heading) + (y - cy) * np.cos(heading)
        self.lane[change] = best_lane[change]
        self.station[change] = best_station[change]
        self.lane_changes += len(change)
        return True

    def _leave_lanes(self) -> None:
        """Agents past the end of their lane continue on its successor or leave the road."""
        frame = self.frame
        beyond = self.station > frame.lane_end[self.lane]
        if not beyond.any():
            return
        successor = frame.lane_successor[self.lane]
        moves = beyond & (successor >= 0)
        if moves.any():
            k = successor[moves]
            overshoot = self.station[moves] - frame.lane_end[self.lane[moves]]
            self.lane[moves] = frame.lanelet_lane[k]
            self.station[moves] = frame.lanelet_start[k] + overshoot
        keep = ~(beyond & (successor < 0))
        if not keep.all():
            for name in _AGENT_ARRAYS:
                setattr(self, name, getattr(self, name)[keep])


@dataclass(frozen=True, slots=True)
class _Queue:
    """Agents and occupants of all lanes sorted by global station: who is ahead of whom."""

    station: FloatArray
    velocity: FloatArray
    length: FloatArray
    desired: FloatArray
    is_agent: BoolArray
    order: IntArray
    rank: IntArray
    sorted_station: FloatArray

    @staticmethod
    def build(traffic: Traffic, others: Occupants, desired: FloatArray) -> _Queue:
        station = np.concatenate([traffic.station, others.station])
        total = len(station)
        order = np.argsort(station, kind="stable")
        rank = np.empty(total, dtype=np.int64)
        rank[order] = np.arange(total)
        is_agent = np.zeros(total, dtype=bool)
        is_agent[: len(traffic)] = True
        return _Queue(
            station=station,
            velocity=np.concatenate([traffic.velocity, others.velocity]),
            length=np.concatenate([traffic.length, others.length]),
            desired=np.concatenate([desired, np.full(len(others.station), np.inf)]),
            is_agent=is_agent,
            order=order,
            rank=rank,
            sorted_station=station[order],
        )

    def entry(self, at: IntArray, ref: FloatArray, ahead: bool) -> IntArray:
        """Entry at sorted position ``at`` if it exists and lies on the lane of ``ref``; else -1."""
        total = len(self.order)
        safe = np.minimum(np.maximum(at, 0), total - 1)
        found = self.sorted_station[safe]
        ok = (at >= 0) & (at < total) & (np.abs(found - ref) < _NEAR)
        ok &= (found >= ref) if ahead else (found <= ref)
        result: IntArray = np.where(ok, self.order[safe], -1)
        return result

    def ahead_of(
        self, station: FloatArray, length: FloatArray, at: IntArray
    ) -> tuple[IntArray, FloatArray, FloatArray]:
        """Leader (entry at ``at``), bumper gap (``inf`` if none) and its velocity."""
        front = self.entry(at, station, ahead=True)
        idx = np.maximum(front, 0)
        has = front >= 0
        gap = np.where(has, self.station[idx] - station - 0.5 * (self.length[idx] + length), np.inf)
        velocity = np.where(has, self.velocity[idx], 0.0)
        return front, gap, velocity
