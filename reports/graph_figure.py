"""The arbitration graph coloured as in the paper's Fig. 5, shaded by how often each option was selected.

Behaviors have round corners and arbitrators sharp ones, named with their policy, as in the paper's
Fig. 2 and 5; options stand in placement order (priority or sequence order) under their arbitrator.
The paper colours one tick (grey: invocation false, dark green: active branch); over many runs the
share of ticks an option was on the active path becomes the shade: darker green the more often,
grey for never selected. The shade follows the square root of the share, so an option in control
for 1 % of the ticks is still visibly green.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any
from xml.sax.saxutils import escape, quoteattr

from reports.figures import blend, frame

__all__ = ["NEVER", "graph_figure", "shade", "shares"]

NEVER = "#d0d0d0"
"""Fill of an option never selected (the paper's grey)."""
_LIGHT, _DARK = (232, 245, 233), (46, 125, 50)
_M, _INDENT, _BOX, _ROW, _GAP, _TOP = 12, 22, 250, 24, 6, 58


def shade(share: float) -> str:
    """The fill for an option in control for ``share`` of all ticks (0 < share <= 1); `NEVER` for 0.

    Examples
    --------
    >>> shade(0.0), shade(1.0)
    ('#d0d0d0', '#2e7d32')
    """
    return NEVER if share <= 0 else blend(_LIGHT, _DARK, math.sqrt(min(share, 1.0)))


def shares(structure: Sequence[Mapping[str, Any]], selections: Mapping[str, int]) -> dict[str, int]:
    """Ticks on the active path per option: a behavior's own selections, an arbitrator's the sum of
    its options'."""
    by_name = {str(n["name"]): n for n in structure}
    ticks: dict[str, int] = {}

    def count(name: str) -> int:
        if name not in ticks:
            node = by_name[name]
            options = node.get("options")
            ticks[name] = (
                int(selections.get(name, 0))
                if options is None
                else sum(count(str(o["name"])) for o in options)
            )
        return ticks[name]

    for name in by_name:
        count(name)
    return ticks


def _percent(share: float) -> str:
    """A share as a percentage, with enough digits that a rare selection does not read as 0 %."""
    return f"{share:.1%}" if share == 0 or share >= 0.001 else f"{share:.3%}"


def _rows(structure: Sequence[Mapping[str, Any]]) -> list[tuple[int, Mapping[str, Any], str]]:
    """(depth, node, placement text) in drawing order: depth first, options in placement order."""
    by_name = {str(n["name"]): n for n in structure}
    rows: list[tuple[int, Mapping[str, Any], str]] = []

    def walk(name: str, depth: int, placement: str) -> None:
        node = by_name[name]
        rows.append((depth, node, placement))
        for position, option in enumerate(node.get("options") or [], 1):
            flags = [f"{position}."] if node["kind"] in ("priority", "sequence") else []
            flags += [flag for flag in ("interruptable", "fallback") if option[flag]]
            walk(str(option["name"]), depth + 1, " ".join(flags))

    if structure:
        walk(str(structure[0]["name"]), 0, "")
    return rows


def graph_figure(structure: Sequence[Mapping[str, Any]], selections: Mapping[str, int]) -> str:
    """The graph as one SVG: an indented tree, each option's box shaded by its selection share, with
    its share and ticks beside it."""
    rows = _rows(structure)
    ticks = shares(structure, selections)
    total = sum(int(v) for v in selections.values())
    deepest = max((depth for depth, _, _ in rows), default=0)
    column = _M + deepest * _INDENT + _BOX + 14
    width = column + 250
    height = _TOP + len(rows) * (_ROW + _GAP) + _M
    title = f"arbitration graph, shaded by selection share over {total} ticks"
    parts = [
        f'<text x="{_M}" y="16" font-size="12" font-weight="bold">{escape(title)}</text>',
        f'<text x="{_M}" y="32" font-size="10">round corners: behavior; sharp corners: arbitrator [policy];'
        " options in placement order</text>",
    ]
    for index, share in enumerate((0.0, 0.01, 0.1, 0.5, 1.0)):
        x = _M + index * 92
        label = "never selected" if share == 0 else f"{share:.0%} of ticks"
        parts.append(
            f'<rect x="{x}" y="38" width="14" height="12" fill="{shade(share)}" stroke="#555"/>'
            f'<text x="{x + 18}" y="48" font-size="10">{label}</text>'
        )
    centres: dict[str, tuple[float, float]] = {}
    parents: list[tuple[int, str]] = []
    for index, (depth, node, placement) in enumerate(rows):
        name = str(node["name"])
        x, y = _M + depth * _INDENT, _TOP + index * (_ROW + _GAP)
        centres[name] = (x, y + _ROW / 2)
        while parents and parents[-1][0] >= depth:
            parents.pop()
        if parents:
            px, py = centres[parents[-1][1]]
            stem = px + 8
            parts.append(
                f'<path d="M{stem:.0f},{py + _ROW / 2:.0f} V{y + _ROW / 2:.0f} H{x:.0f}" fill="none"'
                ' stroke="#757575"/>'
            )
        if node.get("options") is not None:
            parents.append((depth, name))
        share = ticks.get(name, 0) / total if total else 0.0
        fill = shade(share)
        ink = "#fff" if share > 0.3 else "#000"
        arbitrator = node["kind"] != "behavior"
        label = f"{name} [{node['kind']}]" if arbitrator else name
        corner = "0" if arbitrator else "9"
        weight = ' font-weight="bold"' if arbitrator else ""
        tip = f"{label}: {ticks.get(name, 0)} ticks ({_percent(share)})" + (
            f"; placed {placement}" if placement else ""
        )
        parts.append(
            f'<g class="graph-node" id={quoteattr("arb-" + name)}><title>{escape(tip)}</title>'
            f'<rect x="{x}" y="{y}" width="{_BOX}" height="{_ROW}" rx="{corner}" fill="{fill}"'
            ' stroke="#424242"/>'
            f'<text x="{x + 8}" y="{y + 16}" font-size="11" fill="{ink}"{weight}>{escape(label)}</text></g>'
            f'<text x="{column}" y="{y + 16}" font-size="10">{_percent(share)} · {ticks.get(name, 0)} ticks'
            + (f' <tspan fill="#757575">({escape(placement)})</tspan>' if placement else "")
            + "</text>"
        )
    return frame(width, height, "".join(parts), title)
