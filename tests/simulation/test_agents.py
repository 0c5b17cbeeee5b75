"""IDM/MOBIL traffic on the global lane axis."""

from __future__ import annotations

import numpy as np
import pytest

from scenario_library.lane_frame import LaneFrame
from simulation.agents import Occupants, Traffic
from simulation.idm import equilibrium_gap

from .roads import lanes


def traffic(frame: LaneFrame, rows: list[tuple[int, float, float, float]]) -> Traffic:
    """Agents from ``(lane, x, velocity, desired_velocity)`` rows on straight lanes."""
    lane = np.array([r[0] for r in rows], dtype=np.int64)
    station = frame.lane_start[lane] + np.array([r[1] for r in rows])
    n = len(rows)
    return Traffic(
        frame,
        np.arange(n, dtype=np.int64) + 1,
        lane,
        station,
        np.zeros(n),
        np.array([r[2] for r in rows]),
        np.array([r[3] for r in rows]),
        np.full(n, 4.5),
        np.full(n, 1.8),
    )


def run(t: Traffic, seconds: float, others: Occupants | None = None) -> None:
    for k in range(round(seconds / 0.1)):
        t.step(0.1, k * 0.1, others if others is not None else Occupants.none())


def test_follower_settles_at_the_idm_equilibrium_gap() -> None:
    frame = LaneFrame(lanes(count=1, length=5000.0, speed_limit=None))
    t = traffic(frame, [(0, 200.0, 15.0, 15.0), (0, 100.0, 25.0, 30.0)])
    run(t, 120.0)
    gap = t.station[0] - t.station[1] - 4.5
    assert t.velocity[1] == pytest.approx(15.0, abs=0.01)
    assert gap == pytest.approx(equilibrium_gap(15.0, 30.0), rel=0.01)


def test_speed_limit_caps_the_desired_velocity() -> None:
    frame = LaneFrame(lanes(count=1, length=5000.0, speed_limit=20.0))
    t = traffic(frame, [(0, 10.0, 10.0, 40.0)])
    run(t, 60.0)
    assert t.velocity[0] == pytest.approx(20.0, abs=0.05)


def test_mobil_overtakes_a_slow_leader_on_a_free_lane() -> None:
    frame = LaneFrame(lanes(count=2, length=5000.0, speed_limit=None))
    t = traffic(frame, [(0, 150.0, 10.0, 10.0), (0, 100.0, 25.0, 25.0)])
    run(t, 8.0)
    assert t.lane[1] == 1
    assert t.lane_changes == 1
    run(t, 20.0)
    assert abs(t.offset[1]) < 0.05
    assert t.station[1] - frame.lane_start[1] > t.station[0] - frame.lane_start[0]


def test_mobil_does_not_cut_in_front_of_a_close_follower() -> None:
    frame = LaneFrame(lanes(count=2, length=5000.0, speed_limit=None))
    # A fast follower right behind in the target lane would have to brake hard.
    t = traffic(frame, [(0, 150.0, 10.0, 10.0), (0, 120.0, 20.0, 25.0), (1, 112.0, 30.0, 30.0)])
    run(t, 0.1)
    assert t.lane[1] == 0


def test_agents_stop_behind_a_standing_occupant() -> None:
    frame = LaneFrame(lanes(count=1, length=5000.0, speed_limit=None))
    t = traffic(frame, [(0, 0.0, 20.0, 20.0)])
    standing = Occupants(
        np.array([0]), np.array([frame.lane_start[0] + 300.0]), np.array([0.0]), np.array([4.5])
    )
    run(t, 60.0, standing)
    assert t.velocity[0] == pytest.approx(0.0, abs=1e-3)
    gap = 300.0 - (t.station[0] - frame.lane_start[0]) - 4.5
    assert 0.0 < gap < 10.0


def test_agents_leave_at_the_end_of_the_road() -> None:
    frame = LaneFrame(lanes(count=1, length=200.0, speed_limit=None))
    t = traffic(frame, [(0, 150.0, 30.0, 30.0), (0, 10.0, 5.0, 5.0)])
    run(t, 3.0)
    assert t.ids.tolist() == [2]
