"""The root error of the safety-case package."""

from __future__ import annotations

__all__ = ["ReportError"]


class ReportError(Exception):
    """Root of every error raised by :mod:`reports`."""
