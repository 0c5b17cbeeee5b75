"""The situation vocabulary and the driving domain."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import Behavior, PriorityArbitrator, Situation, iter_options
from arbitration.conditions import CompiledCondition, Value, compile_condition
from behaviors.graphs import automated_driving, paper_experiment
from behaviors.situation import (
    ABSENT_GAP,
    ABSENT_TTC,
    ABSENT_VELOCITY,
    DOMAIN,
    LEFT,
    RIGHT,
    VARIABLES,
    situation,
    variable_table,
)
from scenario_library.world import Lead, TurnSignal
from tests.behaviors import support
from tests.behaviors.planning import emergency_worlds as ew
from tests.behaviors.support import CRUISE


def test_every_variable_is_declared_once_with_a_meaning() -> None:
    names = [variable.name for variable in VARIABLES]
    assert len(names) == len(set(names))
    assert set(DOMAIN.variables) == set(names)
    assert all(variable.description for variable in VARIABLES)


def test_the_cruise_lies_in_the_domain() -> None:
    assert DOMAIN.check(CRUISE) == ()


def test_domain_relations() -> None:
    broken = support.situation().replace({"route.on_route": True, "ego.on_road": False})
    assert [str(c) for c in DOMAIN.check(broken)] == ["route.on_route -> ego.on_road"]


def test_variable_table_lists_every_variable() -> None:
    table = variable_table()
    assert table.count("\n") == len(VARIABLES) + 1
    assert "| `left.gap_ahead` | real | m | [-30, 100000] |" in table


# --- extraction: reports, never hides ----------------------------------------------------------------

ROAD = ew.straight_road(2)


def extracted(ego: tuple[float, float, float, float], lead: Lead | None = None) -> Situation:
    """The situation of the ego on the two-lane road, with ``lead`` as the world's lead."""
    return situation(replace(ew.world(ROAD, ego), lead=lead))


def test_the_turn_signal_is_reported_per_side() -> None:
    off = extracted((20.0, 1.75, 0.0, 10.0))
    assert off["left.signalled"] == off["right.signalled"] == 0.0
    world = replace(ew.world(ROAD, (20.0, 1.75, 0.0, 10.0)), turn_signal=TurnSignal("left", 1.5))
    values = situation(world)
    assert values["left.signalled"] == 1.5 and values["right.signalled"] == 0.0


@pytest.mark.parametrize("speed", [75.0, -12.0, math.nan, math.inf])
def test_the_ego_speed_is_reported_as_measured(speed: float) -> None:
    values = extracted((20.0, 1.75, 0.0, speed))
    reported = float(values["ego.velocity"])
    assert reported == speed or (math.isnan(speed) and math.isnan(reported))
    assert values["domain.violated"] is True
    broken = {str(c).split(" ")[0] for c in DOMAIN.check(values)}
    assert broken == ({"ego.velocity"} if math.isfinite(speed) else {"ego.velocity", "collision.ttc"})
    if not math.isfinite(speed):  # no prediction is possible: the worst is assumed, the NaN reported
        assert values["collision.predicted"] and values["collision.imminent"]


def test_an_absent_lead_is_said_so_with_placeholders() -> None:
    values = extracted((20.0, 1.75, 0.0, 10.0))
    assert values["lead.present"] is False and values["lead.closing"] is False
    assert (values["lead.distance"], values["lead.velocity"], values["lead.ttc"]) == (
        ABSENT_GAP,
        ABSENT_VELOCITY,
        ABSENT_TTC,
    )
    assert values["domain.violated"] is False


@pytest.mark.parametrize(
    ("lead", "closing", "violated"),
    [
        (Lead(7, 30.0, 5.0, 6.0, 3.0), True, False),
        (Lead(7, 30.0, 15.0, math.inf, 3.0), False, False),  # not closing in: no TTC
        (Lead(7, 1500.0, 5.0, 300.0, 150.0), True, False),  # far, still in the domain
        (Lead(7, 2.0e5, 5.0, 4.0e4, 2.0e4), True, True),  # beyond the bounds: reported
        (Lead(7, -40.0, 5.0, 0.0, 0.0), True, True),
        (Lead(7, math.nan, 5.0, math.nan, math.nan), True, True),  # a NaN TTC is not "not closing"
        (Lead(7, 30.0, 75.0, math.inf, 3.0), False, True),
    ],
)
def test_a_present_lead_carries_its_raw_numbers(lead: Lead, closing: bool, violated: bool) -> None:
    values = extracted((20.0, 1.75, 0.0, 10.0), lead)
    assert values["lead.present"] is True and values["lead.closing"] is closing
    same = [values["lead.distance"], values["lead.velocity"]] == [lead.distance, lead.velocity]
    assert same or (math.isnan(lead.distance) and math.isnan(float(values["lead.distance"])))
    if closing and not math.isnan(lead.ttc):
        assert values["lead.ttc"] == lead.ttc
    assert values["domain.violated"] is violated
    assert bool(DOMAIN.check(values)) is violated


