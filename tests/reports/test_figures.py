"""Histograms: bars count every value, empty input says so."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from reports.figures import histogram

SVG = "{http://www.w3.org/2000/svg}"


def test_histogram_counts_every_finite_value() -> None:
    picture = ET.fromstring(histogram([1.0, 1.0, 2.0, 5.0, float("inf")], "TTC", "s", bins=4))
    counts = [int((r.find(f"{SVG}title").text or "").split()[0]) for r in picture.iter(f"{SVG}rect")]  # type: ignore[union-attr]
    assert counts == [2, 1, 0, 1]


def test_histogram_of_nothing() -> None:
    assert "no finite values" in histogram([], "TTC", "s")
    assert histogram([2.0, 2.0], "TTC", "s") == histogram([2.0, 2.0], "TTC", "s")
