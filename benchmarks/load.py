"""Load time of CommonRoad files: this project's reader against ``commonroad-io``, side by side.

Run ``python benchmarks/load.py [--repeat N] [FILES...]``; without files it measures the shared
scenarios kept in ``tests/data/commonroad``. Prints the median per file for both readers, the
ratio per file and the ratio of the summed medians; for reference also the median of a bare
``lxml.etree.parse`` of the file (no model built). The two readers take turns, so that a change in
the machine's load affects both alike; the bare parse is timed in a pass of its own, because inside
the rotation it slowed whichever reader came right after it (by about 9% on the shared files: the
tree it frees leaves the allocator cold for the next parse). A benchmark, not a test: it asserts
nothing.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO / "tests" / "data" / "commonroad"
sys.path.insert(0, str(REPO))

from lxml import etree  # noqa: E402

from scenario_library.commonroad import ScenarioFormatError, read  # noqa: E402


def _medians(loads: list[Callable[[], object]], repeat: int) -> list[float]:
    """Median seconds of each load; the loads take turns in every round, so that a change in the
    machine's load affects all of them alike."""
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=15, help="timed loads per file and reader")
    args = parser.parse_args(argv)
    files = args.files or sorted(SHARED.glob("*.xml"))
    if not files:
        print(f"no files given and none found in {SHARED}")
        return 1
    missing = [path for path in files if not path.is_file()]
    if missing:
        print("not found: " + ", ".join(map(str, missing)))
        return 1

    import logging

    logging.disable(logging.CRITICAL)
    print(f"{'file':46} {'size':>8} {'lxml ms':>8} {'ours ms':>8} {'cr-io ms':>9} {'ratio':>7}")
    bare_total = ours_total = theirs_total = 0.0
    for path in files:
        bare_load: Callable[[], object] = lambda p=path: etree.parse(str(p))  # noqa: E731
        ours_load: Callable[[], object] = lambda p=path: read(p)  # noqa: E731
        try:
            read(path)
        except ScenarioFormatError as error:
            print(f"{path.name:46} not readable: {error}")
            continue
        loader = _commonroad_io_loader(path)
        if loader is not None:
            try:
                loader()
            except Exception as error:  # commonroad-io failing on a file is a finding, not a crash
                print(f"{path.name:46} commonroad-io fails: {type(error).__name__}: {error}")
                loader = None
        theirs: float | None = None
        (bare,) = _medians([bare_load], args.repeat)
        if loader is None:
            (ours,) = _medians([ours_load], args.repeat)
        else:
            ours, theirs = _medians([ours_load, loader], args.repeat)
        row = f"{path.name:46} {path.stat().st_size:8d} {bare * 1e3:8.2f} {ours * 1e3:8.2f}"
        if theirs is None:
            print(f"{row} {'-':>9} {'-':>7}")
            continue
        bare_total += bare
        ours_total += ours
        theirs_total += theirs
        print(f"{row} {theirs * 1e3:9.2f} {theirs / ours:6.1f}x")
    if ours_total:
        print(
            f"{'overall (sum of medians)':46} {'':8} {bare_total * 1e3:8.2f} {ours_total * 1e3:8.2f} "
            f"{theirs_total * 1e3:9.2f} {theirs_total / ours_total:6.1f}x"
        )
        print(f"for reference, commonroad-io against a bare lxml parse: {theirs_total / bare_total:.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
