"""Where each behavior's command must succeed: its command-success assumption, stated as a condition.

Commands are ordinary Python (corridors, planners) and are not proven; what a verdict about a graph
rests on is that each behavior's command returns a command, raising nothing, wherever its
precondition holds. The preconditions are data over the situation variables, so the proofs can use
them and ``tests/behaviors/test_preconditions.py`` checks them on real worlds: in every sampled state
where a fresh behavior is invocable, and in every closed-loop tick where the behavior in control is
committed. :data:`PRECONDITIONS` maps each default behavior name of the paper's graphs to its own, for
wiring into ``Behavior``'s precondition.

Where a precondition is narrower than the invocation or commitment, the command can fail in states
the behavior admits; the arbitrator then contains the failure (the next option is tried):

- Lane following (``FollowEgoLane``, ``FollowHighwayLane``, ``CrossIntersection``, ``ApproachGap``,
  ``IndicateIntention``) lays a corridor from the ego's position along the route: it needs the ego on a
  drivable lanelet of the route with some route left (at the route's very end nothing is left to lay).
- A lane change needs the lane on its side, except while the ego straddles the boundary in control.
- ``EvadeObject`` needs an evadable collision; its commitment (any predicted collision) is wider.
- ``ParkNearGoal`` and ``LeaveGarage`` plan a path within an expansion budget
  (``behaviors.planning.hybrid_astar.SearchParameters.max_expansions``): no situation variable can
  state that the budget suffices, so their preconditions state only the geometry the planner needs; in
  control they follow the path planned when they took over.
- ``SafeStop``, ``EmergencyStop`` and ``OutOfDomainStop`` are total over every
  :class:`~scenario_library.world.World` whose ego pose is finite: on any map or none, off the road, at
  its edge, reversing, standing, among objects. SafeStop needs a finite ego speed as well (its stopping
  distance); OutOfDomainStop assumes the domain's highest speed when the speed is not finite. A tick
  without a World (``context=None``) has no vehicle to stop and is outside every command's contract.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping

from arbitration import TRUE, Condition
from behaviors.planning.parking import DEFAULT_PARAMETERS
from behaviors.situation import (
    COLLISION_EVADABLE,
    DISTANCE_TO_END,
    EGO_BETWEEN_LANES,
    EGO_IN_PARKING_AREA,
    EGO_ON_ROAD,
    EGO_VELOCITY,
    LANES,
    ON_ROUTE,
    PARKING_DISTANCE,
    PARKING_GOAL,
    SIDES,
    Side,
)

_LARGEST = sys.float_info.max
_PLANNER_REACH = DEFAULT_PARAMETERS.max_distance

FINITE_SPEED: Condition = (EGO_VELOCITY >= -_LARGEST) & (EGO_VELOCITY <= _LARGEST)
"""The ego's speed is a finite number (the domain's bounds imply it)."""

LANE_FOLLOWING: Condition = EGO_ON_ROAD & ON_ROUTE & (DISTANCE_TO_END > 0.0)
"""A route-following corridor can be laid from the ego's position."""

FOLLOW_EGO_LANE_PRECONDITION = LANE_FOLLOWING
FOLLOW_HIGHWAY_LANE_PRECONDITION = LANE_FOLLOWING
CROSS_INTERSECTION_PRECONDITION = LANE_FOLLOWING
APPROACH_GAP_PRECONDITION: Mapping[Side, Condition] = {side: LANE_FOLLOWING for side in SIDES}
INDICATE_INTENTION_PRECONDITION: Mapping[Side, Condition] = {side: LANE_FOLLOWING for side in SIDES}
CHANGE_LANE_PRECONDITION: Mapping[Side, Condition] = {
    side: EGO_ON_ROAD & (LANES[side].available | EGO_BETWEEN_LANES) for side in SIDES
}
"""Also ChangeHighwayLane's, MergeIntoGap's, MergeOntoHighway's (left) and ExitFromHighway's (right)."""
EMERGENCY_STOP_PRECONDITION: Condition = TRUE
EVADE_OBJECT_PRECONDITION: Condition = COLLISION_EVADABLE
PARK_NEAR_GOAL_PRECONDITION: Condition = PARKING_GOAL & (PARKING_DISTANCE < _PLANNER_REACH)
"""The spot exists within the parking planner's reach (``PlannerParameters.max_distance``)."""
LEAVE_GARAGE_PRECONDITION: Condition = EGO_IN_PARKING_AREA
SAFE_STOP_PRECONDITION: Condition = FINITE_SPEED
OUT_OF_DOMAIN_STOP_PRECONDITION: Condition = TRUE


def _sided(prefix: str, table: Mapping[Side, Condition]) -> dict[str, Condition]:
    return {f"{prefix}{side.capitalize()}": table[side] for side in SIDES}


PRECONDITIONS: Mapping[str, Condition] = {
    "FollowEgoLane": FOLLOW_EGO_LANE_PRECONDITION,
    "FollowHighwayLane": FOLLOW_HIGHWAY_LANE_PRECONDITION,
    "CrossIntersection": CROSS_INTERSECTION_PRECONDITION,
    **_sided("ApproachGap", APPROACH_GAP_PRECONDITION),
    **_sided("IndicateIntention", INDICATE_INTENTION_PRECONDITION),
    **_sided("ChangeLane", CHANGE_LANE_PRECONDITION),
    **_sided("MergeIntoGap", CHANGE_LANE_PRECONDITION),
    **_sided("ChangeHighwayLane", CHANGE_LANE_PRECONDITION),
    "MergeOntoHighway": CHANGE_LANE_PRECONDITION["left"],
    "ExitFromHighway": CHANGE_LANE_PRECONDITION["right"],
    "EmergencyStop": EMERGENCY_STOP_PRECONDITION,
    "EvadeObject": EVADE_OBJECT_PRECONDITION,
    "ParkNearGoal": PARK_NEAR_GOAL_PRECONDITION,
    "LeaveGarage": LEAVE_GARAGE_PRECONDITION,
    "SafeStop": SAFE_STOP_PRECONDITION,
    "OutOfDomainStop": OUT_OF_DOMAIN_STOP_PRECONDITION,
}
"""Each behavior of :func:`~behaviors.graphs.automated_driving` by name, with its precondition."""


def precondition(name: str) -> Condition:
    """The precondition of the behavior called ``name`` in the paper's graphs."""
    try:
        return PRECONDITIONS[name]
    except KeyError:
        raise KeyError(f"no precondition is stated for a behavior named {name!r}") from None


__all__ = [
    "APPROACH_GAP_PRECONDITION",
    "CHANGE_LANE_PRECONDITION",
    "CROSS_INTERSECTION_PRECONDITION",
    "EMERGENCY_STOP_PRECONDITION",
    "EVADE_OBJECT_PRECONDITION",
    "FINITE_SPEED",
    "FOLLOW_EGO_LANE_PRECONDITION",
    "FOLLOW_HIGHWAY_LANE_PRECONDITION",
    "INDICATE_INTENTION_PRECONDITION",
    "LANE_FOLLOWING",
    "LEAVE_GARAGE_PRECONDITION",
    "OUT_OF_DOMAIN_STOP_PRECONDITION",
    "PARK_NEAR_GOAL_PRECONDITION",
    "PRECONDITIONS",
    "SAFE_STOP_PRECONDITION",
    "precondition",
]
