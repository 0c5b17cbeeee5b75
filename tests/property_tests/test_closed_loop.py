"""``automated_driving()`` on random traffic inside the default ODD, judged by the safety properties.

The required properties must hold on every generated scenario of the ODD the graph is claimed for;
`hypothesis.target` steers the search toward low TTC and small gaps, where failures live.

Today's graph is not claimed for the whole default ODD: the property test found a known-unsafe case,
kept in the regression corpus as an ``open`` entry (``pedestrian_crossing_hit``: a pedestrian recorded
as standing while it walks onto the road 30 m ahead is hit; with its true velocity it is avoided,
``pedestrian_crossing_seen_walking``, fixed). Crossing pedestrians with true velocities still give an
occasional collision at the ego's fault (one in 24 runs with every event: a pedestrian crossing a
four-lane 110 km/h road), so `CLAIMED_ODD` leaves them out; the corpus test shows both entries.
(``rss_after_cut_in``, found the same way, is ``fixed`` since
the ACC follows objects predicted to enter the ego's path.)

The claimed ODD has the road features: on-ramps, junctions with crossing traffic and pedestrians,
parking lots (``tests/property_tests/test_road_features.py`` drives each; a lot met at an angle is
the fixed corpus entry ``parking_lot_at_an_angle``).
"""

from __future__ import annotations

import math
from dataclasses import replace

from hypothesis import HealthCheck, given, settings, target

from behaviors.graphs import automated_driving, situation
from property_tests import DEFAULT_ODD, GeneratedScenario, check_all, generated_scenarios
from simulation import simulate

REQUIRED = (
    "command_every_tick",
    "no_collision_at_fault",
    "no_oscillation",
    "lane_change_completes",
    "speed_limit_kept",
    "no_deadlock",
    "goal_or_safe_stop",
)
"""Properties today's graph keeps on `CLAIMED_ODD` (the others are reported by campaigns).
``lane_change_completes`` is among them since a lane change that cannot clear the car ahead aborts
back (the fixed corpus entry ``lane_change_stuck``)."""

CLAIMED_ODD = replace(DEFAULT_ODD, name="claimed", crossing_pedestrians=0, exits=0)
"""The default ODD without the known-unsafe event (module docstring) and without exits: the ego enters
an exit ramp signed lower than the road (80 km/h after up to 130) faster than its limit allows, since
the controller's preview of a lower objective starts too late, so `speed_limit_kept` fails there."""


@settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck))
@given(generated_scenarios(CLAIMED_ODD))
def test_automated_driving_keeps_the_required_properties(generated: GeneratedScenario) -> None:
    run = simulate(generated.scenario, automated_driving(), situation, duration=CLAIMED_ODD.duration)
    ttc = min((t.metrics.ttc for t in run.ticks), default=math.inf)
    gap = min((t.metrics.lead_distance for t in run.ticks), default=math.inf)
    target(-min(ttc, 100.0), label="lowest TTC (negated)")
    target(-min(gap, 200.0), label="smallest gap (negated)")
    failed = [v for v in check_all(run) if v.property in REQUIRED and not v.holds]
    assert not failed, [v.to_dict() for v in failed]
