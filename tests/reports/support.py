"""Builders the report tests share."""

from __future__ import annotations

from arbitration import TRUE, Behavior


def leaf(name: str) -> Behavior:
    """A behavior that always applies and commands its own name: a node to draw, not to drive."""
    return Behavior(name, TRUE, command=lambda context: name)
