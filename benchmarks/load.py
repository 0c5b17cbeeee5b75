"""Load time of CommonRoad files: this project's reader against ``commonroad-io``, like for like.

Run ``python benchmarks/load.py [--repeat N] [FILES...]``; without files it measures the real
CommonRoad files kept in ``tests/data/commonroad``. A benchmark, not a test: it asserts nothing.

What each side builds inside the timed region:

- ``commonroad-io``: ``CommonRoadFileReader(path).open()``, which builds the scenario and, at load
  time, a shapely polygon per lanelet, the lanelet network's STRtree over them, a shapely polygon
  per polygon obstacle shape and per polygon occupancy of a set-based prediction, and a shapely
  point as the centre of each rectangle and circle occupancy.
- ours: ``read(path)`` (with every plausibility and lexical check), then the same geometry: each
  lanelet's ``polygon`` (``lanelet_polygons``, all at once, invalid ones made valid), a
  ``shapely.STRtree`` over them, the ``geometry()`` of every polygon obstacle shape and polygon
  occupancy (``polygon_geometries``, all at once), a shapely point per rectangle and circle
  occupancy centre (``shapely.points``, all at once); ours builds geometry lazily, so here it is
  forced.

Files are grouped by kind, classified by content and printed with the file: ``2018b`` (declared
version), ``set-based`` (a 2020a file with occupancy sets), ``obstacles`` (more elements in
obstacles, most of them trajectories, than in lanelets) and ``lanelet maps`` (the rest). The ratio
is commonroad-io's time over ours, per file, per kind and overall (sums of the medians). The two
sides take turns in every round, so that a change in the machine's load affects both alike; a bare
``lxml.etree.parse`` of each file is timed in a pass of its own, for reference. Figures go to
``benchmarks/results/load.json``.
"""

from __future__ import annotations

import argparse
import gc
import logging
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data" / "commonroad"
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402
import shapely  # noqa: E402
from lxml import etree  # noqa: E402

from benchmarks._results import write_results  # noqa: E402
from scenario_library.commonroad import (  # noqa: E402
    Polygon,
    Scenario,
    ScenarioFormatError,
    ShapeGroup,
    lanelet_polygons,
    polygon_geometries,
    read,
)

KINDS = ("lanelet maps", "obstacles", "set-based", "2018b")


def kind_of(path: Path) -> str:
    """The kind of content of a CommonRoad file (see the module docstring)."""
    root = etree.parse(str(path)).getroot()
    if root.get("commonRoadVersion") == "2018b":
        return "2018b"
    if root.find(".//occupancySet") is not None:
        return "set-based"
    in_lanelets = sum(1 for lanelet in root.iterchildren("lanelet") for _ in lanelet.iter())
    in_obstacles = sum(1 for child in root if str(child.tag).endswith("bstacle") for _ in child.iter())
    return "obstacles" if in_obstacles > in_lanelets else "lanelet maps"


def build_geometry(scenario: Scenario) -> shapely.STRtree:
    """What commonroad-io builds at load time and ours lazily (see the module docstring), each
    kind of geometry in one vectorised call."""
    polygons: list[Polygon] = []
    centers: list[np.ndarray] = []
    for obstacle in scenario.obstacles.values():
        for occupancy in obstacle.occupancy_set:
            shape = occupancy.shape
            for part in shape.shapes if isinstance(shape, ShapeGroup) else (shape,):
                if isinstance(part, Polygon):
                    polygons.append(part)
                else:
                    centers.append(part.center)
        if isinstance(obstacle.shape, Polygon):
            polygons.append(obstacle.shape)
    polygon_geometries(polygons)
    if centers:
        shapely.points(np.array(centers))
    return shapely.STRtree(lanelet_polygons(scenario.lanelets.values()))


def load_ours(path: Path) -> object:
    return build_geometry(read(path))


