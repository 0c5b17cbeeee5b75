"""Hand-made driving situations for behavior tests: a quiet urban cruise, changed where a test says."""

from __future__ import annotations

from typing import Any

from arbitration import Situation
from behaviors import parameters as p
from behaviors.situation import DOMAIN, VARIABLES

CRUISE: dict[str, Any] = {
    "ego.velocity": 13.0,
    "ego.on_road": True,
    "ego.between_lanes": False,
    "ego.in_parking_area": False,
    "route.on_route": True,
    "route.on_highway": False,
    "route.on_ramp": False,
    "route.exit_ahead": False,
    "route.lane_changes_needed": 0,
    "route.distance_left": 500.0,
    "route.distance_to_end": 900.0,
    "lead.present": False,
    "lead.distance": p.GAP_CAP,
    "lead.velocity": 13.0,
    "lead.closing": False,
    "lead.ttc": p.TTC_CAP,
    "intersection.ahead": False,
    "intersection.distance": p.GAP_CAP,
    "intersection.inside": False,
    "intersection.must_yield": False,
    "intersection.conflict": False,
    "intersection.right_before_left": False,
    "intersection.conflict_right": False,
    "intersection.pedestrian": False,
    "parking.goal_exists": True,
    "intersection.red_light": False,
    "parking.distance": 900.0,
    "parking.free_space": True,
    "parking.reached": False,
    "collision.predicted": False,
    "collision.imminent": False,
    "collision.evadable": False,
    "collision.ttc": p.TTC_CAP,
    "merge.gap_exists": False,
    "merge.aligned": False,
    "domain.violated": False,
}
for _side in ("left", "right"):
    CRUISE.update(
        {
            f"{_side}.available": False,
            f"{_side}.ahead_present": False,
            f"{_side}.behind_present": False,
            f"{_side}.ahead_closing": False,
            f"{_side}.behind_closing": False,
            f"{_side}.gap_ahead": p.GAP_CAP,
            f"{_side}.gap_behind": p.GAP_CAP,
            f"{_side}.ttc_ahead": p.TTC_CAP,
            f"{_side}.ttc_behind": p.TTC_CAP,
            f"{_side}.velocity_ahead": 13.0,
            f"{_side}.velocity_behind": 13.0,
            f"{_side}.helps_route": False,
            f"{_side}.signalled": 0.0,
        }
    )

assert set(CRUISE) == {variable.name for variable in VARIABLES}


# A number set for an object means the object is there (and, for a TTC, closing in); flags a test
# sets itself win.
_IMPLIES: dict[str, tuple[str, ...]] = {
    "lead.distance": ("lead.present",),
    "lead.velocity": ("lead.present",),
    "lead.ttc": ("lead.present", "lead.closing"),
    "intersection.distance": ("intersection.ahead",),
    "collision.ttc": ("collision.predicted",),
    "collision.imminent": ("collision.predicted",),
    "parking.distance": ("parking.goal_exists",),
}
for _side in ("left", "right"):
    for _where in ("ahead", "behind"):
        _IMPLIES[f"{_side}.gap_{_where}"] = (f"{_side}.{_where}_present",)
        _IMPLIES[f"{_side}.velocity_{_where}"] = (f"{_side}.{_where}_present",)
        _IMPLIES[f"{_side}.ttc_{_where}"] = (f"{_side}.{_where}_present", f"{_side}.{_where}_closing")


def situation(**changes: Any) -> Situation:
    """The cruise with ``changes`` (``left__gap_ahead=3.0`` sets ``left.gap_ahead`` and
    ``left.ahead_present``), checked in-domain."""
    values = dict(CRUISE)
    named = {key.replace("__", "."): value for key, value in changes.items()}
    for name, value in named.items():
        assert name in values, name
        values[name] = value
        if value is not False:
            for flag in _IMPLIES.get(name, ()):
                values[flag] = named.get(flag, True)
    result = Situation(values)
    assert DOMAIN.check(result) == (), DOMAIN.check(result)
    return result
