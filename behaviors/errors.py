"""The root of every error the driving behaviors raise, so a caller can catch them all at once."""

from __future__ import annotations

__all__ = ["BehaviorError"]


class BehaviorError(Exception):
    """A behavior's command, planner or situation extraction could not produce its result."""
