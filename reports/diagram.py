"""The GSN diagram as inline SVG: a deterministic layered tree layout with status colours.

Each node hangs under the first parent that reaches it (inContextOf before supportedBy); a node
shared by several parents (an assumption) is drawn once, with an edge from each of them. A parent
sits over its children, which wrap into rows of at most `ROW`.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from xml.sax.saxutils import escape, quoteattr

from reports.gsn import Argument, Node, NodeStatus

__all__ = ["COLOURS", "GAP_X", "GAP_Y", "HEIGHT", "MARGIN", "ROW", "WIDTH", "svg"]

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


#: A row of children is at most this many boxes wide; wider ones wrap into further rows, so an
#: argument grows down the page (printable) instead of sideways.
ROW = 6
_TRUNK = 14
_ROW_WIDTH = ROW * (WIDTH + GAP_X) - GAP_X


def _tree(argument: Argument) -> dict[str, list[str]]:
    """Each node's own children: every node hangs under the first parent reaching it depth-first."""
    nodes = {n.id: n for n in argument.nodes}
    targets = {t for n in argument.nodes for t in (*n.supported_by, *n.in_context_of)}
    order = [n.id for n in argument.nodes if n.id not in targets] + [n.id for n in argument.nodes]
    kids: dict[str, list[str]] = {}
    seen: set[str] = set()

    def walk(node_id: str) -> None:
        node = nodes[node_id]
        children = list(dict.fromkeys(c for c in (*node.in_context_of, *node.supported_by) if c in nodes))
        kids[node_id] = [c for c in children if c not in seen]
        seen.update(kids[node_id])
        for child in kids[node_id]:
            walk(child)

    for node_id in order:
        if node_id not in seen:
            seen.add(node_id)
            walk(node_id)
    return kids


class _Layout:
    """Org-chart layout: a parent over rows of its children, joined by a trunk and one bus per row."""

    def __init__(self, argument: Argument) -> None:
        self.nodes = {n.id: n for n in argument.nodes}
        self.kids = _tree(argument)
        self.placed: dict[str, _Placed] = {}
        self.wires: list[str] = []
        self.sizes: dict[str, tuple[float, float]] = {}
        owned = {c for children in self.kids.values() for c in children}
        x = float(MARGIN)
        for node_id in self.kids:
            if node_id not in owned:
                self.place(node_id, x, float(MARGIN))
                x += self.size(node_id)[0] + GAP_X

    def rows(self, node_id: str) -> list[list[str]]:
        """The children in rows no wider than the row width (a wider child has a row of its own)."""
        rows: list[list[str]] = []
        width = 0.0
        for child in self.kids[node_id]:
            w = self.size(child)[0]
            if rows and width + GAP_X + w <= _ROW_WIDTH:
                rows[-1].append(child)
                width += GAP_X + w
            else:
                rows.append([child])
                width = w
        return rows

    def size(self, node_id: str) -> tuple[float, float]:
        """Width and height of the subtree of ``node_id``."""
        if node_id not in self.sizes:
            rows = self.rows(node_id)
            if not rows:
                self.sizes[node_id] = (float(WIDTH), float(HEIGHT))
            else:
                trunk = _TRUNK if len(rows) > 1 else 0
                widths = [sum(self.size(c)[0] for c in row) + GAP_X * (len(row) - 1) for row in rows]
                heights = [max(self.size(c)[1] for c in row) for row in rows]
                width = max(float(WIDTH), trunk + max(widths))
                self.sizes[node_id] = (width, HEIGHT + sum(h + GAP_Y for h in heights))
        return self.sizes[node_id]

    def place(self, node_id: str, x: float, y: float) -> None:
        """Place the subtree of ``node_id`` with its top left at (x, y) and wire it."""
        node = self.nodes[node_id]
        rows = self.rows(node_id)
        width = self.size(node_id)[0]
        px = x + (width - WIDTH) / 2
        self.placed[node_id] = _Placed(node, px, y)
        if not rows:
            return
        inner = x + (_TRUNK if len(rows) > 1 else 0)
        top = y + HEIGHT + GAP_Y
        buses: list[tuple[float, list[float]]] = []
        for row in rows:
            cx, centres = inner, []
            for child in row:
                self.place(child, cx, top)
                centres.append(self.placed[child].x + WIDTH / 2)
                cx += self.size(child)[0] + GAP_X
            buses.append((top - GAP_Y / 2, centres))
            top += max(self.size(c)[1] for c in row) + GAP_Y
        centre = px + WIDTH / 2
        trunk = x + _TRUNK / 2 if len(rows) > 1 else centre
        first_bus = buses[0][0]
        self.wires.append(_line(centre, y + HEIGHT, centre, first_bus))
        if len(rows) > 1:
            self.wires.append(_line(trunk, first_bus, trunk, buses[-1][0]))
        for bus, centres in buses:
            left, right = (
                min([trunk, centre if bus == first_bus else trunk, *centres]),
                max([trunk, centre if bus == first_bus else trunk, *centres]),
            )
            self.wires.append(_line(left, bus, right, bus))
            for cx in centres:
                self.wires.append(_line(cx, bus, cx, bus + GAP_Y / 2, arrow=True))


def _line(x1: float, y1: float, x2: float, y2: float, arrow: bool = False) -> str:
    head = ' marker-end="url(#solid)"' if arrow else ""
    return f'<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" stroke="#444" stroke-width="1.2"{head}/>'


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
    """The argument as one ``<svg>`` element (no external references). A solution links to its
    evidence in the page (``#ev-verification-2``).

    Edges to a node's own children run along the trunk and buses; a shared node (an assumption
    several goals rest on) gets a dashed line with a hollow head from each further parent.
    """
    layout = _Layout(argument)
    placed = layout.placed
    width = max((p.x for p in placed.values()), default=0.0) + WIDTH + MARGIN
    height = max((p.y for p in placed.values()), default=0.0) + HEIGHT + MARGIN
    edges = list(layout.wires)
    drawn = _tree_edges(argument, placed)
    for item in placed.values():
        for target in (*item.node.supported_by, *item.node.in_context_of):
            child = placed.get(target)
            if child is None or (item.node.id, target) in drawn:
                continue
            edges.append(
                f'<line x1="{item.x + WIDTH / 2}" y1="{item.y + HEIGHT}" x2="{child.x + WIDTH / 2}"'
                f' y2="{child.y}" stroke="#888" stroke-width="1" stroke-dasharray="4 3"'
                ' marker-end="url(#hollow)"/>'
            )
    boxes: list[str] = []
    for item in placed.values():
        stroke, fill = COLOURS[item.node.status]
        title = f"{item.node.id} ({item.node.type}, {item.node.status}): {item.node.text}"
        picture = f"{_shape(item.node, item.x, item.y, stroke, fill)}{_label(item.node, item.x, item.y)}"
        if item.node.evidence:
            anchor = "#ev-" + item.node.evidence.replace("/", "-")
            picture = f"<a href={quoteattr(anchor)}>{picture}</a>"
        boxes.append(
            f'<g id={quoteattr("gsn-" + item.node.id)} class="gsn-node">'
            f"<title>{escape(title)}</title>{picture}</g>"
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


def _tree_edges(argument: Argument, placed: dict[str, _Placed]) -> set[tuple[str, str]]:
    """The (parent, child) pairs the trunk-and-bus wiring already draws."""
    return {(parent, child) for parent, children in _tree(argument).items() for child in children}
