"""Errors and warnings of the CommonRoad reader and writer.

A warning is a value (it ends up in ``Scenario.warnings``); an error is an exception naming the same
place: file, line and element, so a user can open the file and see what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass

from scenario_library.errors import ScenarioLibraryError

__all__ = ["ScenarioFormatError", "ScenarioWarning", "ScenarioWriteError"]


def _place(path: str | None, line: int | None, element: str | None) -> str:
    parts = [path or "<input>"]
    if line is not None:
        parts.append(f"line {line}")
    if element:
        parts.append(f"<{element}>")
    return ", ".join(parts)


@dataclass(frozen=True, slots=True)
class ScenarioWarning:
    """A breach of the CommonRoad format that the lenient reader accepted."""

    path: str
    line: int | None
    element: str
    message: str

    def __str__(self) -> str:
        return f"{_place(self.path, self.line, self.element)}: {self.message}"


class ScenarioFormatError(ScenarioLibraryError, ValueError):
    """A CommonRoad file that cannot be read (or a breach that strict reading refuses).

    Attributes
    ----------
    path, line, element:
        Where the problem is; ``line`` and ``element`` are ``None`` when the problem concerns the
        whole file (size, syntax before the first element).
    reason:
        What is wrong, without the place.
    """

    def __init__(
        self,
        reason: str,
        *,
        path: str | None = None,
        line: int | None = None,
        element: str | None = None,
    ) -> None:
        self.reason = reason
        self.path = path
        self.line = line
        self.element = element
        super().__init__(f"{_place(path, line, element)}: {reason}")

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild_format_error, (self.reason, self.path, self.line, self.element))


def _rebuild_format_error(
    reason: str, path: str | None, line: int | None, element: str | None
) -> ScenarioFormatError:
    return ScenarioFormatError(reason, path=path, line=line, element=element)


class ScenarioWriteError(ScenarioLibraryError, ValueError):
    """A model that cannot be written as CommonRoad 2020a (for example a missing lanelet)."""
