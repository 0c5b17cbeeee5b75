"""Well-formedness of a GSN argument, after the rules gsn2x checks (its binary is not available here).

Each rule has an id and a line of text; a violation names the rule and the node, so a broken
argument says where it is broken. The result is part of every report. `GSN2X` names the gsn2x
checks each rule implements. The gsn2x checks with no rule here concern what these arguments never
hold: modules and their extensions (V07, C06, C09, C10), assurance claim points (V09), dialectic
elements and defeated relations (V10-V13, C12-C16), and a YAML string where a list was meant (C11;
links are tuples here). V08 is W02: an id's prefix must agree with its node's type.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from reports.gsn import PREFIX, Argument, Node

__all__ = ["GSN2X", "RULES", "Violation", "check"]

RULES: dict[str, str] = {
    "W01": "node ids are unique",
    "W02": "an id starts with its type's prefix (G, S, Sn, C, A, J)",
    "W03": "every link names an existing node",
    "W04": "there is exactly one root goal (a goal no link leads to)",
    "W05": "supportedBy leads from a goal or strategy to a goal, strategy or solution",
    "W06": "inContextOf leads from a goal or strategy to a context, assumption or justification",
    "W07": "solutions, contexts, assumptions and justifications have no links of their own",
    "W08": "every goal and strategy is supported or marked undeveloped, not both",
    "W09": "supportedBy has no cycles",
    "W10": "every node is reachable from the root",
    "W11": "no node lists the same link twice",
    "W12": "no node links to itself",
}

GSN2X: dict[str, tuple[str, ...]] = {
    "W01": ("C07",),
    "W02": ("V01", "V08"),
    "W03": ("C03",),
    "W04": ("C01", "C02"),
    "W05": ("V04",),
    "W06": ("V04",),
    "W07": ("V04",),
    "W08": ("V02", "V03"),
    "W09": ("C04",),
    "W10": ("C08",),
    "W11": ("V05",),
    "W12": ("V06",),
}
"""The gsn2x check ids (its ``doc/src/checks.md``) each rule implements."""

_ARGUING = {"Goal", "Strategy"}
_SUPPORTING = {"Goal", "Strategy", "Solution"}
_CONTEXTUAL = {"Context", "Assumption", "Justification"}


@dataclass(frozen=True, slots=True)
class Violation:
    """One broken rule at one node."""

    rule: str
    node: str
    message: str

    def __str__(self) -> str:
        return f"{self.rule} {self.node}: {self.message}"


def _prefix_matches(node: Node) -> bool:
    prefix = PREFIX[node.type]
    rest = node.id[len(prefix) :]
    if not node.id.startswith(prefix):
        return False
    # "S" must not swallow "Sn": a strategy id never continues with "n".
    return not (node.type == "Strategy" and rest.startswith("n"))


def check(argument: Argument) -> tuple[Violation, ...]:
    """Every violation of :data:`RULES` in ``argument``, in rule order then node order."""
    found: list[Violation] = []
    nodes: dict[str, Node] = {}
    for node_id, count in sorted(Counter(n.id for n in argument.nodes).items()):
        if count > 1:
            found.append(Violation("W01", node_id, f"{count} nodes share this id"))
    for node in argument.nodes:
        nodes.setdefault(node.id, node)
        if not _prefix_matches(node):
            found.append(Violation("W02", node.id, f"a {node.type} id starts with {PREFIX[node.type]!r}"))
    for node in nodes.values():
        for target in (*node.supported_by, *node.in_context_of):
            if target not in nodes:
                found.append(Violation("W03", node.id, f"links to unknown node {target!r}"))
    targets = {t for n in nodes.values() for t in (*n.supported_by, *n.in_context_of)}
    roots = [n.id for n in nodes.values() if n.id not in targets and n.type == "Goal"]
    if len(roots) != 1:
        names = ", ".join(roots) or "none"
        found.append(Violation("W04", roots[1] if roots else "-", f"{len(roots)} root goals: {names}"))
    for node in nodes.values():
        for rule, kind, links, allowed in (
            ("W05", "supportedBy", node.supported_by, _SUPPORTING),
            ("W06", "inContextOf", node.in_context_of, _CONTEXTUAL),
        ):
            for target in links:
                child = nodes.get(target)
                if child is not None and (node.type not in _ARGUING or child.type not in allowed):
                    found.append(
                        Violation(rule, node.id, f"{kind} {target} links a {node.type} to a {child.type}")
                    )
    for node in nodes.values():
        if node.type not in _ARGUING and (node.supported_by or node.in_context_of):
            found.append(Violation("W07", node.id, f"a {node.type} has links of its own"))
        if node.type in _ARGUING:
            if not node.supported_by and not node.undeveloped:
                found.append(Violation("W08", node.id, "neither supported nor marked undeveloped"))
            if node.supported_by and node.undeveloped:
                found.append(Violation("W08", node.id, "marked undeveloped but supported"))
    found.extend(_cycles(nodes))
    seen = _reachable(nodes, roots)
    found.extend(
        Violation("W10", n.id, "not reachable from a root goal") for n in nodes.values() if n.id not in seen
    )
    for node in nodes.values():
        for kind, links in (("supportedBy", node.supported_by), ("inContextOf", node.in_context_of)):
            for target, count in sorted(Counter(links).items()):
                if count > 1:
                    found.append(Violation("W11", node.id, f"{kind} lists {target} {count} times"))
    for node in nodes.values():
        if node.id in (*node.supported_by, *node.in_context_of):
            found.append(Violation("W12", node.id, "links to itself"))
    return tuple(found)


def _cycles(nodes: dict[str, Node]) -> list[Violation]:
    """One violation per supportedBy edge that closes a cycle (depth-first, in node order)."""
    found: list[Violation] = []
    state: dict[str, int] = {}

    def visit(node_id: str) -> None:
        state[node_id] = 1
        for target in nodes[node_id].supported_by:
            if target not in nodes:
                continue
            if state.get(target) == 1:
                found.append(Violation("W09", node_id, f"supportedBy {target} closes a cycle"))
            elif target not in state:
                visit(target)
        state[node_id] = 2

    for node_id in nodes:
        if node_id not in state:
            visit(node_id)
    return found


def _reachable(nodes: dict[str, Node], roots: list[str]) -> set[str]:
    seen = set(roots)
    stack = list(roots)
    while stack:
        node = nodes[stack.pop()]
        for target in (*node.supported_by, *node.in_context_of):
            if target in nodes and target not in seen:
                seen.add(target)
                stack.append(target)
    return seen
