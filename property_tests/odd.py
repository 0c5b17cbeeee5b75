"""The operational design domain (ODD) as data: the parameter ranges scenario generation may use.

One `OperationalDesignDomain` object feeds three users: the Hypothesis strategies draw every
parameter from its ranges, coverage sorts generated scenarios into the cells of its grid, and the
safety-case report lists it as the context the argument holds in. Units are SI except the speed
limits, which roads are signed in (km/h); `Range.kmh` is the one conversion.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from property_tests.errors import PropertyTestError

__all__ = [
    "DEFAULT_ODD",
    "URBAN_LIMIT",
    "OddError",
    "OperationalDesignDomain",
    "Range",
]


class OddError(PropertyTestError):
    """An ODD whose ranges are empty, reversed or not finite; the message names the parameter."""


@dataclass(frozen=True, slots=True)
class Range:
    """A closed interval ``[low, high]`` with its unit; ``bins`` cells for coverage.

    Examples
    --------
    >>> Range(30.0, 130.0, "km/h", bins=4).cell(55.0)
    1
    >>> Range(1, 4, "lanes").cell(4)
    3
    """

    low: float
    high: float
    unit: str = ""
    bins: int = 4

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high)) or self.low > self.high:
            raise OddError(f"range [{self.low}, {self.high}] {self.unit} is empty or not finite")
        if self.bins < 1:
            raise OddError(f"range [{self.low}, {self.high}] {self.unit}: bins must be >= 1, got {self.bins}")

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the range (NaN never does)."""
        return self.low <= value <= self.high

    def cell(self, value: float) -> int:
        """The coverage cell (0 .. bins-1) of ``value``; values outside are clipped to the end cells."""
        if self.high == self.low:
            return 0
        share = (value - self.low) / (self.high - self.low)
        return min(self.bins - 1, max(0, int(share * self.bins)))

    def edges(self) -> tuple[float, ...]:
        """The ``bins + 1`` cell boundaries."""
        width = (self.high - self.low) / self.bins
        return tuple(self.low + k * width for k in range(self.bins + 1))


