"""The report's figures: histograms with thresholds, ODD heat maps, behavior timelines, the shaded graph."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from arbitration import CostArbitrator, PriorityArbitrator
from reports.evidence import structure
from reports.figures import heat_map, histogram
from reports.graph_figure import NEVER, graph_figure, shade, shares
from reports.timeline import NO_DECISION, timeline
from tests.reports.support import leaf

SVG = "{http://www.w3.org/2000/svg}"


def _titles(picture: ET.Element, tag: str = "rect") -> list[str]:
    return [
        (e.findtext(f"{SVG}title") or "")
        for e in picture.iter(f"{SVG}{tag}")
        if e.find(f"{SVG}title") is not None
    ]


def test_histogram_counts_every_finite_value() -> None:
    picture = ET.fromstring(histogram([1.0, 1.0, 2.0, 5.0, float("inf")], "TTC", "s", bins=4))
    assert [int(t.split()[0]) for t in _titles(picture)] == [2, 1, 0, 1]


def test_histogram_of_nothing() -> None:
    assert "no finite values" in histogram([], "TTC", "s")
    assert histogram([2.0, 2.0], "TTC", "s") == histogram([2.0, 2.0], "TTC", "s")


def test_histogram_draws_its_threshold_and_counts_below_it() -> None:
    text = histogram([0.5, 1.0, 2.0, 12.0], "TTC", "s", bins=5, threshold=1.5, high=10.0)
    picture = ET.fromstring(text)
    line = next(e for e in picture.iter(f"{SVG}line") if e.get("class") == "threshold")
    # 1.5 s of a 0-10 s axis from x=38 over 384 px
    assert float(line.get("x1", "")) == pytest.approx(38 + 384 * 0.15, abs=0.1)
    assert "2 of 4 finite values below the threshold 1.5 s" in text
    counts = [int(t.split()[0]) for t in _titles(picture)]
    assert counts == [2, 1, 0, 0, 1]  # bins of 2 s; 12 s goes into the last bin, marked >=
    assert "\u2265 10.00 s" in text


_AXES = [
    {"name": "lanes", "low": 1, "high": 4, "unit": "lanes", "bins": 2},
    {"name": "curve_radius", "low": 100, "high": 300, "unit": "m", "bins": 2},
    {"name": "speed_limit", "low": 30, "high": 130, "unit": "km/h", "bins": 2},
]


def test_heat_map_sums_over_the_other_parameters() -> None:
    cells = [
        {"cell": [0, 0, 1], "runs": 2, "failed": 0},
        {"cell": [0, 1, 1], "runs": 3, "failed": 1},
        {"cell": [1, 0, 0], "runs": 1, "failed": 0},
    ]
    picture = ET.fromstring(heat_map(cells, _AXES, "lanes", "speed_limit"))
    tips = sorted(_titles(picture, "g"))
    assert tips == [
        "lanes 1-2.5, speed_limit 30-80: 0 runs, 0 failed",
        "lanes 1-2.5, speed_limit 80-130: 5 runs, 1 failed",
        "lanes 2.5-4, speed_limit 30-80: 1 runs, 0 failed",
        "lanes 2.5-4, speed_limit 80-130: 0 runs, 0 failed",
    ]
    failed = [r for r in picture.iter(f"{SVG}rect") if r.get("stroke") == "#c62828"]
    unreached = [r for r in picture.iter(f"{SVG}rect") if r.get("fill") == "url(#unreached)"]
    assert len(failed) == 1 and len(unreached) == 2


def test_heat_map_has_a_column_for_a_missing_parameter() -> None:
    cells = [{"cell": [0, -1, 0], "runs": 4, "failed": 0}, {"cell": [1, 0, 0], "runs": 1, "failed": 0}]
    tips = _titles(ET.fromstring(heat_map(cells, _AXES, "curve_radius", "lanes")), "g")
    assert "curve_radius n/a, lanes 1-2.5: 4 runs, 0 failed" in tips
    assert len(tips) == 3 * 2


def test_heat_map_names_an_unknown_parameter() -> None:
    with pytest.raises(ValueError, match="heat map over lanes and wind"):
        heat_map([], _AXES, "lanes", "wind")


def test_timeline_rows_follow_the_graph_and_bars_the_time() -> None:
    runs = [["B", 10], ["A", 5], ["", 2], ["B", 3]]
    picture = ET.fromstring(timeline(runs, 0.1, ["A", "B", "C"], "run"))
    labels = [t.text for t in picture.iter(f"{SVG}text") if t.get("text-anchor") == "end"]
    assert labels == ["A", "B", NO_DECISION]  # C never ran, so it has no row
    bars = [r for r in picture.iter(f"{SVG}rect") if r.get("class") == "active"]
    widths = [float(r.get("width", "")) for r in bars]
    assert sum(widths) == pytest.approx(660 - 170 - 16, abs=0.05)
    assert widths[0] == pytest.approx(2 * widths[1], abs=0.01)
    assert (bars[2].findtext(f"{SVG}title") or "").startswith(f"{NO_DECISION}: 1.5-1.7 s")
    assert bars[0].get("y") == bars[3].get("y")


_INNER = CostArbitrator("INNER", lambda candidates, context: [0.0] * len(candidates))
_INNER.add(leaf("A"), interruptable=True).add(leaf("B"), interruptable=True)
_STRUCTURE = structure(
    PriorityArbitrator("ROOT").add(_INNER, interruptable=True).add(leaf("Stop"), fallback=True)
)


def test_graph_shares_sum_up_the_tree() -> None:
    assert shares(_STRUCTURE, {"A": 30, "Stop": 10}) == {"ROOT": 40, "INNER": 30, "A": 30, "B": 0, "Stop": 10}


def test_graph_figure_shades_by_selection_share() -> None:
    picture = ET.fromstring(graph_figure(_STRUCTURE, {"A": 30, "Stop": 10}))
    nodes = {g.get("id"): g.find(f"{SVG}rect") for g in picture.iter(f"{SVG}g")}
    assert nodes["arb-B"].get("fill") == NEVER  # type: ignore[union-attr]
    assert nodes["arb-ROOT"].get("fill") == shade(1.0)  # type: ignore[union-attr]
    assert nodes["arb-A"].get("fill") == shade(0.75)  # type: ignore[union-attr]
    assert nodes["arb-ROOT"].get("rx") == "0" and nodes["arb-A"].get("rx") == "9"  # type: ignore[union-attr]
    text = ET.tostring(picture, encoding="unicode")
    assert "ROOT [priority]" in text and "INNER [cost]" in text and "2. fallback" in text
    assert "25.0% · 10 ticks" in text


def test_shade_darkens_with_share() -> None:
    darkness = [sum(int(shade(s)[i : i + 2], 16) for i in (1, 3, 5)) for s in (0.001, 0.1, 0.5, 1.0)]
    assert darkness == sorted(darkness, reverse=True)
