"""The bulk readers (all bounds at once, column-wise trajectories) give exactly what the element by
element reader gives, and they are the ones used on regular files."""

from __future__ import annotations

from pathlib import Path

import pytest
from lxml import etree

from scenario_library.commonroad import ScenarioFormatError, read, read_bytes
from scenario_library.commonroad import reader as reader_module

from .support import SCENARIO_DIR, shared_file_params


def _element_by_element(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(reader_module._Reader, "regular_trajectory", lambda self, element: None)
    monkeypatch.setattr(reader_module, "read_uniform_trajectory", lambda element: None)
    monkeypatch.setattr(reader_module._Reader, "coordinates", lambda self: None)
    monkeypatch.setattr(
        reader_module._Reader,
        "polygon",
        lambda self, element: reader_module.Polygon(self.points(element, 3)),
    )


@pytest.mark.parametrize("path", shared_file_params())
def test_bulk_and_element_by_element_reading_agree(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    bulk = read(path)
    _element_by_element(monkeypatch)
    slow = read(path)
    assert slow == bulk
    assert [str(w) for w in slow.warnings] == [str(w) for w in bulk.warnings]


@pytest.mark.parametrize(
    "name", ["USA_US101-3_3_T-1.xml", "DEU_A9-3_1_T-1.xml", "ZAM_Tjunction-1_18_T-1.xml"]
)
def test_regular_files_take_the_bulk_way(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    path = SCENARIO_DIR / name
    slow_calls: list[str] = []
    original_trajectory = reader_module._Reader.irregular_trajectory
    original_bound = reader_module._Reader.slow_bound

    def trajectory(self: reader_module._Reader, element: object) -> object:
        slow_calls.append("trajectory")
        return original_trajectory(self, element)  # type: ignore[arg-type]

    def bound(self: reader_module._Reader, element: object) -> object:
        slow_calls.append("bound")
        return original_bound(self, element)  # type: ignore[arg-type]

    monkeypatch.setattr(reader_module._Reader, "irregular_trajectory", trajectory)
    monkeypatch.setattr(reader_module._Reader, "slow_bound", bound)
    scenario = read(path)
    assert any(o.trajectory for o in scenario.obstacles.values())
    assert slow_calls == []


@pytest.mark.parametrize(
    ("name", "shape"),
    [("ZAM_Zip-2_1_T-1.xml", "point"), ("DEU_A9-3_1_T-1.xml", "rectangle")],
    ids=["regular", "uniform"],
)
def test_a_state_child_moved_to_the_state_before_is_refused_as_element_by_element(
    name: str, shape: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Moving the position of one state to the end of the state before leaves the sequence of all
    state children unchanged; the bulk readers must still see that a state lacks its position."""
    path = SCENARIO_DIR / name
    root = etree.fromstring(path.read_bytes())
    trajectory = next(
        t for t in root.iter("trajectory") if t.find(f"state/position/{shape}") is not None and len(t) > 4
    )
    position = trajectory[4].find("position")
    assert position is not None
    trajectory[3].append(position)
    data = etree.tostring(root)
    with pytest.raises(ScenarioFormatError) as bulk:
        read_bytes(data, source="moved.xml")
    _element_by_element(monkeypatch)
    with pytest.raises(ScenarioFormatError) as slow:
        read_bytes(data, source="moved.xml")
    assert str(bulk.value) == str(slow.value)
