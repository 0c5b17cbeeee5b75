"""The paper's driving behaviors (section III-C) and arbitration graphs (III-D, Fig. 2 and Fig. 5).

``automated_driving()`` and ``paper_experiment()`` build the graphs; ``situation`` extracts a tick's
situation from the world, over the vocabulary ``VARIABLES`` and the domain ``DOMAIN``. The parking
planners live behind :mod:`behaviors.planning`, the collision assessment behind
:mod:`behaviors.prediction`; `BehaviorError` is the root of every error raised here.
"""

from behaviors.approach_gap import ApproachGap
from behaviors.change_highway_lane import ChangeHighwayLane
from behaviors.change_lane import ChangeLane, safe_gap
from behaviors.costs import CostInputs, ManeuverCost, expected_damage, highway_cost, maneuver_cost, urban_cost
from behaviors.cross_intersection import CrossIntersection
from behaviors.emergency_stop import EmergencyStop
from behaviors.errors import BehaviorError
from behaviors.evade_object import EvadeObject
from behaviors.exit_from_highway import ExitFromHighway
from behaviors.follow_ego_lane import FollowEgoLane
from behaviors.follow_highway_lane import FollowHighwayLane
from behaviors.graphs import (
    automated_driving,
    avoid_collision_in_last_resort,
    highway_driving,
    merge_into_lane,
    paper_experiment,
    parking,
    urban_driving,
)
from behaviors.indicate_intention import IndicateIntention
from behaviors.lane_keeping import FollowLane, lane_keeping_graph
from behaviors.last_resort import EvasionError, emergency_stop_command, evade_command, safe_stop_command
from behaviors.leave_garage import LeaveGarage
from behaviors.maneuvers import CorridorBehavior, NoCorridorError
from behaviors.merge_into_gap import MergeIntoGap
from behaviors.merge_onto_highway import MergeOntoHighway
from behaviors.park_near_goal import ParkNearGoal
from behaviors.safe_stop import SafeStop
from behaviors.situation import (
    DOMAIN,
    LEFT,
    RIGHT,
    SIDES,
    VARIABLES,
    SideLane,
    SituationSlot,
    collision_assessment,
    situation,
    variable_table,
)

__all__ = [
    "DOMAIN",
    "LEFT",
    "RIGHT",
    "SIDES",
    "VARIABLES",
    "ApproachGap",
    "BehaviorError",
    "ChangeHighwayLane",
    "ChangeLane",
    "CorridorBehavior",
    "CostInputs",
    "CrossIntersection",
    "EmergencyStop",
    "EvadeObject",
    "EvasionError",
    "ExitFromHighway",
    "FollowEgoLane",
    "FollowHighwayLane",
    "FollowLane",
    "IndicateIntention",
    "LeaveGarage",
    "ManeuverCost",
    "MergeIntoGap",
    "MergeOntoHighway",
    "NoCorridorError",
    "ParkNearGoal",
    "SafeStop",
    "SideLane",
    "SituationSlot",
    "automated_driving",
    "avoid_collision_in_last_resort",
    "collision_assessment",
    "emergency_stop_command",
    "evade_command",
    "expected_damage",
    "highway_cost",
    "highway_driving",
    "lane_keeping_graph",
    "maneuver_cost",
    "merge_into_lane",
    "paper_experiment",
    "parking",
    "safe_gap",
    "safe_stop_command",
    "situation",
    "urban_cost",
    "urban_driving",
    "variable_table",
]
