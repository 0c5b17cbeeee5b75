"""Each behavior's invocation and commitment on small hand-made situations (paper III-C)."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.approach_gap import ApproachGap
from behaviors.change_highway_lane import ChangeHighwayLane
from behaviors.cross_intersection import CrossIntersection
from behaviors.emergency_stop import EmergencyStop
from behaviors.evade_object import EvadeObject
from behaviors.exit_from_highway import ExitFromHighway
from behaviors.follow_ego_lane import FollowEgoLane
from behaviors.follow_highway_lane import FollowHighwayLane
from behaviors.indicate_intention import IndicateIntention
from behaviors.leave_garage import LeaveGarage
from behaviors.merge_into_gap import MergeIntoGap
from behaviors.merge_onto_highway import MergeOntoHighway
from behaviors.park_near_goal import ParkNearGoal
from behaviors.safe_stop import SafeStop
from tests.behaviors.support import situation

OFF_ROAD = {"ego__on_road": False, "route__on_route": False}
HIGHWAY = {"route__on_highway": True, "ego__velocity": 30.0}


def test_follow_ego_lane() -> None:
    follow = FollowEgoLane()
    assert follow.invocation.evaluate(situation())
    assert follow.commitment.evaluate(situation())
    assert not follow.invocation.evaluate(situation(**OFF_ROAD))
    assert not follow.invocation.evaluate(situation(**HIGHWAY))
    assert not follow.invocation.evaluate(situation(route__on_ramp=True))


def test_cross_intersection() -> None:
    cross = CrossIntersection()
    assert not cross.invocation.evaluate(situation())
    assert cross.invocation.evaluate(situation(intersection__distance=30.0))
    assert not cross.invocation.evaluate(situation(intersection__distance=30.0, route__distance_left=40.0))
    assert cross.invocation.evaluate(situation(intersection__inside=True, intersection__distance=0.0))
    assert cross.commitment.evaluate(situation(intersection__inside=True))
    assert not cross.commitment.evaluate(situation())


def test_merge_into_lane_phases() -> None:
    dense = {
        "right__available": True,
        "right__helps_route": True,
        "route__lane_changes_needed": 1,
        "merge__gap_exists": True,
        "right__gap_ahead": 10.0,
        "right__gap_behind": 8.0,
        "right__ttc_ahead": 2.0,
    }
    approach, indicate, merge = ApproachGap("right"), IndicateIntention("right"), MergeIntoGap("right")
    assert approach.invocation.evaluate(situation(**dense))
    assert not indicate.invocation.evaluate(situation(**dense))
    level = {**dense, "merge__aligned": True, "right__gap_behind": 20.0}
    assert not approach.commitment.evaluate(situation(**level))
    assert indicate.invocation.evaluate(situation(**level))
    assert indicate.commitment.evaluate(situation(**level))  # the gap is not safe yet (TTC ahead)
    assert not merge.invocation.evaluate(situation(**level))
    open_gap = {**level, "right__gap_ahead": 80.0, "right__gap_behind": 80.0, "right__ttc_ahead": p.TTC_CAP}
    assert merge.invocation.evaluate(situation(**open_gap))
    # Indicating goes on until the signal has been on long enough, however safe the gap already is.
    assert indicate.commitment.evaluate(situation(**open_gap))
    assert indicate.commitment.evaluate(situation(**open_gap, right__signalled=p.T_INDICATE - 0.1))
    assert not indicate.commitment.evaluate(situation(**open_gap, right__signalled=p.T_INDICATE))
    assert indicate.commitment.evaluate(situation(**level, right__signalled=p.T_INDICATE))  # unsafe gap
    assert not indicate.commitment.evaluate(situation(**{**open_gap, "merge__aligned": False}))


def test_highway_behaviors() -> None:
    follow, left = FollowHighwayLane(), ChangeHighwayLane("left")
    assert follow.invocation.evaluate(situation(**HIGHWAY))
    assert not follow.invocation.evaluate(situation())
    assert follow.invocation.evaluate(situation(route__on_ramp=True))
    free_left = {**HIGHWAY, "left__available": True}
    assert left.invocation.evaluate(situation(**free_left))  # overtaking needs no route reason
    assert not left.invocation.evaluate(
        situation(**free_left, left__gap_behind=50.0, left__velocity_behind=30.0)
    )
    ramp = {"route__on_ramp": True, "ego__velocity": 20.0, "left__available": True}
    assert MergeOntoHighway().invocation.evaluate(situation(**ramp))
    assert not MergeOntoHighway().invocation.evaluate(situation(**ramp, left__ttc_behind=1.0))
    leaving = {**HIGHWAY, "route__exit_ahead": True, "right__available": True, "right__helps_route": True}
    assert ExitFromHighway().invocation.evaluate(situation(**leaving))
    assert not ExitFromHighway().invocation.evaluate(situation(**{**leaving, "route__exit_ahead": False}))


def test_park_near_goal() -> None:
    park = ParkNearGoal()
    near = {"ego__velocity": 0.2, "parking__distance": 20.0}
    assert park.invocation.evaluate(situation(**near))
    assert not park.invocation.evaluate(situation(**{**near, "ego__velocity": 1.5}))
    assert park.invocation.evaluate(situation(**{**near, "ego__velocity": -0.2}))  # |v| is what counts
    assert not park.invocation.evaluate(situation(**{**near, "ego__velocity": -1.5}))  # reversing fast
    assert not park.invocation.evaluate(situation(**{**near, "ego__velocity": -p.V_MAX_PARKING}))
    assert not park.invocation.evaluate(situation(**{**near, "parking__distance": p.R_MAX_PARKING + 1}))
    assert not park.invocation.evaluate(situation(**near, parking__free_space=False))
    assert not park.invocation.evaluate(situation(**near, parking__reached=True))
    assert park.commitment.evaluate(situation(ego__velocity=1.5, parking__distance=3.0))
    assert not park.commitment.evaluate(situation(parking__reached=True))


def test_leave_garage() -> None:
    leave = LeaveGarage()
    garage = {**OFF_ROAD, "ego__in_parking_area": True, "ego__velocity": 0.0}
    assert leave.invocation.evaluate(situation(**garage))
    assert not leave.invocation.evaluate(situation(**garage, parking__distance=10.0))  # the goal is here
    assert leave.commitment.evaluate(situation(**garage))
    assert not leave.commitment.evaluate(situation())


def test_emergency_behaviors_and_safe_stop() -> None:
    stop, evade, safe = EmergencyStop(), EvadeObject(), SafeStop()
    assert not stop.invocation.evaluate(situation())
    assert stop.invocation.evaluate(situation(collision__imminent=True, collision__ttc=1.0))
    assert stop.commitment.evaluate(situation(ego__velocity=3.0))  # brakes on to a standstill
    assert not stop.commitment.evaluate(situation(ego__velocity=0.0))
    assert stop.commitment.evaluate(situation(ego__velocity=-3.0))  # rolling backwards is still moving
    assert not stop.commitment.evaluate(situation(ego__velocity=-0.05))
    assert not evade.invocation.evaluate(situation(collision__imminent=True))
    assert evade.invocation.evaluate(situation(collision__imminent=True, collision__evadable=True))
    assert evade.commitment.evaluate(situation(collision__ttc=2.5))  # still on the predicted path
    assert not evade.commitment.evaluate(situation())
    assert safe.invocation.evaluate(situation()) and safe.invocation.evaluate(situation(**OFF_ROAD))
