"""The safety case: GSN argument and report renderers built from the evidence.

- `Evidence`, `collect`, `load` (``evidence``): the bundle of proofs, runs, campaign and coverage,
  with the configuration hashes that tell current evidence from stale, and its JSON Schema.
- `Argument`, `Node`, `argue` (``gsn``): the GSN argument generated from a bundle, with node status.
- `check`, `Violation` (``wellformed``): gsn2x-style well-formedness rules.
- `render`, `texts` (``render``): HTML, Markdown, JSON, gsn2x YAML, JUnit XML and figures from one call.
- the pieces behind them: ``runs`` (closed-loop runs as evidence, decision sequences), ``diagram``
  (the GSN diagram), ``graph_figure`` (the graph shaded by selection share), ``timeline`` (behavior
  timelines), ``figures`` (histograms, ODD heat maps), ``worst_cases`` (the table and replay files).
- `ReportError` (``errors``) is the root of every error raised here.
"""

from reports.errors import ReportError
from reports.evidence import Evidence, EvidenceError, collect, load
from reports.gsn import Argument, Node, argue
from reports.render import RenderError, render, texts
from reports.wellformed import Violation, check

__all__ = [
    "Argument",
    "Evidence",
    "EvidenceError",
    "Node",
    "RenderError",
    "ReportError",
    "Violation",
    "argue",
    "check",
    "collect",
    "load",
    "render",
    "texts",
]
