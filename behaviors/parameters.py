"""Every tunable constant of the driving behaviors, in SI units, in one place.

The paper's cost constants are given in km/h; they are converted here, once.
"""

from __future__ import annotations

__all__ = [
    "B_FRONT",
    "B_GAP",
    "CORRIDOR_HORIZON",
    "DAMAGE_HYSTERESIS",
    "D_EXIT",
    "D_INTERSECTION",
    "D_MAX_LANE_CHANGE",
    "D_MIN_AHEAD",
    "D_MIN_BEHIND",
    "FRICTION_DECELERATION",
    "GAP_CAP",
    "GAP_HIGH",
    "GAP_LOW",
    "HEADING_TOLERANCE_PARKING",
    "HIGHWAY_DEFAULT_SPEED",
    "HIGHWAY_HYSTERESIS",
    "J_LC_MANEUVER",
    "J_LC_NEEDED",
    "KMH",
    "LANE_CHANGES_ROUTE_LOST",
    "LANE_CHANGE_START",
    "PEDESTRIAN_HORIZON",
    "PEDESTRIAN_MARGIN",
    "ROUTE_END_DISTANCE",
    "RSS_ACCEL_MAX",
    "RSS_BRAKE_MAX",
    "RSS_BRAKE_MIN",
    "RSS_MAX_SPEED",
    "RSS_RESPONSE_EGO",
    "RSS_RESPONSE_OTHER",
    "R_MAX_PARKING",
    "R_MIN_FREESPACE",
    "R_MIN_PARKING",
    "SAFE_STOP_DECELERATION",
    "STANDSTILL_SPEED",
    "STOP_DECELERATION",
    "TTC_CAP",
    "TTC_MIN_AHEAD",
    "TTC_MIN_BEHIND",
    "T_GAP_AHEAD",
    "T_GAP_AHEAD_KEEP",
    "T_GAP_BEHIND",
    "T_INDICATE",
    "URBAN_DEFAULT_SPEED",
    "URBAN_HYSTERESIS",
    "V_MAX_PARKING",
]

KMH = 1.0 / 3.6
"""One km/h in m/s."""

# --- urban cost (paper IV-B) --------------------------------------------------------------------------
J_LC_NEEDED = 10.0 * KMH
"""Cost of each lane change still needed to follow the route after a maneuver (m/s)."""
J_LC_MANEUVER = 5.0 * KMH
"""Penalty of a lane-change maneuver itself (m/s)."""
URBAN_HYSTERESIS = 2.0 * KMH
"""URBAN_DRIVING keeps its active option unless a rival is cheaper by more than this (m/s)."""
HIGHWAY_HYSTERESIS = 3.0 * KMH
"""HIGHWAY_DRIVING's hysteresis (m/s)."""
DAMAGE_HYSTERESIS = 0.5
"""AVOID_COLLISION_IN_LAST_RESORT's hysteresis on expected damage (dimensionless)."""
LANE_CHANGES_ROUTE_LOST = 20
"""``n_LCNeeded`` charged to a maneuver that ends off the route's corridor: the route is lost there."""
STOP_DECELERATION = 2.0
"""Deceleration (m/s^2) assumed at a corridor's end when estimating v_hat."""

# --- corridors ----------------------------------------------------------------------------------------
CORRIDOR_HORIZON = 250.0
"""How far ahead (m) maneuver corridors reach."""
D_MAX_LANE_CHANGE = 60.0
"""A lane-change corridor cuts the ego lane after this distance (m), enforcing the change."""

URBAN_DEFAULT_SPEED = 50.0 * KMH
"""Velocity objective (m/s) on urban lanelets without a known speed limit."""
HIGHWAY_DEFAULT_SPEED = 130.0 * KMH
"""Velocity objective (m/s) on highway lanelets without a known speed limit (the advisory speed)."""

