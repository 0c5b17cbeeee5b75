"""The paper's arbitration graphs: the full one of section III-D (Fig. 2) and the experiment's (Fig. 5).

Both return a fresh root arbitrator. The root is a priority arbitrator whose options are all
interruptable, so a higher-ranked branch, above all the emergency branch, can always take over, even
from a committed parking or lane-change maneuver. Use them with :func:`situation` (this module's, so
``arbiter simulate ... --graph behaviors.graphs:paper_experiment`` finds it).

Reaction to a domain violation: the root monitors :data:`~behaviors.situation.DOMAIN`, and the
extraction reports its verdict as ``domain.violated``. The first option of both roots is
:class:`~behaviors.out_of_domain_stop.OutOfDomainStop`: on a violation it takes over from every branch
(the emergency branch too, whose argument also rests on the domain) and brings the car to a standstill
in its lane. Its command is SafeStop's, total on every world (``behaviors.preconditions``); were it to
fail, the other options would be tried in order as on any tick, down to the SafeStop fallback. The
violation stays in ``Decision.domain_violations`` of every such tick.
"""

from __future__ import annotations

from arbitration import CostArbitrator, Placement, PriorityArbitrator, SequenceArbitrator, Situation
from arbitration.graph import leaves
from behaviors import parameters as p
from behaviors.approach_gap import ApproachGap
from behaviors.change_highway_lane import ChangeHighwayLane
from behaviors.change_lane import ChangeLane
from behaviors.costs import expected_damage, highway_cost, urban_cost
from behaviors.cross_intersection import CrossIntersection
from behaviors.emergency_stop import EmergencyStop
from behaviors.evade_object import EvadeObject
from behaviors.exit_from_highway import ExitFromHighway
from behaviors.follow_ego_lane import FollowEgoLane
from behaviors.follow_highway_lane import FollowHighwayLane
from behaviors.indicate_intention import IndicateIntention
from behaviors.leave_garage import LeaveGarage
from behaviors.maneuvers import Side
from behaviors.merge_into_gap import MergeIntoGap
from behaviors.merge_onto_highway import MergeOntoHighway
from behaviors.out_of_domain_stop import OutOfDomainStop
from behaviors.park_near_goal import ParkNearGoal
from behaviors.preconditions import PRECONDITIONS
from behaviors.safe_stop import SafeStop
from behaviors.situation import DOMAIN
from behaviors.situation import situation as extract
from scenario_library.world import World

__all__ = [
    "automated_driving",
    "automated_driving_options",
    "avoid_collision_in_last_resort",
    "compose",
    "highway_driving",
    "merge_into_lane",
    "paper_experiment",
    "parking",
    "situation",
    "urban_driving",
]


def situation(world: World) -> Situation:
    """The driving situation of this tick (see :mod:`behaviors.situation`)."""
    return extract(world)


def merge_into_lane(direction: Side) -> SequenceArbitrator:
    """MERGE_INTO_LANE: ApproachGap, IndicateIntention, MergeIntoGap in sequence (dense traffic)."""
    merge = SequenceArbitrator(f"MERGE_INTO_LANE_{direction.upper()}")
    merge.add(ApproachGap(direction))
    merge.add(IndicateIntention(direction))
    merge.add(MergeIntoGap(direction))
    return merge


def urban_driving(*, merges: bool = True) -> CostArbitrator:
    """URBAN_DRIVING: the cheapest of following the lane, changing lanes and merging into a lane."""
    urban = CostArbitrator("URBAN_DRIVING", urban_cost, hysteresis=p.URBAN_HYSTERESIS)
    urban.add(FollowEgoLane(), interruptable=True)
    urban.add(ChangeLane("left"))
    urban.add(ChangeLane("right"))
    if merges:
        urban.add(merge_into_lane("left"))
        urban.add(merge_into_lane("right"))
    return urban


def highway_driving() -> CostArbitrator:
    """HIGHWAY_DRIVING: merging on, following, changing lanes and exiting, by expected velocity."""
    highway = CostArbitrator("HIGHWAY_DRIVING", highway_cost, hysteresis=p.HIGHWAY_HYSTERESIS)
    highway.add(MergeOntoHighway())
    highway.add(FollowHighwayLane(), interruptable=True)
    highway.add(ChangeHighwayLane("left"))
    highway.add(ChangeHighwayLane("right"))
    highway.add(ExitFromHighway())
    return highway


def parking() -> PriorityArbitrator:
    """PARKING: at most one of leaving the garage and parking near the goal is feasible."""
    arbitrator = PriorityArbitrator("PARKING")
    arbitrator.add(LeaveGarage())
    arbitrator.add(ParkNearGoal())
    return arbitrator


def avoid_collision_in_last_resort() -> CostArbitrator:
    """AVOID_COLLISION_IN_LAST_RESORT: emergency stop or evasion, whichever does less damage."""
    last_resort = CostArbitrator(
        "AVOID_COLLISION_IN_LAST_RESORT", expected_damage, hysteresis=p.DAMAGE_HYSTERESIS
    )
    last_resort.add(EmergencyStop())
    last_resort.add(EvadeObject())
    return last_resort


def _stated(root: PriorityArbitrator) -> PriorityArbitrator:
    """``root`` with every behavior's command-success assumption stated (`behaviors.preconditions`)."""
    for behavior in leaves(root):
        if behavior.name in PRECONDITIONS:
            behavior.state_precondition(PRECONDITIONS[behavior.name])
    return root


def automated_driving_options() -> list[Placement]:
    """AUTOMATED_DRIVING's options, freshly built, in priority order with their flags: what
    `automated_driving` composes, for graphs that vary it (another order, one option left out)."""
    return [
        Placement(OutOfDomainStop(), interruptable=True),
        Placement(avoid_collision_in_last_resort(), interruptable=True),
        Placement(parking(), interruptable=True),
        Placement(CrossIntersection(), interruptable=True),
        Placement(urban_driving(), interruptable=True),
        Placement(highway_driving(), interruptable=True),
        Placement(SafeStop(), interruptable=True, fallback=True),
    ]


def compose(name: str, options: list[Placement]) -> PriorityArbitrator:
    """A priority root over the driving ``DOMAIN`` with ``options`` in order, every behavior's
    command-success assumption stated."""
    root = PriorityArbitrator(name, domain=DOMAIN)
    for placement in options:
        root.add(placement.option, interruptable=placement.interruptable, fallback=placement.fallback)
    return _stated(root)


def automated_driving() -> PriorityArbitrator:
    """AUTOMATED_DRIVING (Fig. 2): last resort, parking, intersections, urban, highway, SafeStop; first of
    all the reaction to a domain violation."""
    return compose("AUTOMATED_DRIVING", automated_driving_options())


def paper_experiment() -> PriorityArbitrator:
    """The experiment's graph (Fig. 5): ParkNearGoal, URBAN_DRIVING of three behaviors, SafeStop; first
    of all the reaction to a domain violation."""
    root = PriorityArbitrator("AUTOMATED_DRIVING", domain=DOMAIN)
    root.add(OutOfDomainStop(), interruptable=True)
    root.add(ParkNearGoal(), interruptable=True)
    root.add(urban_driving(merges=False), interruptable=True)
    root.add(SafeStop(), interruptable=True, fallback=True)
    return _stated(root)
