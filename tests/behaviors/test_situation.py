"""The situation vocabulary and the driving domain."""

from __future__ import annotations

from behaviors.situation import DOMAIN, VARIABLES, variable_table
from tests.behaviors.support import CRUISE, situation


def test_every_variable_is_declared_once_with_a_meaning() -> None:
    names = [variable.name for variable in VARIABLES]
    assert len(names) == len(set(names))
    assert set(DOMAIN.variables) == set(names)
    assert all(variable.description for variable in VARIABLES)


def test_the_cruise_lies_in_the_domain() -> None:
    assert DOMAIN.check(CRUISE) == ()


def test_domain_relations() -> None:
    broken = situation().replace({"route.on_route": True, "ego.on_road": False})
    assert [str(c) for c in DOMAIN.check(broken)] == ["route.on_route -> ego.on_road"]


def test_variable_table_lists_every_variable() -> None:
    table = variable_table()
    assert table.count("\n") == len(VARIABLES) + 1
    assert "| `left.gap_ahead` | real | m | [-30, 100000] |" in table
