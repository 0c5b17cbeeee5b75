"""The GSN diagram: every node drawn once, no two boxes overlap, valid XML, status colours."""

from __future__ import annotations

import copy
import re
import xml.etree.ElementTree as ET

from reports.diagram import COLOURS, HEIGHT, WIDTH, svg
from reports.evidence import Evidence
from reports.gsn import argue
from tests.reports.conftest import failing_data


def _wide() -> Evidence:
    """The failing bundle with many preconditions, so children wrap into several rows."""
    data = copy.deepcopy(failing_data())
    data["preconditions"] = {f"Behavior{i:02d}": "True" for i in range(20)}
    return Evidence.from_dict(data)


def test_every_node_drawn_once_without_overlap() -> None:
    argument = argue(_wide())
    picture = svg(argument)
    root = ET.fromstring(picture)
    ids = [g.get("id") for g in root.iter("{http://www.w3.org/2000/svg}g")]
    assert sorted(ids) == sorted(f"gsn-{n.id}" for n in argument.nodes)
    corners = []
    for group in root.iter("{http://www.w3.org/2000/svg}g"):
        text = group.find(".//{http://www.w3.org/2000/svg}text")
        assert text is not None
        corners.append((float(text.get("x", 0)) - WIDTH / 2, float(text.get("y", 0)) - 17))
    for i, (x1, y1) in enumerate(corners):
        for x2, y2 in corners[i + 1 :]:
            assert abs(x1 - x2) >= WIDTH or abs(y1 - y2) >= HEIGHT, ((x1, y1), (x2, y2))


def test_wide_arguments_wrap_into_rows() -> None:
    width = float(ET.fromstring(svg(argue(_wide()))).get("width", 0))
    assert width < 12 * (WIDTH + 16)


def test_status_colours_and_determinism() -> None:
    argument = argue(_wide())
    picture = svg(argument)
    assert picture == svg(argue(_wide()))
    red = COLOURS["not supported"][0]
    stale = COLOURS["stale"][0]
    groups = dict(re.findall(r'<g id="gsn-(\w+)".*?stroke="(#\w+)"', picture))
    assert groups["G1"] == red
    assert stale in groups.values()
