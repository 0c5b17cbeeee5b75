"""Static export of a graph's structure to Graphviz DOT and Mermaid, optionally coloured by a trace.

Colours follow the paper's Fig. 5: grey when the invocation is false, dark green on the active branch,
light green for other applicable options. Behaviors have round corners, arbitrators sharp ones.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from arbitration.arbitrator import Arbitrator, iter_options
from arbitration.option import Option
from arbitration.trace import Trace, TraceNode

__all__ = [
    "to_dot",
    "to_mermaid",
]

_GREY, _DARK_GREEN, _LIGHT_GREEN, _WHITE = "#d0d0d0", "#2e7d32", "#a5d6a7", "#ffffff"


def _node_facts(trace: Trace | None) -> dict[str, TraceNode]:
    return {} if trace is None else {node.name: node for node in trace.tree.walk()}


def _fill(node: TraceNode | None) -> str:
    if node is None:
        return _WHITE
    if node.chosen:
        return _DARK_GREEN
    if node.applicable:
        return _LIGHT_GREEN
    return _GREY if not node.invocation else _WHITE


def _label(option: Option) -> str:
    if isinstance(option, Arbitrator):
        return f"{option.name}\\n[{option.kind}]"
    return option.name


def _edge_label(parent: Arbitrator, index: int) -> str:
    placement = parent.options[index]
    flags = [str(index + 1)] if parent.kind in ("priority", "sequence") else []
    if placement.interruptable:
        flags.append("interruptable")
    if placement.fallback:
        flags.append("fallback")
    if parent.kind == "random":
        flags.append(f"w={placement.weight:g}")
    return ", ".join(flags)


def _dot_id(name: str) -> str:
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(root: Arbitrator, trace: Trace | None = None) -> str:
    """The graph as Graphviz DOT text (top-down, priority order left to right)."""
    facts = _node_facts(trace)
    lines = [f"digraph {_dot_id(root.name)} {{", "  rankdir=TB;", '  node [fontname="Helvetica"];']
    for option in iter_options(root):
        style = "filled" if isinstance(option, Arbitrator) else "filled,rounded"
        fill = _fill(facts.get(option.name))
        font = "white" if fill == _DARK_GREEN else "black"
        label = _label(option).replace('"', '\\"')
        lines.append(
            f'  {_dot_id(option.name)} [shape=box, style="{style}", fillcolor="{fill}", '
            f'fontcolor="{font}", label="{label}"];'
        )
    for parent, child, edge in _edges(root):
        attributes = f' [label="{edge}"]' if edge else ""
        lines.append(f"  {_dot_id(parent)} -> {_dot_id(child)}{attributes};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _edges(root: Arbitrator) -> Iterator[tuple[str, str, str]]:
    """Every arbitrator-to-option edge of the graph: parent name, option name, edge label."""
    for option in iter_options(root):
        if isinstance(option, Arbitrator):
            for index, placement in enumerate(option.options):
                yield option.name, placement.option.name, _edge_label(option, index)


def _mermaid_id(name: str, used: dict[str, str]) -> str:
    if name not in used:
        base = re.sub(r"[^A-Za-z0-9_]", "_", name) or "node"
        candidate, suffix = base, 1
        while candidate in used.values():
            suffix += 1
            candidate = f"{base}_{suffix}"
        used[name] = candidate
    return used[name]


def to_mermaid(root: Arbitrator, trace: Trace | None = None) -> str:
    """The graph as a Mermaid flowchart (behaviors rounded, arbitrators square)."""
    facts = _node_facts(trace)
    ids: dict[str, str] = {}
    lines = ["flowchart TD"]
    for option in iter_options(root):
        ident = _mermaid_id(option.name, ids)
        text = _label(option).replace("\\n", "<br/>").replace('"', "#quot;")
        lines.append(f'  {ident}["{text}"]' if isinstance(option, Arbitrator) else f'  {ident}("{text}")')
    for parent, child, edge in _edges(root):
        arrow = f" -->|{edge}| " if edge else " --> "
        lines.append(f"  {ids[parent]}{arrow}{ids[child]}")
    if trace is not None:
        for option in iter_options(root):
            fill = _fill(facts.get(option.name))
            if fill != _WHITE:
                colour = "#fff" if fill == _DARK_GREEN else "#000"
                lines.append(f"  style {ids[option.name]} fill:{fill},color:{colour}")
    return "\n".join(lines) + "\n"