@dataclass(frozen=True, slots=True)
class OperationalDesignDomain:
    """Where the graph is meant to drive, as ranges generation may draw from.

    Roads run in one direction with ``lanes`` parallel lanes, straight or with one bend of radius
    ``curve_radius``; traffic is IDM/MOBIL vehicles at ``density`` per lane and 100 m, with speeds a
    share of the limit; events (cut-ins, hard-braking leaders, stopped vehicles, crossing
    pedestrians, vehicles that come into view standing in the rightmost lane ``emerging_gap``
    seconds ahead) are each allowed or not and bounded in number. The default gaps of emerging
    vehicles leave room to stop by full braking (2.5 s at 36 m/s is 90 m, full braking needs 81 m):
    the domain claims avoidable events only, as RSS does. With ``exits`` a road may end in
    an exit: an exit lane opens on the right after ``road_length`` metres and the goal lies on its
    ramp, so the route needs lane changes to the right through the traffic.

    Road features, each allowed up to its count (a road has at most one of each, 0 forbids it):
    a road starts plain, with an ``on_ramps`` on-ramp (a ramp from the right into an acceleration
    lane of ``on_ramp_length`` that ends; the ego may start on the ramp and must merge, or drive
    the road while up to ``ramp_vehicles`` vehicles come off the ramp into its right lane) or with a
    ``junctions`` junction ``junction_distance`` ahead of the ego (a crossing road, regulated by a
    yield sign or by right before left, with up to ``crossing_vehicles`` vehicles at
    ``crossing_speed`` and up to ``junction_pedestrians`` pedestrians crossing the ego's way); it
    ends plain, in an exit or at a ``parking_lots`` parking lot (a low-speed access lane signed
    ``parking_speed_limit`` into a lot of ten spots, up to ``parked_vehicles`` of them taken and
    ``lot_pedestrians`` walking across its aisle; the goal is a free spot, the ego may start on the
    access). With ``garage_starts`` the ego may instead start parked, nose in, in a spot of a lot
    of the same kind before the start of an urban road without another feature (up to
    ``parked_vehicles`` cars and ``lot_pedestrians`` walkers beside it), and must leave it onto the
    road's right lane (the graph's LeaveGarage); such a run has no ``ego_speed``. Junctions and
    lots are urban (limits below 80 km/h), as the graph's CrossIntersection and parking branch
    are. Without features (the default of a narrow ODD) the draws are those of a plain road, so
    shrinking goes toward none of them.
    """

    name: str = "highway-and-arterial"
    lanes: Range = Range(1, 4, "lanes", 4)
    road_length: Range = Range(300.0, 900.0, "m", 3)
    curve_radius: Range = Range(150.0, 1500.0, "m", 3)
    curves: bool = True
    speed_limit: Range = Range(30.0, 130.0, "km/h", 4)
    density: Range = Range(0.0, 3.0, "vehicles per lane and 100 m", 3)
    traffic_speed: Range = Range(0.4, 1.0, "share of the limit", 3)
    ego_speed: Range = Range(0.3, 1.0, "share of the limit", 3)
    time_headway: Range = Range(1.0, 2.5, "s", 3)
    max_vehicles: int = 12
    cut_ins: int = 1
    hard_braking: Range = Range(2.0, 6.0, "m/s^2", 2)
    hard_braking_leaders: int = 1
    stopped_vehicles: int = 1
    crossing_pedestrians: int = 1
    emerging_vehicles: int = 1
    emerging_gap: Range = Range(2.5, 4.0, "s at the ego's speed", 2)
    exits: int = 1
    on_ramps: int = 1
    on_ramp_length: Range = Range(100.0, 250.0, "m", 2)
    ramp_vehicles: int = 1
    junctions: int = 1
    junction_distance: Range = Range(60.0, 200.0, "m from the ego's start", 2)
    crossing_vehicles: int = 2
    crossing_speed: Range = Range(20.0, 50.0, "km/h", 2)
    junction_pedestrians: int = 1
    parking_lots: int = 1
    parking_speed_limit: Range = Range(10.0, 30.0, "km/h", 2)
    parked_vehicles: int = 6
    lot_pedestrians: int = 1
    garage_starts: int = 1
    every_event: bool = False
    """Each event the domain allows happens at least once (an exit included): for focused slices,
    on plain roads unless ``every_feature`` asks for the road features too."""
    every_feature: bool = False
    """Each road feature the domain allows is there where the road can have it (a junction on an
    urban road, else an on-ramp; a parking lot on an urban road without an exit), the ego starting
    on the ramp or at the lot: for focused slices."""
    duration: float = 20.0

    def __post_init__(self) -> None:
        if not 1 <= self.lanes.low <= self.lanes.high <= 6:
            raise OddError(f"lanes must lie in [1, 6], got [{self.lanes.low}, {self.lanes.high}]")
        if self.speed_limit.low <= 0:
            raise OddError(f"speed_limit must be positive, got {self.speed_limit.low} km/h")
        for name in (
            "max_vehicles",
            "cut_ins",
            "hard_braking_leaders",
            "stopped_vehicles",
            "crossing_pedestrians",
            "emerging_vehicles",
            "exits",
            "crossing_vehicles",
            "junction_pedestrians",
            "ramp_vehicles",
            "parked_vehicles",
            "lot_pedestrians",
        ):
            if getattr(self, name) < 0:
                raise OddError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("on_ramps", "junctions", "parking_lots", "garage_starts"):
            if not 0 <= getattr(self, name) <= 1:
                raise OddError(f"{name} must be 0 or 1 (one per road at most), got {getattr(self, name)}")
        if self.parked_vehicles > 9:
            raise OddError(f"parked_vehicles must be <= 9 (a lot has ten spots), got {self.parked_vehicles}")
        if self.parking_speed_limit.low <= 0:
            raise OddError(f"parking_speed_limit must be positive, got {self.parking_speed_limit.low} km/h")
        if self.crossing_speed.low <= 0:
            raise OddError(f"crossing_speed must be positive, got {self.crossing_speed.low} km/h")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise OddError(f"duration must be finite and positive, got {self.duration}")

    def ranges(self) -> Iterator[tuple[str, Range]]:
        """Every ranged parameter with its name, in declaration order."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, Range):
                yield f.name, value

    def axes(self) -> Iterator[tuple[str, Range, bool]]:
        """The coverage grid's axes in cell order: each scenario-level range with its name and
        whether a scenario may lack it (``-1`` in its cell: a straight road has no curve radius, a
        garage start no ego speed). Ranges drawn per vehicle (`_PER_VEHICLE`) are no axes: a
        scenario has many values of them."""
        for name, r in self.ranges():
            if name not in _PER_VEHICLE:
                lacking = any(getattr(self, switch) for switch in _LACKED_WITH.get(name, ()))
                yield name, r, name in _OPTIONAL or lacking

    def cell(self, parameters: Mapping[str, float]) -> tuple[int, ...]:
        """The coverage cell of a scenario's parameters: one index per grid axis (`axes`), ``-1``
        where the scenario has no such parameter."""
        return tuple(r.cell(parameters[name]) if name in parameters else -1 for name, r, _ in self.axes())

    def cell_count(self) -> int:
        """How many cells the grid has: each axis's bins, and one more on an axis a scenario may
        lack; an axis whose feature this ODD forbids has only its ``-1``."""
        return math.prod(len(values) for _, values in self.values())

    def values(self) -> list[tuple[str, tuple[int, ...]]]:
        """Each grid axis with the values its cells can hold: its bins where this ODD allows the
        axis, and ``-1`` where a scenario may lack it (the cell indices `cell` gives)."""
        found = []
        for name, r, optional in self.axes():
            allowed = all(getattr(self, switch) for switch in _OPTIONAL.get(name, ()))
            found.append((name, (*(range(r.bins) if allowed else ()), *((-1,) if optional else ()))))
        return found

    def compatible(self, first: str, a: int, second: str, b: int) -> bool:
        """Whether a scenario can show value ``a`` on axis ``first`` beside ``b`` on ``second``: a
        road starts with an on-ramp or a junction, not both, and junctions and lots are urban
        (limits below `URBAN_LIMIT`), as the strategies draw them; a garage start (no ego speed)
        is on an urban road without an on-ramp, a junction or a lot at its end."""
        present = {first: a, second: b}
        if present.get("ego_speed", 0) < 0:
            if any(present.get(n, -1) >= 0 for n in _NOT_WITH_GARAGE):
                return False
            if "speed_limit" in present:
                return self.speed_limit.edges()[present["speed_limit"]] < URBAN_LIMIT
        if all(present.get(n, -1) >= 0 for n in ("on_ramp_length", "junction_distance")):
            return False
        if all(present.get(n, -1) >= 0 for n in ("on_ramp_length", "crossing_speed")):
            return False
        if "speed_limit" in present and any(present.get(n, -1) >= 0 for n in _URBAN_ONLY):
            low = self.speed_limit.edges()[present["speed_limit"]]
            return low < URBAN_LIMIT
        return True

    def pair_count(self) -> int:
        """How many pairs of values of two grid axes a scenario of this ODD can show (2-way
        combinatorial coverage's total): every pair `compatible` allows."""
        axes = self.values()
        return sum(
            self.compatible(x, a, y, b)
            for (x, xs), (y, ys) in itertools.combinations(axes, 2)
            for a in xs
            for b in ys
        )

    def violations(self, parameters: Mapping[str, float]) -> list[str]:
        """Parameters of a scenario that lie outside this ODD, each as ``name=value not in [lo, hi]``."""
        found = []
        for name, r in self.ranges():
            if name in parameters and not r.contains(float(parameters[name])):
                found.append(f"{name}={parameters[name]} not in [{r.low}, {r.high}] {r.unit}")
        return found

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description, for reports and campaign databases."""
        return asdict(self)


URBAN_LIMIT = 80.0
"""Speed limit (km/h) below which a road is urban: only urban roads have junctions and lots."""

_URBAN_ONLY = ("junction_distance", "crossing_speed", "parking_speed_limit")
"""Grid axes only urban roads have."""

_NOT_WITH_GARAGE = ("on_ramp_length", "junction_distance", "crossing_speed", "parking_speed_limit")
"""Grid axes of the road features a road with a garage start has none of."""

_LACKED_WITH: Mapping[str, tuple[str, ...]] = {"ego_speed": ("garage_starts",)}
"""Grid axes every scenario has but those of a feature these ODD switches allow: a car parked in a
garage starts at rest, drawn at no share of a limit."""

_PER_VEHICLE = frozenset({"traffic_speed", "time_headway", "hard_braking"})
"""Ranges each vehicle draws a value from: no coverage axes."""

_OPTIONAL: Mapping[str, tuple[str, ...]] = {
    "curve_radius": ("curves",),
    "emerging_gap": ("emerging_vehicles",),
    "on_ramp_length": ("on_ramps",),
    "junction_distance": ("junctions",),
    "crossing_speed": ("junctions", "crossing_vehicles"),
    "parking_speed_limit": ("parking_lots",),
}
"""Grid axes a scenario may lack, each with the ODD switches that must allow it."""

DEFAULT_ODD = OperationalDesignDomain()
"""The ODD the built-in campaigns and the README's examples use."""
