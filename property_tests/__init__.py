"""Property-based scenario testing: random traffic inside an ODD, safety properties in closed loop.

- `OperationalDesignDomain`, `Range`, `DEFAULT_ODD` (``odd``): where the graph is meant to drive, as data.
- `roads`, `traffic`, `scenarios`, `generated_scenarios`, `build_scenario` (``strategies``): Hypothesis
  strategies producing CommonRoad scenarios with a planning problem, shrinking toward simple ones.
- `PROPERTIES`, `Verdict`, `check_all`, `rss_safe_distance` (``properties``): the safety criteria a
  closed-loop run is judged by.
"""

from property_tests.errors import PropertyTestError
from property_tests.odd import DEFAULT_ODD, OddError, OperationalDesignDomain, Range
from property_tests.properties import (
    PROPERTIES,
    RSS,
    Property,
    RSSParameters,
    Verdict,
    check_all,
    rss_safe_distance,
)
from property_tests.strategies import (
    Actor,
    GeneratedScenario,
    RoadSpec,
    TrafficSpec,
    build_scenario,
    generated_scenarios,
    roads,
    scenarios,
    traffic,
)

__all__ = [
    "DEFAULT_ODD",
    "PROPERTIES",
    "RSS",
    "Actor",
    "GeneratedScenario",
    "OddError",
    "OperationalDesignDomain",
    "Property",
    "PropertyTestError",
    "RSSParameters",
    "Range",
    "RoadSpec",
    "TrafficSpec",
    "Verdict",
    "build_scenario",
    "check_all",
    "generated_scenarios",
    "roads",
    "rss_safe_distance",
    "scenarios",
    "traffic",
]