@settings(max_examples=60, deadline=None, database=None)
@given(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True),
)
def test_domain_violated_is_the_monitors_verdict(distance: float, velocity: float, ttc: float) -> None:
    values = extracted((20.0, 1.75, 0.0, 10.0), Lead(7, distance, velocity, ttc, 1.0))
    assert values["domain.violated"] is bool(DOMAIN.check(values))
    monitor = PriorityArbitrator("ROOT", domain=DOMAIN)
    monitor.add(Behavior("Any", invocation=True, command=lambda context: "any"))
    decision = monitor.tick(values)
    assert decision.domain_violations == tuple(str(c) for c in DOMAIN.check(values))


# --- placeholders are never read unguarded -----------------------------------------------------------

GUARDED: dict[str, tuple[str, ...]] = {
    "lead.present": ("lead.distance", "lead.velocity", "lead.ttc"),
    "lead.closing": ("lead.ttc",),
    "intersection.ahead": ("intersection.distance",),
    "parking.goal_exists": ("parking.distance",),
    "collision.predicted": ("collision.ttc",),
}
for _lane in (LEFT, RIGHT):
    GUARDED[_lane.ahead_present.name] = (
        _lane.gap_ahead.name,
        _lane.velocity_ahead.name,
        _lane.ttc_ahead.name,
    )
    GUARDED[_lane.behind_present.name] = (
        _lane.gap_behind.name,
        _lane.velocity_behind.name,
        _lane.ttc_behind.name,
    )
    GUARDED[_lane.ahead_closing.name] = (_lane.ttc_ahead.name,)
    GUARDED[_lane.behind_closing.name] = (_lane.ttc_behind.name,)


# Off with its object, a closing flag goes too (the domain says closing implies present).
CLOSING_OF = {"lead.present": "lead.closing"}
for _lane in (LEFT, RIGHT):
    CLOSING_OF[_lane.ahead_present.name] = _lane.ahead_closing.name
    CLOSING_OF[_lane.behind_present.name] = _lane.behind_closing.name


def conditions() -> dict[str, tuple[str, CompiledCondition]]:
    """Every distinct condition of both graphs, with a behavior it belongs to, compiled."""
    found: dict[str, tuple[str, CompiledCondition]] = {}
    for make in (automated_driving, paper_experiment):
        for option in iter_options(make()):
            if isinstance(option, Behavior):
                for condition in (option.invocation, option.commitment):
                    found.setdefault(str(condition), (option.name, compile_condition(condition)))
    return found


CONDITIONS = conditions()


def unguarded(
    condition: CompiledCondition, base: Mapping[str, Value], flag: str, other: Mapping[str, Value]
) -> bool:
    """Whether ``condition`` changes when, with ``flag`` false, the numbers it guards change."""
    off = {**base, flag: False}
    if flag in CLOSING_OF:
        off[CLOSING_OF[flag]] = False
    return condition(off) != condition({**off, **other})


def in_bounds(name: str) -> st.SearchStrategy[float]:
    variable = DOMAIN.variable(name)
    low = -1e6 if variable.low is None else float(variable.low)
    high = 1e6 if variable.high is None else float(variable.high)
    return st.floats(low, high)


SITUATIONS = st.fixed_dictionaries(
    {
        variable.name: st.booleans() if variable.kind == "bool" else in_bounds(variable.name)
        for variable in VARIABLES
        if variable.kind in ("bool", "real")
    }
)


@settings(max_examples=100, deadline=None, database=None)
@given(SITUATIONS, st.data())
def test_no_condition_reads_a_placeholder(drawn: dict[str, Value], data: st.DataObject) -> None:
    base = {**CRUISE, **drawn}
    flag = data.draw(st.sampled_from(sorted(GUARDED)))
    other = {name: data.draw(in_bounds(name)) for name in GUARDED[flag]}
    for text, (behavior, condition) in CONDITIONS.items():
        assert not unguarded(condition, base, flag, other), (behavior, text, flag)


def test_an_unguarded_condition_is_caught() -> None:
    bare = compile_condition(RIGHT.gap_ahead >= 5.0)
    assert unguarded(bare, CRUISE, "right.ahead_present", {"right.gap_ahead": 1.0})
    guarded = compile_condition(RIGHT.ahead_present.implies(RIGHT.gap_ahead >= 5.0))
    assert not unguarded(guarded, CRUISE, "right.ahead_present", {"right.gap_ahead": 1.0})
    ttc = compile_condition(RIGHT.ahead_present.implies(RIGHT.ttc_ahead >= 3.0))  # present, not closing
    assert unguarded(
        ttc, {**CRUISE, "right.ahead_present": True}, "right.ahead_closing", {"right.ttc_ahead": 1.0}
    )


def test_every_number_with_a_meaning_only_when_present_is_guarded() -> None:
    numbers = {variable.name for variable in VARIABLES if variable.kind == "real"}
    meaningful_alone = {
        "ego.velocity",
        "route.distance_left",
        "route.distance_to_end",
        *(lane.signalled.name for lane in (LEFT, RIGHT)),  # 0 when off: no placeholder
    }
    assert {name for names in GUARDED.values() for name in names} == numbers - meaningful_alone
