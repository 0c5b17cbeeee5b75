"""The root of every error the property tests raise, so a caller can catch them all at once."""

from __future__ import annotations

__all__ = ["PropertyTestError"]


class PropertyTestError(ValueError):
    """Bad property-test input: an ODD out of its own bounds, a corpus entry or campaign database that
    does not fit. A `ValueError`, as every such error is a bad input value."""
