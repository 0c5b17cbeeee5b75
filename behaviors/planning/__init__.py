"""Path planning for the parking behaviors: into a goal spot and out of a garage.

A hybrid A* search over the rear axle's pose with Reeds-Shepp analytic expansion yields paths that
respect a comfortable turning radius, drive backwards where the geometry demands it and keep clear
of the parked vehicles; the paths are kept across ticks and handed out leg by leg. The condition
helpers answer the parking behaviors' questions about the lot.
"""

from behaviors.planning.errors import NoGoalError, NoPathError, PlanningError
from behaviors.planning.lot import (
    drivable_area,
    exit_goal,
    free_space,
    in_parking_area,
    parking_distance,
    parking_goal,
    parking_lot,
    parking_reached,
    static_obstacles,
)
from behaviors.planning.parking import (
    DEFAULT_PARAMETERS,
    PlannerParameters,
    clear_plans,
    garage_exit_plan,
    parking_plan,
    plan_garage_exit,
    plan_parking,
    plan_path,
)
from behaviors.planning.path import Leg, ParkingPath, SpeedProfile
from behaviors.planning.pose import Pose

__all__ = [
    "DEFAULT_PARAMETERS",
    "Leg",
    "NoGoalError",
    "NoPathError",
    "ParkingPath",
    "PlannerParameters",
    "PlanningError",
    "Pose",
    "SpeedProfile",
    "clear_plans",
    "drivable_area",
    "exit_goal",
    "free_space",
    "garage_exit_plan",
    "in_parking_area",
    "parking_distance",
    "parking_goal",
    "parking_lot",
    "parking_plan",
    "parking_reached",
    "plan_garage_exit",
    "plan_parking",
    "plan_path",
    "static_obstacles",
]
