"""Deterministic SVG charts of the report's numbers: safety-margin histograms and ODD heat maps.

Every coordinate is printed with fixed decimals and nothing depends on the clock or the machine, so
the same evidence draws the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any
from xml.sax.saxutils import escape

__all__ = ["THW_THRESHOLD", "TTC_THRESHOLD", "blend", "frame", "heat_map", "histogram"]

TTC_THRESHOLD = 1.5
"""Time to collision (s) below which a situation counts as critical: the usual threshold of traffic
conflict studies (e.g. Hayward's TTC, 1.5 s in the Swedish traffic conflict technique)."""
THW_THRESHOLD = 0.9
"""Time headway (s) below which following counts as tailgating: half of the two-second rule, the
distance at which German law (half the speedometer value, under 5/10 of it) fines a driver."""

_W, _H, _PAD, _HEAD = 460, 214, 38, 52


def frame(width: float, height: float, content: str, label: str) -> str:
    """One ``<svg>`` element of the given size around ``content`` (no external references)."""
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}"'
        f' viewBox="0 0 {width:.0f} {height:.0f}" role="img" aria-label="{escape(label)}"'
        f' font-family="sans-serif">{content}</svg>'
    )


def histogram(
    values: Sequence[float],
    title: str,
    unit: str,
    bins: int = 10,
    *,
    threshold: float | None = None,
    high: float | None = None,
) -> str:
    """An SVG histogram of ``values`` (e.g. each run's minimum TTC); a note when there are none.

    The bins span ``[0, high]`` when ``high`` is given (larger values go into the last bin, marked
    ``>=``), otherwise the values' own range. A ``threshold`` is drawn as a dashed red line and the
    title counts the values below it.
    """
    finite = sorted(v for v in values if math.isfinite(v))
    centre = f'x="{_W / 2}" text-anchor="middle"'
    head = f'<text {centre} y="14" font-size="12" font-weight="bold">{escape(title)}</text>'
    if threshold is not None:
        below = sum(1 for v in finite if v < threshold)
        note = f"{below} of {len(finite)} finite values below the threshold {threshold:g} {unit}"
        head += f'<text {centre} y="30" font-size="11">{escape(note)}</text>'
    if not finite:
        body = f'<text {centre} y="{_H / 2}" font-size="11">no finite values</text>'
        return frame(_W, _H, head + body, title)
    low, top = (0.0, high) if high is not None else (finite[0], finite[-1])
    if threshold is not None and high is None:
        low, top = min(low, threshold), max(top, threshold)
    span = top - low or 1.0
    counts = [0] * bins
    for value in finite:
        counts[max(0, min(int((value - low) / span * bins), bins - 1))] += 1
    tallest = max(counts)
    plot_w, plot_h = _W - 2 * _PAD, _H - _HEAD - _PAD
    bar_w = plot_w / bins
    parts = [head]
    for index, count in enumerate(counts):
        h = plot_h * count / tallest
        x = _PAD + index * bar_w
        start, end = low + index * span / bins, low + (index + 1) * span / bins
        parts.append(
            f'<rect x="{x:.1f}" y="{_HEAD + plot_h - h:.1f}" width="{bar_w - 2:.1f}" height="{h:.1f}"'
            f' fill="#607d8b"><title>{count} runs in [{start:.2f}, {end:.2f}) {escape(unit)}</title></rect>'
        )
    overflow = "\u2265 " if high is not None and finite[-1] > high else ""
    base, middle = _HEAD + plot_h, _HEAD + plot_h / 2
    parts.append(
        f'<line x1="{_PAD}" y1="{base}" x2="{_PAD + plot_w}" y2="{base}" stroke="#333"/>'
        f'<text x="{_PAD}" y="{base + 13}" font-size="10">{low:.2f}</text>'
        f'<text x="{_PAD + plot_w / 2:.1f}" y="{base + 13}" font-size="10" text-anchor="middle">'
        f"{low + span / 2:.2f}</text>"
        f'<text x="{_PAD + plot_w}" y="{base + 13}" font-size="10" text-anchor="end">'
        f"{overflow}{top:.2f} {escape(unit)}</text>"
        f'<text x="{_PAD - 4}" y="{_HEAD + 4}" font-size="10" text-anchor="end">{tallest}</text>'
        f'<text x="{_PAD - 4}" y="{base}" font-size="10" text-anchor="end">0</text>'
        f'<text x="10" y="{middle:.0f}" font-size="10" transform="rotate(-90 10,{middle:.0f})"'
        ' text-anchor="middle">runs</text>'
    )
    if threshold is not None:
        x = _PAD + plot_w * (threshold - low) / span
        parts.append(
            f'<line class="threshold" x1="{x:.1f}" y1="{_HEAD - 6}" x2="{x:.1f}" y2="{base}"'
            f' stroke="#c62828" stroke-width="2" stroke-dasharray="5 3"/>'
            f'<text x="{x:.1f}" y="{base + 27}" font-size="10" fill="#c62828" text-anchor="middle">'
            f"threshold {threshold:g} {escape(unit)}</text>"
        )
    return frame(_W, _H, "".join(parts), title)


_CELL, _LEFT, _TOP = 54, 112, 44


