"""Errors of the parking and garage-leaving planners."""

from __future__ import annotations

from behaviors.errors import BehaviorError
from behaviors.planning.pose import Pose

__all__ = ["NoGoalError", "NoPathError", "PlanningError"]


def _pose(p: Pose) -> str:
    return f"({p.x:.2f}, {p.y:.2f}, {p.heading:.3f} rad)"


class PlanningError(BehaviorError, RuntimeError):
    """A path could not be planned; the behavior's command fails this tick."""


class NoPathError(PlanningError):
    """No collision-free, kinematically feasible path joins the start and the goal pose."""

    def __init__(self, start: Pose, goal: Pose, detail: str = "") -> None:
        self.start = start
        self.goal = goal
        self.detail = detail
        message = f"no path from {_pose(start)} to {_pose(goal)}"
        super().__init__(f"{message}: {detail}" if detail else message)


class NoGoalError(PlanningError):
    """The world offers no goal pose for the maneuver (no planning problem, no shaped goal, no lane)."""
