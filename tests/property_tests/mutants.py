"""Deliberately broken graphs: the property tests must catch every one of them.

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
from behaviors.cross_intersection import CrossIntersection
from behaviors.graphs import (
    automated_driving,
    avoid_collision_in_last_resort,
    highway_driving,
    parking,
    urban_driving,
)
from behaviors.out_of_domain_stop import OutOfDomainStop
from behaviors.safe_stop import SafeStop
from behaviors.situation import DOMAIN
from property_tests import DEFAULT_ODD, OperationalDesignDomain, Range
from scenario_library.commands import CorridorCommand, VirtualStop
from scenario_library.world import World

__all__ = ["MUTANTS", "Mutant"]


@dataclass(frozen=True, slots=True)
class Mutant:
    """A broken graph factory, the ODD slice it is tested on, and what should catch it."""

    name: str
    build: Callable[[], Any]
    odd: OperationalDesignDomain
    caught_by: tuple[str, ...]


def without_fallback() -> PriorityArbitrator:
    """The root of `automated_driving` without its SafeStop fallback."""
    root = PriorityArbitrator("AUTOMATED_DRIVING", domain=DOMAIN)
    root.add(OutOfDomainStop(), interruptable=True)
    root.add(avoid_collision_in_last_resort(), interruptable=True)
    root.add(parking(), interruptable=True)
    root.add(CrossIntersection(), interruptable=True)
    root.add(urban_driving(), interruptable=True)
    root.add(highway_driving(), interruptable=True)
    return root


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
    """The emergency branch ranked below a non-interruptable urban branch."""
    root = PriorityArbitrator("AUTOMATED_DRIVING", domain=DOMAIN)
    root.add(OutOfDomainStop(), interruptable=True)
    root.add(parking(), interruptable=True)
    root.add(CrossIntersection(), interruptable=True)
    root.add(urban_driving(), interruptable=False)
    root.add(highway_driving(), interruptable=False)
    root.add(avoid_collision_in_last_resort(), interruptable=True)
    root.add(SafeStop(), interruptable=True, fallback=True)
    return root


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


_DENSE = replace(
    DEFAULT_ODD, lanes=Range(2, 3, "lanes"), density=Range(2.0, 3.0, "vehicles per lane and 100 m")
)
_STOPPED = replace(
    DEFAULT_ODD,
    lanes=Range(1, 1, "lanes"),
    stopped_vehicles=1,
    density=Range(0.0, 0.0, "vehicles"),
    curves=False,
)

MUTANTS: tuple[Mutant, ...] = (
    Mutant("fallback removed", without_fallback, DEFAULT_ODD, ("command_every_tick",)),
    Mutant(
        "lane-change gaps near zero",
        reckless_lane_changes,
        _DENSE,
        ("no_collision_at_fault",),
    ),
    Mutant(
        "emergency below a non-interruptable branch",
        emergency_below_urban,
        _STOPPED,
        ("no_collision_at_fault",),
    ),
    Mutant("cost without hysteresis", no_hysteresis, _DENSE, ("no_oscillation",)),
    Mutant(
        "SafeStop's stop distance halved", safe_stop_alone_short_sighted, _STOPPED, ("no_collision_at_fault",)
    ),
)
"""Every mutant of the tester's own test."""
