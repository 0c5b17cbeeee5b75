"""Deliberately broken graphs: the property tests must catch every one of them.

Each factory is also a ``MODULE:ATTR`` graph for the command line (``situation`` is the paper
graphs'), e.g. ``arbiter fuzz --graph tests.property_tests.mutants:without_fallback``.

Each mutant is ``automated_driving()`` (or SafeStop alone) with one safety-relevant mistake, built
fresh for every run, together with the slice of the ODD where its mistake matters (a mutant of the
lane-change gap needs neighbouring traffic, one of the fallback a stopped car in its lane).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

from arbitration import CostArbitrator, PriorityArbitrator
from behaviors import parameters
from behaviors.graphs import (
    automated_driving,
    automated_driving_options,
    compose,
    situation,
)
from behaviors.safe_stop import SafeStop
from behaviors.situation import DOMAIN
from property_tests import DEFAULT_ODD, OperationalDesignDomain, Range
from scenario_library.commands import CorridorCommand, VirtualStop
from scenario_library.world import World

__all__ = ["MUTANTS", "Mutant", "safe_stop_alone", "situation"]


@dataclass(frozen=True, slots=True)
class Mutant:
    """A broken graph factory, the ODD slice it is tested on, and what should catch it."""

    name: str
    build: Callable[[], Any]
    reference: Callable[[], Any]
    """The unbroken graph: a catch counts only where the reference keeps the property."""
    odd: OperationalDesignDomain
    caught_by: tuple[str, ...]
    shrinks_to: int = 3
    """The most obstacles its shrunk scenario may keep."""


def without_fallback() -> PriorityArbitrator:
    """The root of `automated_driving` without its SafeStop fallback."""
    kept = [placement for placement in automated_driving_options() if not placement.fallback]
    return compose("AUTOMATED_DRIVING", kept)


@contextmanager
def _gap_thresholds_near_zero() -> Iterator[None]:
    names = ("D_MIN_AHEAD", "D_MIN_BEHIND", "T_GAP_AHEAD", "T_GAP_BEHIND")
    saved = {name: getattr(parameters, name) for name in names}
    try:
        for name in names:
            setattr(parameters, name, 0.01)
        saved_b = parameters.B_GAP
        parameters.B_GAP = 1e6
        yield
    finally:
        for name, value in saved.items():
            setattr(parameters, name, value)
        parameters.B_GAP = saved_b


def reckless_lane_changes() -> PriorityArbitrator:
    """Lane changes whose safe-gap conditions shrink to almost nothing."""
    with _gap_thresholds_near_zero():
        return automated_driving()


def emergency_below_urban() -> PriorityArbitrator:
    """The emergency branch ranked below non-interruptable urban and highway branches."""
    options = automated_driving_options()
    emergency = options.pop(1)
    assert emergency.option.name == "AVOID_COLLISION_IN_LAST_RESORT"
    for index, placement in enumerate(options):
        if placement.option.name in ("URBAN_DRIVING", "HIGHWAY_DRIVING"):
            options[index] = replace(placement, interruptable=False)
    options.insert(len(options) - 1, emergency)  # just above the fallback
    return compose("AUTOMATED_DRIVING", options)


def no_hysteresis() -> PriorityArbitrator:
    """Cost arbitrators without hysteresis: near-equal costs flip the choice every tick."""
    root = automated_driving()
    for placement in root.options:
        if isinstance(placement.option, CostArbitrator):
            placement.option.hysteresis = 0.0
    return root


class ShortSightedSafeStop(SafeStop):
    """SafeStop that judges its stopping room twice as long as it is: stops before objects are put
    at twice their distance, and it keeps no object for ACC."""

    def command(self, context: World) -> Any:
        command = super().command(context)
        if isinstance(command, CorridorCommand):
            stops = tuple(VirtualStop(2.0 * stop.station, stop.reason) for stop in command.stops)
            return command.derive(objects=(), stops=stops)
        return command


def safe_stop_alone_short_sighted() -> PriorityArbitrator:
    """A graph of the short-sighted SafeStop alone."""
    root = PriorityArbitrator("SAFE_STOP_ONLY", domain=DOMAIN)
    root.add(ShortSightedSafeStop(), fallback=True)
    return root


def safe_stop_alone() -> PriorityArbitrator:
    """The unbroken SafeStop alone: the reference the short-sighted one is compared with."""
    root = PriorityArbitrator("SAFE_STOP_ONLY", domain=DOMAIN)
    root.add(SafeStop(), fallback=True)
    return root


_QUIET = replace(
    DEFAULT_ODD,
    density=Range(0.0, 0.0, "vehicles per lane and 100 m"),
    cut_ins=0,
    hard_braking_leaders=0,
    stopped_vehicles=0,
    crossing_pedestrians=0,
    emerging_vehicles=0,
    exits=0,
    on_ramps=0,
    junctions=0,
    parking_lots=0,
    garage_starts=0,
)
"""No traffic and no events: each slice below switches on what its mutant's mistake needs."""
_FAST = {"speed_limit": Range(100.0, 130.0, "km/h"), "ego_speed": Range(0.8, 1.0, "share of the limit")}