# --- lane-change gaps (paper III-C ChangeLane) -----------------------------------------------------
D_MIN_AHEAD = 5.0
"""Minimum bumper gap (m) to the leader in the target lane."""
D_MIN_BEHIND = 15.0
"""Minimum bumper gap (m) to the follower in the target lane."""
TTC_MIN_AHEAD = 3.0
"""Minimum time to collision (s) with the leader in the target lane."""
TTC_MIN_BEHIND = 3.0
"""Minimum time to collision (s) with the follower in the target lane."""
T_GAP_AHEAD = 2.0
"""Speed-dependent part of the gap ahead: metres per m/s of ego speed."""
T_GAP_AHEAD_KEEP = 1.5
"""The gap ahead a started lane change keeps to (metres per m/s of ego speed): below `T_GAP_AHEAD`, so
that the gap condition has a hysteresis and an ego speed wobbling at its boundary neither starts and
drops a change tick by tick nor aborts it."""
LANE_CHANGE_START = 1.5
"""A lane change counts as begun (committed) this long (s) after its turn signal comes on, before its
shape reaches the lane boundary."""
T_GAP_BEHIND = 4.0
"""Speed-dependent part of the gap behind: metres per m/s of the follower's speed."""
B_GAP = 4.0
"""Braking (m/s^2) of the rear car assumed by the quadratic part of the gap conditions."""
B_FRONT = 8.0
"""Braking (m/s^2) credited to the front car by the quadratic part of the gap conditions."""

T_INDICATE = 3.0
"""IndicateIntention keeps the turn signal on this long (s) before MergeIntoGap may merge: the usual
rule of thumb for signalling a lane change (about five flashes)."""

# --- parking (paper III-C ParkNearGoal) ----------------------------------------------------------
V_MAX_PARKING = 0.3
"""ParkNearGoal needs the ego near standstill: below this speed (m/s)."""
R_MAX_PARKING = 40.0
"""...and the parking spot closer than this (m)."""
R_MIN_FREESPACE = 6.0
"""...and no dynamic object within this radius (m)."""
R_MIN_PARKING = 0.5
"""Parking is complete within this distance (m) of the parking pose."""
HEADING_TOLERANCE_PARKING = 0.15
"""...and this heading error (rad)."""

# --- route end, intersections ------------------------------------------------------------------------
ROUTE_END_DISTANCE = 8.0
"""The ego counts as at the end of its route within this distance (m)."""
D_INTERSECTION = 40.0
"""CrossIntersection takes over this far (m) before an intersection."""
PEDESTRIAN_HORIZON = 5.0
"""CrossIntersection waits at the entry for a pedestrian who walks onto its way across within this (s)."""
PEDESTRIAN_MARGIN = 0.5
"""...that way being the route's lanelets through the intersection widened by this (m) each side."""

# --- highway ------------------------------------------------------------------------------------------
D_EXIT = 400.0
"""ExitFromHighway becomes invocable this far (m) before the exit lane ends."""

# --- emergency ---------------------------------------------------------------------------------------
FRICTION_DECELERATION = 8.0
"""Friction-limited deceleration (m/s^2): what full braking achieves on a dry road (about 0.8 g).

The one full-braking figure of the behaviors: EmergencyStop brakes at it, the collision assessment's
"avoidable by braking" and SafeStop's "could stop for it" assume no more. It equals the RSS b_max
(`RSS_BRAKE_MAX`) the lane-change lemma credits a front car with, so that the proof and the driving
agree; the vehicle model's acceleration bound (11.5 m/s^2, above 1 g) is not a braking promise.
"""
TTC_CAP = 1000.0
"""The placeholder (s) a TTC carries when it is not finite (nothing there, or not closing in)."""
GAP_CAP = 1000.0
"""The placeholder (m) a gap or distance carries when nothing is there."""
GAP_LOW = -30.0
"""Lower bound (m) of bumper gaps: negative while an object overlaps the ego along the lane."""
GAP_HIGH = 1e5
"""Upper bound (m) of bumper gaps and distances ahead."""
SAFE_STOP_DECELERATION = 3.0
"""SafeStop's comfortable deceleration (m/s^2)."""
STANDSTILL_SPEED = 0.1
"""Below this speed (m/s) a stop is complete (the out-of-domain reaction ends there)."""

# --- Responsibility-Sensitive Safety (RSS) defaults, for the lane-change lemma ----------------------
RSS_RESPONSE_EGO = 1.0
"""Response time (s) of the ego as the rear car."""
RSS_RESPONSE_OTHER = 2.0
"""Response time (s) of another car as the rear car."""
RSS_ACCEL_MAX = 3.5
"""Maximum acceleration (m/s^2) of the rear car during its response time."""
RSS_BRAKE_MIN = 4.0
"""Minimum braking (m/s^2) of the rear car after its response time."""
RSS_BRAKE_MAX = FRICTION_DECELERATION
"""Maximum braking (m/s^2) of the front car."""
RSS_MAX_SPEED = 36.0
"""Speeds (m/s) up to which the lane-change lemma is proven."""
