"""Prediction for the last-resort behaviors: where the objects will be, and whether the ego hits them.

``assess_collision`` predicts the objects along their lanes (or straight on), the ego along its path,
and answers the questions of EmergencyStop and EvadeObject (paper III-C): is a collision imminent,
can braking avoid it, can a lateral evasion, and what damage each option is expected to cause.
"""

from behaviors.prediction.collision import (
    ASSESSMENT_STEP,
    BRAKING_GRID,
    DEFAULT_HORIZON,
    DEFAULT_SEVERITY,
    EVADE_CLEARANCE,
    EVADE_DECELERATION,
    EVADE_OFFSETS,
    EVASION_RISK,
    IMMINENT_DECELERATION,
    IMMINENT_TTC,
    IMPACT_RESOLUTION,
    SEVERITY,
    CollisionAssessment,
    EgoPath,
    assess_collision,
    ego_path,
    evasive_lateral,
    evasive_length,
    full_braking,
    stopping_distance,
)

__all__ = [
    "ASSESSMENT_STEP",
    "BRAKING_GRID",
    "DEFAULT_HORIZON",
    "DEFAULT_SEVERITY",
    "EVADE_CLEARANCE",
    "EVADE_DECELERATION",
    "EVADE_OFFSETS",
    "EVASION_RISK",
    "IMMINENT_DECELERATION",
    "IMMINENT_TTC",
    "IMPACT_RESOLUTION",
    "SEVERITY",
    "CollisionAssessment",
    "EgoPath",
    "assess_collision",
    "ego_path",
    "evasive_lateral",
    "evasive_length",
    "full_braking",
    "stopping_distance",
]