def _labels(axis: Mapping[str, Any], present: bool) -> list[str]:
    """Bin labels of an ODD axis (``low-high``), and ``n/a`` when some scenario lacks the parameter."""
    width = (float(axis["high"]) - float(axis["low"])) / int(axis["bins"])
    labels = [
        f"{float(axis['low']) + k * width:.3g}-{float(axis['low']) + (k + 1) * width:.3g}"
        for k in range(int(axis["bins"]))
    ]
    return [*labels, "n/a"] if present else labels


def heat_map(cells: Sequence[Mapping[str, Any]], axes: Sequence[Mapping[str, Any]], x: str, y: str) -> str:
    """Campaign runs per cell of two ODD parameters ``x`` and ``y`` (summed over the others).

    Shade counts runs; an unreached cell is hatched grey; a cell with failed runs has a red border and
    says how many failed. ``cells`` are the campaign's ``{"cell", "runs", "failed"}`` records with one
    index per axis (``-1`` where the scenario has no such parameter).
    """
    names = [str(a["name"]) for a in axes]
    if x not in names or y not in names:
        raise ValueError(f"heat map over {x} and {y}: the ODD axes are {', '.join(names)}")
    ix, iy = names.index(x), names.index(y)
    counts: dict[tuple[int, int], list[int]] = {}
    for record in cells:
        cell = list(record["cell"])
        key = (int(cell[ix]), int(cell[iy]))
        seen = counts.setdefault(key, [0, 0])
        seen[0] += int(record["runs"])
        seen[1] += int(record["failed"])
    cols = _labels(axes[ix], any(k[0] < 0 for k in counts))
    rows = _labels(axes[iy], any(k[1] < 0 for k in counts))
    most = max((n for n, _ in counts.values()), default=0)
    width, height = _LEFT + _CELL * len(cols) + 12, _TOP + _CELL * len(rows) + 44
    title = f"campaign runs per ODD cell: {y} over {x}"
    parts = [
        '<defs><pattern id="unreached" width="6" height="6" patternUnits="userSpaceOnUse">'
        '<rect width="6" height="6" fill="#f5f5f5"/><path d="M0,6 L6,0" stroke="#bdbdbd"/></pattern></defs>',
        f'<text x="{width / 2:.0f}" y="14" font-size="12" font-weight="bold" text-anchor="middle">'
        f"{escape(title)}</text>",
    ]
    for r, row_label in enumerate(rows):
        # the first bin at the bottom, as on a plot
        cy = _TOP + _CELL * (len(rows) - 1 - r)
        parts.append(
            f'<text x="{_LEFT - 6}" y="{cy + _CELL / 2 + 4:.0f}" font-size="10" text-anchor="end">'
            f"{escape(row_label)}</text>"
        )
        for c in range(len(cols)):
            key = (c if c < int(axes[ix]["bins"]) else -1, r if r < int(axes[iy]["bins"]) else -1)
            runs, failed = counts.get(key, [0, 0])
            cx = _LEFT + _CELL * c
            if runs == 0:
                fill, ink, text = "url(#unreached)", "#757575", "0"
            else:
                share = runs / most
                fill = blend((227, 242, 253), (13, 71, 161), math.sqrt(share))
                ink = "#fff" if share > 0.45 else "#000"
                text = str(runs)
            stroke = ' stroke="#c62828" stroke-width="3"' if failed else ' stroke="#fff" stroke-width="1"'
            tip = f"{x} {cols[c]}, {y} {row_label}: {runs} runs, {failed} failed"
            parts.append(
                f'<g class="odd-cell"><title>{escape(tip)}</title>'
                f'<rect x="{cx}" y="{cy}" width="{_CELL}" height="{_CELL}" fill="{fill}"{stroke}/>'
                f'<text x="{cx + _CELL / 2:.0f}" y="{cy + _CELL / 2 + 4:.0f}" font-size="11" fill="{ink}"'
                f' text-anchor="middle">{text}</text>'
                + (
                    f'<text x="{cx + _CELL / 2:.0f}" y="{cy + _CELL - 6}" font-size="9" fill="{ink}"'
                    f' text-anchor="middle">{failed} failed</text>'
                    if failed
                    else ""
                )
                + "</g>"
            )
    bottom = _TOP + _CELL * len(rows)
    for c, col_label in enumerate(cols):
        parts.append(
            f'<text x="{_LEFT + _CELL * c + _CELL / 2:.0f}" y="{bottom + 14}" font-size="10"'
            f' text-anchor="middle">{escape(col_label)}</text>'
        )
    parts.append(
        f'<text x="{_LEFT + _CELL * len(cols) / 2:.0f}" y="{bottom + 32}" font-size="11"'
        ' text-anchor="middle">'
        f"{escape(x)} [{escape(str(axes[ix]['unit']))}]</text>"
        f'<text x="8" y="{_TOP - 10}" font-size="11">{escape(y)} [{escape(str(axes[iy]["unit"]))}]</text>'
    )
    return frame(width, height, "".join(parts), title)


def blend(low: tuple[int, int, int], high: tuple[int, int, int], share: float) -> str:
    """The colour ``share`` of the way from ``low`` to ``high``, as ``#rrggbb``."""
    r, g, b = (round(a + (z - a) * share) for a, z in zip(low, high, strict=True))
    return f"#{r:02x}{g:02x}{b:02x}"