def _commonroad_io_loader(path: Path) -> Callable[[], object] | None:
    try:
        from commonroad.common.file_reader import CommonRoadFileReader
    except ImportError:
        return None

    def load() -> object:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return CommonRoadFileReader(str(path)).open()

    return load


def _medians(loads: list[Callable[[], object]], repeat: int) -> list[float]:
    """Median seconds of each load; the loads take turns in every round."""
    for load in loads:
        load()
    times: list[list[float]] = [[] for _ in loads]
    for _ in range(repeat):
        for load, samples in zip(loads, times, strict=True):
            gc.collect()
            start = time.perf_counter()
            load()
            samples.append(time.perf_counter() - start)
    return [statistics.median(samples) for samples in times]


def _row(label: str, bare: float, ours: float, theirs: float) -> str:
    return f"{label:57} {bare * 1e3:8.2f} {ours * 1e3:8.2f} {theirs * 1e3:9.2f} {theirs / ours:5.1f}x"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("files", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=15, help="timed loads per file and reader")
    args = parser.parse_args(argv)
    files = args.files or sorted(DATA.glob("*.xml"))
    missing = [path for path in files if not path.is_file()]
    if not files or missing:
        print("no files found" if not files else "not found: " + ", ".join(map(str, missing)))
        return 1

    logging.disable(logging.CRITICAL)
    print(f"{'file':44} {'kind':12} {'size':>8} {'lxml ms':>8} {'ours ms':>8} {'cr-io ms':>9} {'ratio':>6}")
    per_file: dict[str, Any] = {}
    totals: dict[str, list[float]] = {kind: [0.0, 0.0, 0.0] for kind in KINDS}
    for path in files:
        try:
            load_ours(path)
        except ScenarioFormatError as error:
            print(f"{path.name:44} not readable: {error}")
            continue
        loader = _commonroad_io_loader(path)
        if loader is not None:
            try:
                loader()
            except Exception as error:  # commonroad-io failing on a file is a finding, not a crash
                print(f"{path.name:44} commonroad-io fails: {type(error).__name__}: {error}")
                loader = None
        if loader is None:
            continue
        kind = kind_of(path)
        (bare,) = _medians([lambda p=path: etree.parse(str(p))], args.repeat)  # type: ignore[misc]
        ours, theirs = _medians([lambda p=path: load_ours(p), loader], args.repeat)  # type: ignore[misc]
        for index, value in enumerate((bare, ours, theirs)):
            totals[kind][index] += value
        per_file[path.name] = {
            "kind": kind,
            "lxml_ms": bare * 1e3,
            "ours_ms": ours * 1e3,
            "cr_io_ms": theirs * 1e3,
        }
        print(
            f"{path.name:44} {kind:12} {path.stat().st_size:8d} {bare * 1e3:8.2f} {ours * 1e3:8.2f} "
            f"{theirs * 1e3:9.2f} {theirs / ours:5.1f}x"
        )
    per_kind: dict[str, Any] = {}
    print()
    for kind in KINDS:
        bare, ours, theirs = totals[kind]
        if ours:
            per_kind[kind] = {"ours_ms": ours * 1e3, "cr_io_ms": theirs * 1e3, "ratio": theirs / ours}
            print(_row(f"kind: {kind}", bare, ours, theirs))
    bare, ours, theirs = (sum(totals[kind][index] for kind in KINDS) for index in range(3))
    if not ours:
        return 1
    print(_row("overall (sum of medians)", bare, ours, theirs))
    slowest = min(per_kind, key=lambda kind: per_kind[kind]["ratio"])
    print(
        f"slowest kind: {slowest} at {per_kind[slowest]['ratio']:.1f}x; goal: 5x overall and for every kind"
    )
    write_results(
        "load",
        {
            "repeat": args.repeat,
            "builds": "scenario, lanelet polygons, STRtree, polygon shapes, occupancy polygons and centres",
            "overall": {"ours_ms": ours * 1e3, "cr_io_ms": theirs * 1e3, "ratio": theirs / ours},
            "kinds": per_kind,
            "files": per_file,
        },
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
