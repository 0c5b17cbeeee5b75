"""Small hand-written CommonRoad documents for reader tests, built from parts so a test can swap one."""

from __future__ import annotations

HEADER_2020A = (
    '<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="ZAM_Test-1_1_T-1"'
    ' author="tests" affiliation="tests" source="tests" date="2024-01-01">'
)
HEADER_2018B = (
    '<commonRoad timeStepSize="0.1" commonRoadVersion="2018b" benchmarkID="ZAM_Test-1_1_T-1"'
    ' author="tests" affiliation="tests" source="tests" date="2018-01-01" tags="urban">'
)
LOCATION = (
    "<location><geoNameId>-999</geoNameId><gpsLatitude>999</gpsLatitude>"
    "<gpsLongitude>999</gpsLongitude></location><scenarioTags><urban/></scenarioTags>"
)


def point(x: float | str, y: float | str) -> str:
    return f"<point><x>{x}</x><y>{y}</y></point>"


def lanelet(
    lanelet_id: int = 1,
    *,
    left: tuple[tuple[float | str, float | str], ...] = ((0, 3), (10, 3)),
    right: tuple[tuple[float | str, float | str], ...] = ((0, 0), (10, 0)),
    extra: str = "",
    types: str = "<laneletType>urban</laneletType>",
) -> str:
    return (
        f'<lanelet id="{lanelet_id}">'
        f"<leftBound>{''.join(point(x, y) for x, y in left)}</leftBound>"
        f"<rightBound>{''.join(point(x, y) for x, y in right)}</rightBound>"
        f"{extra}{types}</lanelet>"
    )


def exact(tag: str, value: float | str) -> str:
    return f"<{tag}><exact>{value}</exact></{tag}>"


def state(time: int | str, x: float | str = 1.0, *, tag: str = "state") -> str:
    return (
        f"<{tag}><position>{point(x, 1.5)}</position>{exact('orientation', 0.0)}"
        f"{exact('time', time)}{exact('velocity', 10.0)}</{tag}>"
    )


def dynamic_obstacle(obstacle_id: int = 10, trajectory: str | None = None) -> str:
    if trajectory is None:
        trajectory = f"<trajectory>{state(1, 2.0)}{state(2, 3.0)}</trajectory>"
    return (
        f'<dynamicObstacle id="{obstacle_id}"><type>car</type>'
        "<shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>"
        f"{state(0, tag='initialState')}{trajectory}</dynamicObstacle>"
    )


def planning_problem(problem_id: int = 100, goal: str | None = None) -> str:
    if goal is None:
        goal = (
            "<goalState><time><intervalStart>10</intervalStart><intervalEnd>50</intervalEnd>"
            '</time><position><lanelet ref="1"/></position></goalState>'
        )
    return (
        f'<planningProblem id="{problem_id}"><initialState>'
        f"<position>{point(1.0, 1.5)}</position>{exact('orientation', 0.0)}"
        f"{exact('time', 0)}{exact('velocity', 10.0)}{exact('yawRate', 0.0)}"
        f"{exact('slipAngle', 0.0)}</initialState>{goal}</planningProblem>"
    )


def document(*parts: str, header: str = HEADER_2020A, location: str = LOCATION) -> bytes:
    body = "".join(parts)
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{header}\n{location}\n{body}\n</commonRoad>\n'.encode()


def valid_2020a(*extra: str) -> bytes:
    """A small valid 2020a document: one lanelet, one dynamic obstacle, one planning problem."""
    return document(lanelet(), *extra, dynamic_obstacle(), planning_problem())
