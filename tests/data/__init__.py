"""The test data kept in the repository: real CommonRoad files, the official XML schemas and a JUnit schema.

Each folder has a ``SOURCES.txt`` naming every file's origin, commit and licence; the licence texts lie
in ``licences/``. A bare clone carries all of it, so no test depends on anything beside the checkout.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "COMMONROAD_DIR",
    "DATA_DIR",
    "JUNIT_XSD",
    "XSD_2018B",
    "XSD_2020A",
    "XSD_DIR",
    "commonroad_file",
    "commonroad_files",
]

DATA_DIR = Path(__file__).resolve().parent
COMMONROAD_DIR = DATA_DIR / "commonroad"
XSD_DIR = DATA_DIR / "commonroad-xsd"
XSD_2020A = XSD_DIR / "XML_commonRoad_XSD_2020a.xsd"
XSD_2018B = XSD_DIR / "XML_commonRoad_XSD_2018b.xsd"
JUNIT_XSD = DATA_DIR / "junit-xsd" / "junit-10.xsd"
"""The Jenkins xunit-plugin JUnit schema, which CI servers' JUnit readers follow."""


def commonroad_files(*, planning_problem: bool = False, lanelets: bool = False) -> list[Path]:
    """The real CommonRoad files of the test data, sorted by name.

    ``planning_problem`` / ``lanelets`` keep only files that have one (a plain text test, so that
    parametrised tests select their files instead of skipping the others).
    """
    files = sorted(COMMONROAD_DIR.glob("*.xml"))
    if planning_problem:
        files = [f for f in files if b"<planningProblem" in f.read_bytes()]
    if lanelets:
        files = [f for f in files if b"<lanelet " in f.read_bytes()]
    return files


def commonroad_file(name: str) -> Path:
    """One real CommonRoad file by name; a missing one is an error, never a skip."""
    path = COMMONROAD_DIR / name
    if not path.is_file():
        raise FileNotFoundError(f"test data file {path} is missing from the repository")
    return path
