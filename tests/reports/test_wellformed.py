"""Well-formedness rules on hand-made broken arguments, and on every generated one."""

from __future__ import annotations

from reports.evidence import Evidence
from reports.gsn import Argument, Node, argue
from reports.wellformed import GSN2X, RULES, check


def _ok() -> list[Node]:
    return [
        Node("G1", "Goal", "top", supported_by=("S1",), in_context_of=("C1",)),
        Node("C1", "Context", "graph"),
        Node("S1", "Strategy", "over proofs", supported_by=("G2",)),
        Node("G2", "Goal", "proof holds", supported_by=("Sn1",)),
        Node("Sn1", "Solution", "Z3 verdict"),
    ]


def _rules(nodes: list[Node]) -> list[tuple[str, str]]:
    return [(v.rule, v.node) for v in check(Argument(tuple(nodes)))]


def test_well_formed_argument_has_no_violation() -> None:
    assert _rules(_ok()) == []


def test_generated_arguments_are_well_formed(passing: Evidence, failing: Evidence) -> None:
    assert check(argue(passing)) == ()
    assert check(argue(failing)) == ()


def test_cycle() -> None:
    nodes = _ok()
    nodes[3] = Node("G2", "Goal", "proof holds", supported_by=("Sn1", "S1"))
    assert _rules(nodes) == [("W09", "G2")]


def test_orphan() -> None:
    assert _rules([*_ok(), Node("Sn2", "Solution", "nobody cites me")]) == [("W10", "Sn2")]


def test_unsupported_goal() -> None:
    nodes = _ok()
    nodes[3] = Node("G2", "Goal", "proof holds")
    assert _rules([*nodes]) == [("W08", "G2"), ("W10", "Sn1")]
    nodes[3] = Node("G2", "Goal", "proof holds", undeveloped=True)
    assert _rules([n for n in nodes if n.id != "Sn1"]) == []


def test_two_roots() -> None:
    nodes = [*_ok(), Node("G3", "Goal", "another top", supported_by=("Sn1",))]
    assert _rules(nodes) == [("W04", "G3")]


def test_illegal_links() -> None:
    nodes = _ok()
    nodes[0] = Node("G1", "Goal", "top", supported_by=("S1", "C1"))
    nodes[4] = Node("Sn1", "Solution", "Z3 verdict", in_context_of=("C1",))
    assert _rules(nodes) == [("W05", "G1"), ("W06", "Sn1"), ("W07", "Sn1")]


def test_duplicate_and_misnamed_ids_and_dangling_links() -> None:
    nodes = [*_ok(), Node("G2", "Goal", "again", undeveloped=True), Node("X1", "Context", "ctx")]
    nodes[3] = Node("G2", "Goal", "proof holds", supported_by=("Sn1", "Sn9"))
    rules = _rules(nodes)
    assert ("W01", "G2") in rules
    assert ("W02", "X1") in rules
    assert ("W03", "G2") in rules


def test_a_repeated_link_and_a_self_link() -> None:
    nodes = _ok()
    nodes[0] = Node("G1", "Goal", "top", supported_by=("S1", "S1"), in_context_of=("C1",))
    assert _rules(nodes) == [("W11", "G1")]
    nodes = _ok()
    nodes[1] = Node("C1", "Context", "graph", in_context_of=("C1",))
    assert ("W12", "C1") in _rules(nodes)


def test_every_rule_names_the_gsn2x_checks_it_implements() -> None:
    assert set(GSN2X) == set(RULES)
    covered = {check_id for ids in GSN2X.values() for check_id in ids}
    assert covered >= {
        "V01",
        "V02",
        "V03",
        "V04",
        "V05",
        "V06",
        "V08",
        "C01",
        "C02",
        "C03",
        "C04",
        "C07",
        "C08",
    }
