"""Every output of the safety case from one call, byte-identical for the same evidence.

``report.html`` (self-contained: inline CSS and SVG, the bundle embedded, a content security policy
that forbids every network request), ``report.md`` (its figures as ``figures/*.svg`` beside it),
``evidence.json`` with ``evidence.schema.json``, ``argument.gsn.yaml`` (gsn2x format), ``junit.xml``
(one test case per proof and per property) and ``replays/*.xml`` (the worst campaign runs' scenarios).
Nothing depends on the clock or the machine, so a re-render can be compared byte for byte.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import jinja2

from reports.diagram import COLOURS, svg
from reports.errors import ReportError
from reports.evidence import Evidence, schema
from reports.figures import THW_THRESHOLD, TTC_THRESHOLD, heat_map, histogram
from reports.graph_figure import graph_figure
from reports.gsn import Argument, argue
from reports.timeline import timeline
from reports.wellformed import RULES, Violation, check
from reports.worst_cases import replay_files, worst_cases

__all__ = ["CSP", "FILES", "HEAT_MAPS", "RenderError", "figures", "junit", "render", "texts", "yaml_text"]

FILES = (
    "report.html",
    "report.md",
    "evidence.json",
    "evidence.schema.json",
    "argument.gsn.yaml",
    "junit.xml",
)
CSP = "default-src 'none'; style-src 'unsafe-inline'; img-src data:"
HEAT_MAPS = (("speed_limit", "density"), ("lanes", "ego_speed"))
"""The pairs of ODD parameters the coverage heat maps show (the first two axes when neither pair is
in the bundle's ODD)."""
_WEAK = {"bounded", "vacuous", "unknown"}


class RenderError(ReportError, OSError):
    """The output directory cannot be written."""


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("reports", "templates"),
        autoescape=jinja2.select_autoescape(("html", "html.j2"), default_for_string=False, default=False),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["cell"] = lambda value: str(value).replace("|", "\\|").replace("\n", " ")
    env.filters["num"] = _number
    return env


def _number(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _embedded(data: Any) -> str:
    """JSON safe inside a ``<script type="application/json">`` block (no ``</script>`` breakout)."""
    text = json.dumps(data, sort_keys=True, allow_nan=False)
    return text.replace("&", "\\u0026").replace("<", "\\u003c").replace(">", "\\u003e")


def yaml_text(argument: Argument) -> str:
    """The argument in gsn2x's YAML format: each id maps to its text, links and undeveloped flag.

    Written line by line (texts as JSON strings, which YAML reads as double-quoted scalars) so the
    layout matches gsn2x's examples: block mappings per node, flow lists of ids.
    """
    lines = ["# GSN argument generated from the evidence bundle; gsn2x format."]
    for node in argument.nodes:
        lines.append(f"{node.id}:")
        lines.append(f"  text: {json.dumps(node.text, ensure_ascii=False)}")
        lines.append(f"  nodeType: {node.type}")
        if node.supported_by:
            lines.append(f"  supportedBy: [{', '.join(node.supported_by)}]")
        if node.in_context_of:
            lines.append(f"  inContextOf: [{', '.join(node.in_context_of)}]")
        if node.undeveloped:
            lines.append("  undeveloped: true")
        lines.append("")
    return "\n".join(lines)


def _property_cases(evidence: Evidence) -> list[tuple[str, str]]:
    """(property, failure message or "") aggregated over scenario runs and the campaign."""
    names: dict[str, list[str]] = {}
    for run in evidence.scenarios:
        for verdict in run.verdicts:
            failures = names.setdefault(str(verdict["property"]), [])
            if not verdict["holds"]:
                failures.append(f"scenario {run.name}: {verdict.get('message') or verdict.get('actual')}")
    if evidence.campaign is not None:
        for name, count in evidence.campaign["failures"].items():
            failures = names.setdefault(name, [])
            if count:
                failures.append(f"{count} campaign runs")
    return [(name, "; ".join(found)) for name, found in names.items()]


def junit(evidence: Evidence) -> str:
    """JUnit XML: suite ``verification`` (one case per proof) and ``properties`` (one per property)."""
    graph = evidence.configuration.graph
    spec = evidence.configuration.spec
    suites = ET.Element("testsuites", name=f"safety case of {graph}")
    proofs = ET.SubElement(suites, "testsuite", name="verification")
    failed = skipped = 0
    total = 0.0
    for result in evidence.verification:
        seconds = float(result.get("seconds", 0.0))
        total += seconds
        case = ET.SubElement(
            proofs,
            "testcase",
            name=str(result["name"]),
            classname=f"verification.{graph}",
            time=f"{seconds:.3f}",
        )
        if result["status"] == "counterexample":
            failed += 1
            element = ET.SubElement(
                case, "failure", message=str(result["explanation"]), type="counterexample"
            )
            witnesses = [str(w.get("summary", "")) for w in result.get("counterexamples", [])]
            element.text = "\n".join([*witnesses, f"replay: arbiter verify --graph {spec}"])
        elif result["status"] in _WEAK:
            skipped += 1
            ET.SubElement(case, "skipped", message=f"{result['status']}: {result['explanation']}")
    proofs.set("tests", str(len(evidence.verification)))
    proofs.set("failures", str(failed))
    proofs.set("errors", "0")
    proofs.set("skipped", str(skipped))
    proofs.set("time", f"{total:.3f}")
    cases = _property_cases(evidence)
    properties = ET.SubElement(suites, "testsuite", name="properties")
    failing = 0
    for name, message in cases:
        case = ET.SubElement(properties, "testcase", name=name, classname=f"properties.{graph}", time="0")
        if message:
            failing += 1
            ET.SubElement(case, "failure", message=message, type="property")
    properties.set("tests", str(len(cases)))
    properties.set("failures", str(failing))
    properties.set("errors", "0")
    properties.set("skipped", "0")
    properties.set("time", "0")
    suites.set("tests", str(len(evidence.verification) + len(cases)))
    suites.set("failures", str(failed + failing))
    suites.set("errors", "0")
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="unicode") + "\n"


def _context(evidence: Evidence, argument: Argument, violations: tuple[Violation, ...]) -> dict[str, Any]:
    top = argument.nodes[0]
    marked = [n for n in argument.nodes if n.type == "Goal" and n.status != "supported"]
    return {
        "evidence": evidence,
        "config": evidence.configuration,
        "argument": argument,
        "top": top,
        "marked": marked,
        "violations": violations,
        "rules": RULES,
        "colours": COLOURS,
        "csp": CSP,
        "spec": evidence.configuration.spec,
        "cases": _property_cases(evidence),
        "thresholds": {"ttc": TTC_THRESHOLD, "thw": THW_THRESHOLD},
    }


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "run"


def _heat_pairs(axes: Sequence[Mapping[str, Any]]) -> list[tuple[str, str]]:
    names = [str(a["name"]) for a in axes]
    pairs = [(x, y) for x, y in HEAT_MAPS if x in names and y in names]
    return pairs or ([(names[0], names[1])] if len(names) >= 2 else [])


def _minima(evidence: Evidence, margins: list[Any], metric: str) -> list[Any]:
    """A metric's minimum per run: the scenario runs', then the campaign's."""
    return [r.metrics.get(metric) for r in evidence.scenarios] + [m[metric] for m in margins]


def figures(evidence: Evidence) -> dict[str, dict[str, str]]:
    """Every figure's SVG by file name (``figures/...``), in groups: ``graph``, ``margins``, ``odd``
    and ``timelines`` (the built-in and file scenario runs, then the worst campaign runs)."""
    order = [str(n["name"]) for n in evidence.structure if n["kind"] == "behavior"]
    campaign = evidence.campaign
    margins = campaign["margins"] if campaign is not None else []
    runs = f"{len(evidence.scenarios)} scenario runs" + (
        f" and {len(margins)} campaign runs" if campaign else ""
    )
    groups: dict[str, dict[str, str]] = {
        "graph": {"figures/graph.svg": graph_figure(evidence.structure, evidence.selections)},
        "margins": {
            f"figures/{name}.svg": histogram(
                [float(v) for v in minima if v is not None],
                f"minimum {what} per run ({runs})",
                "s",
                threshold=threshold,
                high=high,
            )
            for name, what, threshold, high, minima in (
                ("ttc", "TTC", TTC_THRESHOLD, 10.0, _minima(evidence, margins, "min_ttc")),
                ("thw", "time headway", THW_THRESHOLD, 4.0, _minima(evidence, margins, "min_headway")),
            )
        },
        "odd": {},
        "timelines": {},
    }
    if campaign is not None:
        for x, y in _heat_pairs(campaign["axes"]):
            groups["odd"][f"figures/odd-{x}-{y}.svg"] = heat_map(campaign["cells"], campaign["axes"], x, y)
    for index, run in enumerate(evidence.scenarios):
        name = f"figures/timeline-{index:02d}-{_slug(run.name)}.svg"
        title = f"scenario {run.name}: {run.outcome}"
        groups["timelines"][name] = timeline(run.timeline or [], run.dt, order, title)
    for worst in campaign["worst"] if campaign is not None else []:
        name = f"figures/timeline-campaign-run-{int(worst['index'])}.svg"
        title = f"campaign run {worst['index']} (seed {worst['seed']}): {worst.get('outcome', '')}"
        groups["timelines"][name] = timeline(worst["timeline"], float(worst["dt"]), order, title)
    return groups


def texts(
    evidence: Evidence, *, graph_sha256: str | None = None, domain_sha256: str | None = None
) -> dict[str, str]:
    """Every text output's content, by path relative to the output directory (see :data:`FILES`;
    the figures under ``figures/``)."""
    argument = argue(evidence, graph_sha256=graph_sha256, domain_sha256=domain_sha256)
    violations = check(argument)
    env = _environment()
    _, missing = replay_files(evidence)
    groups = figures(evidence)
    context = {
        **_context(evidence, argument, violations),
        "figures": groups,
        "worst": worst_cases(evidence, missing),
    }
    data = {"evidence": evidence.to_dict(), "argument": argument.to_dict()}
    html = env.get_template("report.html.j2").render(
        **context, diagram=svg(argument), embedded=_embedded(data)
    )
    markdown = env.get_template("report.md.j2").render(**context)
    outputs = {
        "report.html": html,
        "report.md": markdown,
        "evidence.json": evidence.to_json(),
        "evidence.schema.json": json.dumps(schema(), indent=2, sort_keys=True) + "\n",
        "argument.gsn.yaml": yaml_text(argument),
        "junit.xml": junit(evidence),
    }
    for group in groups.values():
        outputs.update(group)
    return outputs


def render(
    evidence: Evidence,
    out_dir: Path,
    *,
    graph_sha256: str | None = None,
    domain_sha256: str | None = None,
) -> dict[str, Path]:
    """Write every output into ``out_dir`` (created if missing); return the paths by relative name."""
    written: dict[str, Path] = {}
    outputs = {
        name: text.encode("utf-8")
        for name, text in texts(evidence, graph_sha256=graph_sha256, domain_sha256=domain_sha256).items()
    }
    outputs.update(replay_files(evidence)[0])
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        for name, data in outputs.items():
            path = out_dir / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            written[name] = path
    except OSError as error:
        raise RenderError(f"{out_dir}: cannot write the report: {error}") from None
    return written
