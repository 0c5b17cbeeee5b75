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

from scenario_library.lane_frame import LANE_GAP, LaneFrame
from simulation.idm import (
    IDMParameters,
    MOBILParameters,
    idm_acceleration,
)

__all__ = [
    "LateralParameters",
    "Occupants",
    "Traffic",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

_NEAR = 0.1 * LANE_GAP
#: The queue's sentinel entry: at an infinite station, standing and zero long.
_NOBODY = np.array([np.inf])
_STANDING = np.zeros(1)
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
    """State of all IDM/MOBIL agents; ``step`` advances them in place.

    ``step`` replaces the state arrays and never writes into them, so that what was read from them
    (an observation, say) may keep them without a copy.
    """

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
        queue = _Queue.build(self, others)
        gap, lead_v = queue.leaders()
        accel = idm_acceleration(self.velocity, desired, gap, lead_v, self.idm)
        if time + 1e-9 >= self._next_decision:
            self._next_decision = time + self.mobil.decision_period
            if self._change_lanes(queue, desired, gap, lead_v, accel):
                queue = _Queue.build(self, others)
                gap, lead_v = queue.leaders()
                accel = idm_acceleration(self.velocity, desired, gap, lead_v, self.idm)
        v_new = np.maximum(self.velocity + accel * dt, 0.0)
        self.station = self.station + 0.5 * (self.velocity + v_new) * dt
        self.acceleration = (v_new - self.velocity) / dt
        self.velocity = v_new
        lat = self.lateral
        # The offset decays towards the lane centre: minus offset over time constant, bounded.
        self.offset_rate = np.minimum(
            np.maximum(self.offset / -lat.time_constant, -lat.max_speed), lat.max_speed
        )
        self.offset = self.offset + self.offset_rate * dt
        self._leave_lanes()

    def _change_lanes(
        self,
        queue: _Queue,
        desired: FloatArray,
        gap: FloatArray,
        lead_v: FloatArray,
        accel: FloatArray,
    ) -> bool:
        """MOBIL for all agents not changing lanes already; apply each one's best change.

        Both sides are evaluated at once, as ``2 n`` candidates (left neighbours first, then right),
        and all IDM accelerations MOBIL compares come from one call: the numpy calls on tiny
        arrays, not the arithmetic, are what costs.
        """
        n = len(self.ids)
        m = self.mobil
        settled = np.abs(self.offset) < 0.2
        # Values computed for a missing follower (the sentinel, index -1) are masked out below.
        of = queue.entry(queue.rank[:n] - 1, self.station)
        has_of = (of >= 0) & (of < queue.agent_count)
        # Occupants and the sentinel have no desired velocity of their own (no bound).
        queue_desired = np.concatenate([desired, np.full(len(queue.station) - n, np.inf)])
        of_v, of_desired = queue.velocity[of], queue_desired[of]
        of_gap = np.where(
            has_of,
            self.station - queue.station[of] - 0.5 * (queue.length[of] + self.length),
            np.inf,
        )
        left_lane, left = self.frame.adjacent_station(self.station, 1)
        right_lane, right = self.frame.adjacent_station(self.station, -1)
        lane = np.concatenate([left_lane, right_lane])
        target = np.where(lane >= 0, np.concatenate([left, right]), -1e12)
        length = np.concatenate([self.length, self.length])
        velocity = np.concatenate([self.velocity, self.velocity])
        at = queue.sorted_station.searchsorted(target, side="left")
        _, new_gap, nl_v = queue.ahead_of(target, length, at)
        nf = queue.entry(at - 1, target)
        has_nf = nf >= 0
        nf_gap = np.where(has_nf, target - queue.station[nf] - 0.5 * (queue.length[nf] + length), np.inf)
        nf_gap_old = np.where(has_nf, new_gap + nf_gap + length, np.inf)
        nf_v, nf_desired = queue.velocity[nf], queue_desired[nf]
        # Old follower before and after the change, the agent in the target lane, new follower
        # after and before: n, n, 2n, 2n and 2n accelerations.
        accelerations = idm_acceleration(
            np.concatenate([of_v, of_v, velocity, nf_v, nf_v]),
            np.concatenate([of_desired, of_desired, desired, desired, nf_desired, nf_desired]),
            np.concatenate([of_gap, of_gap + self.length + gap, new_gap, nf_gap, nf_gap_old]),
            np.concatenate([self.velocity, lead_v, nl_v, velocity, nl_v]),
            self.idm,
        )
        a_of_old, a_of_new = accelerations[:n], accelerations[n : 2 * n]
        a_self, a_nf_new = accelerations[2 * n : 4 * n], accelerations[4 * n : 6 * n]
        a_nf_old = accelerations[6 * n :]
        old_follower_gain = np.where(has_of, a_of_new - a_of_old, 0.0)
        polite = np.where(has_nf, a_nf_new - a_nf_old, 0.0) + np.concatenate([old_follower_gain] * 2)
        gain = a_self - np.concatenate([accel, accel]) + m.politeness * polite
        safe = (~has_nf | (a_nf_new >= -m.max_imposed_braking)) & (nf_gap > 0) & (new_gap > 0)
        ok = (lane >= 0) & np.concatenate([settled, settled]) & safe & (gain >= m.gain_threshold)
        ok_left = ok[:n]
        # The right neighbour wins only with a strictly larger gain than an acceptable left one.
        ok_right = ok[n:] & (gain[n:] > np.where(ok_left, gain[:n], -np.inf))
        change = (ok_left | ok_right).nonzero()[0]
        if len(change) == 0:
            return False
        best_lane = np.where(ok_right, lane[n:], lane[:n])[change]
        best_station = np.where(ok_right, target[n:], target[:n])[change]
        k = len(change)
        # The agent's position now and the target lane's centre there, in one call.
        x, y, heading = self.frame.pose(
            np.concatenate([self.station[change], best_station]),
            np.concatenate([self.lane[change], best_lane]),
            np.concatenate([self.offset[change], np.zeros(k)]),
        )
        sin, cos = np.sin(heading[k:]), np.cos(heading[k:])
        # New arrays rather than writes into the old ones, which observations may share.
        self.offset = self.offset.copy()
        self.offset[change] = -(x[:k] - x[k:]) * sin + (y[:k] - y[k:]) * cos
        self.lane = self.lane.copy()
        self.lane[change] = best_lane
        self.station = self.station.copy()
        self.station[change] = best_station
        self.lane_changes += k
        return True

    def _leave_lanes(self) -> None:
        """Agents past the end of their lane continue on its successor or leave the road."""
        frame = self.frame
        beyond = self.station > frame.lane_end[self.lane]
        if not np.count_nonzero(beyond):  # cheaper than ndarray.any() on a few elements
            return
        successor = frame.lane_successor[self.lane]
        moves = beyond & (successor >= 0)
        if moves.any():
            k = successor[moves]
            overshoot = self.station[moves] - frame.lane_end[self.lane[moves]]
            self.lane = self.lane.copy()
            self.lane[moves] = frame.lanelet_lane[k]
            self.station = self.station.copy()
            self.station[moves] = frame.lanelet_start[k] + overshoot
        keep = ~(beyond & (successor < 0))
        if not keep.all():
            for name in _AGENT_ARRAYS:
                setattr(self, name, getattr(self, name)[keep])


@dataclass(frozen=True, slots=True)
class _Queue:
    """Agents and occupants of all lanes sorted by global station: who is ahead of whom.

    Entries are the agents, then the occupants, then one sentinel: nobody, at an infinite station,
    standing, zero long. It sorts last, and index -1 is it too, so a missing leader or follower
    needs no special case: its gap comes out infinite, as IDM's free road.
    """

    station: FloatArray
    velocity: FloatArray
    length: FloatArray
    agent_count: int
    order: IntArray
    rank: IntArray
    sorted_station: FloatArray

    @staticmethod
    def build(traffic: Traffic, others: Occupants) -> _Queue:
        station = np.concatenate([traffic.station, others.station, _NOBODY])
        # ndarray methods: numpy's module functions add a Python-level wrapper per call.
        order = station.argsort(kind="stable")
        rank = order.argsort()  # the inverse permutation
        return _Queue(
            station=station,
            velocity=np.concatenate([traffic.velocity, others.velocity, _STANDING]),
            length=np.concatenate([traffic.length, others.length, _STANDING]),
            agent_count=len(traffic),
            order=order,
            rank=rank,
            sorted_station=station[order],
        )

    def entry(self, at: IntArray, ref: FloatArray) -> IntArray:
        """Entry at sorted position ``at`` if it lies on the lane of ``ref``; else -1.

        ``at`` is -1 up to the sentinel's position, both of which find the sentinel. Callers pass
        positions on the side of ``ref`` they ask about (the next or previous in the sort, or
        where ``ref`` would be inserted), so only the lane needs checking.
        """
        on_lane = np.abs(self.sorted_station[at] - ref) < _NEAR
        result: IntArray = np.where(on_lane, self.order[at], -1)
        return result

    def leaders(self) -> tuple[FloatArray, FloatArray]:
        """Bumper gap to each agent's leader (``inf`` if none) and the leader's velocity.

        An agent's leader is the next entry in the sort if that lies on its lane; the gaps between
        all consecutive entries are a few array operations, without looking entries up.
        """
        sorted_station = self.sorted_station
        sorted_length = self.length[self.order]
        ahead = sorted_station[1:] - sorted_station[:-1]
        on_lane = ahead < _NEAR  # never negative: the stations are sorted
        gap = np.where(on_lane, ahead - 0.5 * (sorted_length[1:] + sorted_length[:-1]), np.inf)
        velocity = np.where(on_lane, self.velocity[self.order[1:]], 0.0)
        agents = self.rank[: self.agent_count]
        return gap[agents], velocity[agents]

    def ahead_of(
        self, station: FloatArray, length: FloatArray, at: IntArray
    ) -> tuple[IntArray, FloatArray, FloatArray]:
        """Leader (entry at ``at``), bumper gap (``inf`` if none) and its velocity."""
        front = self.entry(at, station)
        gap = self.station[front] - station - 0.5 * (self.length[front] + length)
        return front, gap, self.velocity[front]