_EXIT_IN_TRAFFIC = replace(
    _QUIET,
    lanes=Range(3, 4, "lanes"),
    road_length=Range(200.0, 300.0, "m"),
    density=Range(2.0, 3.0, "vehicles per lane and 100 m"),
    max_vehicles=40,
    exits=1,
    every_event=True,
    curves=False,
    **_FAST,
)
"""A near exit through dense traffic: the route needs lane changes, some are missed."""
_URBAN_EXIT_IN_TRAFFIC = replace(
    _EXIT_IN_TRAFFIC,
    lanes=Range(2, 3, "lanes"),
    speed_limit=Range(40.0, 70.0, "km/h"),
    ego_speed=Range(0.5, 1.0, "share of the limit"),
)
"""An arterial's turn-off through dense traffic: merging waits for a gap beside the ego."""
_EMERGING = replace(
    _QUIET,
    lanes=Range(2, 2, "lanes"),
    emerging_vehicles=1,
    emerging_gap=Range(1.0, 2.0, "s at the ego's speed"),
    every_event=True,
    curves=False,
    **_FAST,
)
"""A vehicle comes into view standing ahead, closer than full braking needs, the next lane free:
only evading avoids it (the emergency branch's EvadeObject)."""
_STOPPED_NEAR = replace(
    _QUIET,
    lanes=Range(1, 1, "lanes"),
    road_length=Range(300.0, 400.0, "m"),
    stopped_vehicles=1,
    every_event=True,
    curves=False,
    **_FAST,
)
"""A short road with a stopped vehicle within the comfortable stopping distance."""

MUTANTS: tuple[Mutant, ...] = (
    Mutant(
        "fallback removed", without_fallback, automated_driving, _EXIT_IN_TRAFFIC, ("command_every_tick",)
    ),
    Mutant(
        "lane-change gaps near zero",
        reckless_lane_changes,
        automated_driving,
        _EXIT_IN_TRAFFIC,
        ("no_collision_at_fault", "rss_gap_to_follower"),
        5,  # the follower cut in front of, the slower car ahead that makes the ego brake, and the
        # traffic that brings them there: no proper subset of the five keeps the catch
    ),
    Mutant(
        "emergency below a non-interruptable branch",
        emergency_below_urban,
        automated_driving,
        _EMERGING,
        ("no_collision_at_fault",),
    ),
    Mutant(
        "cost without hysteresis",
        no_hysteresis,
        automated_driving,
        _URBAN_EXIT_IN_TRAFFIC,
        ("no_oscillation",),
    ),
    Mutant(
        "SafeStop's stop distance halved",
        safe_stop_alone_short_sighted,
        safe_stop_alone,
        _STOPPED_NEAR,
        ("no_collision_at_fault",),
    ),
)
"""Every mutant of the tester's own test."""
