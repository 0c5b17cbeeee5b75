"""The GSN diagram as inline SVG: a deterministic layered tree layout with status colours.

Each node hangs under the first parent that reaches it (supportedBy before inContextOf); a node
shared by several parents (an assumption) is drawn once, with an edge from each of them. Leaves take
consecutive slots left to right and a parent sits over the middle of its children.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from xml.sax.saxutils import escape, quoteattr

from reports.gsn import Argument, Node, NodeStatus

__all__ = ["COLOURS", "GAP_X", "GAP_Y", "HEIGHT", "MARGIN", "WIDTH", "svg"]

#: Stroke and fill per status: green, red, amber, grey and purple, legible in grey-scale print too
#: because the status is also written in each box.
COLOURS: dict[NodeStatus, tuple[str, str]] = {
    "supported": ("#2e7d32", "#e8f5e9"),
    "not supported": ("#c62828", "#ffebee"),
    "weak": ("#e65100", "#fff3e0"),
    "undeveloped": ("#616161", "#f5f5f5"),
    "stale": ("#6a1b9a", "#f3e5f5"),
}
WIDTH, HEIGHT, GAP_X, GAP_Y, MARGIN = 180, 84, 16, 46, 12
_CHARS, _LINES = 28, 4


@dataclass(frozen=True, slots=True)
class _Placed:
    node: Node
    x: float
    y: float


def _layout(argument: Argument) -> dict[str, _Placed]:
    nodes = {n.id: n for n in argument.nodes}
    targets = {t for n in argument.nodes for t in (*n.supported_by, *n.in_context_of)}
    roots = [n.id for n in argument.nodes if n.id not in targets] or [argument.nodes[0].id]
    placed: dict[str, _Placed] = {}
    owner: set[str] = set()
    slot = [0]

    def place(node_id: str, depth: int) -> float:
        owner.add(node_id)
        node = nodes[node_id]
        children = [c for c in (*node.in_context_of, *node.supported_by) if c in nodes and c not in owner]
        owner.update(children)
        xs = [place(c, depth + 1) for c in children]
        if xs:
            x = (min(xs) + max(xs)) / 2
        else:
            x = MARGIN + slot[0] * (WIDTH + GAP_X)
            slot[0] += 1
        placed[node_id] = _Placed(node, x, MARGIN + depth * (HEIGHT + GAP_Y))
        return x

    for root in roots:
        if root not in owner:
            place(root, 0)
    for node in argument.nodes:
        if node.id not in owner:
            place(node.id, 0)
    return placed


def _shape(node: Node, x: float, y: float, stroke: str, fill: str) -> str:
    style = f'stroke="{stroke}" fill="{fill}" stroke-width="2"'
    w, h = WIDTH, HEIGHT
    if node.type == "Strategy":
        return f'<polygon points="{x + 14},{y} {x + w},{y} {x + w - 14},{y + h} {x},{y + h}" {style}/>'
    if node.type in ("Solution", "Assumption", "Justification"):
        return f'<ellipse cx="{x + w / 2}" cy="{y + h / 2}" rx="{w / 2}" ry="{h / 2}" {style}/>'
    if node.type == "Context":
        return f'<rect x="{x}" y="{y}" width="{w}" height="{h}" rx="22" {style}/>'
    dash = ' stroke-dasharray="6 4"' if node.undeveloped else ""
    return f'<rect x="{x}" y="{y}" width="{w}" height="{h}" {style}{dash}/>'


def _label(node: Node, x: float, y: float) -> str:
    lines = textwrap.wrap(node.text, _CHARS) or [""]
    if len(lines) > _LINES:
        lines = [*lines[: _LINES - 1], lines[_LINES - 1][: _CHARS - 1] + "…"]
    marker = {"Assumption": " A", "Justification": " J"}.get(node.type, "")
    head = f"{node.id}{marker} · {node.status}"
    spans = [f'<tspan x="{x + WIDTH / 2}" dy="0" font-weight="bold">{escape(head)}</tspan>']
    spans += [f'<tspan x="{x + WIDTH / 2}" dy="13">{escape(line)}</tspan>' for line in lines]
    anchor = f'x="{x + WIDTH / 2}" y="{y + 17}" text-anchor="middle" font-size="10.5"'
    return f"<text {anchor}>{''.join(spans)}</text>"


def svg(argument: Argument) -> str:
    """The argument as one ``<svg>`` element (no external references)."""
    placed = _layout(argument)
    width = max((p.x for p in placed.values()), default=0.0) + WIDTH + MARGIN
    height = max((p.y for p in placed.values()), default=0.0) + HEIGHT + MARGIN
    edges: list[str] = []
    for item in placed.values():
        for kind, targets in (
            ("supportedBy", item.node.supported_by),
            ("inContextOf", item.node.in_context_of),
        ):
            for target in targets:
                child = placed.get(target)
                if child is None:
                    continue
                x1, y1 = item.x + WIDTH / 2, item.y + HEIGHT
                x2, y2 = child.x + WIDTH / 2, child.y
                head = "solid" if kind == "supportedBy" else "hollow"
                edges.append(
                    f'<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" stroke="#444" stroke-width="1.2"'
                    f' marker-end="url(#{head})"/>'
                )
    boxes: list[str] = []
    for item in placed.values():
        stroke, fill = COLOURS[item.node.status]
        title = f"{item.node.id} ({item.node.type}, {item.node.status}): {item.node.text}"
        boxes.append(
            f'<g id={quoteattr("gsn-" + item.node.id)} class="gsn-node">'
            f"<title>{escape(title)}</title>"
            f"{_shape(item.node, item.x, item.y, stroke, fill)}{_label(item.node, item.x, item.y)}</g>"
        )
    defs = (
        '<defs><marker id="solid" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="8" markerHeight="8"'
        ' orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#444"/></marker>'
        '<marker id="hollow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="8" markerHeight="8"'
        ' orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#fff" stroke="#444"/></marker></defs>'
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}"'
        f' viewBox="0 0 {width:.0f} {height:.0f}" role="img" aria-label="GSN argument"'
        f' font-family="sans-serif">{defs}{"".join(edges)}{"".join(boxes)}</svg>'
    )
