"""Every output of the safety case from one call, byte-identical for the same evidence.

``report.html`` (self-contained: inline CSS and SVG, the bundle embedded, a content security policy
that forbids every network request), ``report.md``, ``evidence.json`` with ``evidence.schema.json``,
``argument.gsn.yaml`` (gsn2x format) and ``junit.xml`` (one test case per proof and per property).
Nothing depends on the clock or the machine, so a re-render can be compared byte for byte.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import jinja2

from reports.diagram import COLOURS, svg
from reports.errors import ReportError
from reports.evidence import Evidence, schema
from reports.figures import histogram
from reports.gsn import Argument, argue
from reports.wellformed import RULES, Violation, check

__all__ = ["CSP", "FILES", "RenderError", "junit", "render", "texts", "yaml_text"]

FILES = (
    "report.html",
    "report.md",
    "evidence.json",
    "evidence.schema.json",
    "argument.gsn.yaml",
    "junit.xml",
)
CSP = "default-src 'none'; style-src 'unsafe-inline'; img-src data:"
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
            time=f"{seconds:.6f}",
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
    proofs.set("time", f"{total:.6f}")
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
    }


def _margins(evidence: Evidence) -> list[str]:
    """Histograms of each run's minimum TTC and time headway (scenario runs and campaign worst runs)."""
    ttc = [r.metrics.get("min_ttc") for r in evidence.scenarios]
    thw = [r.metrics.get("min_headway") for r in evidence.scenarios]
    if evidence.campaign is not None:
        ttc += [w.get("min_ttc") for w in evidence.campaign["worst"]]
    return [
        histogram([float(v) for v in ttc if v is not None], "minimum TTC per run", "s"),
        histogram([float(v) for v in thw if v is not None], "minimum time headway per scenario run", "s"),
    ]


def texts(
    evidence: Evidence, *, graph_sha256: str | None = None, domain_sha256: str | None = None
) -> dict[str, str]:
    """Every output file's text, by file name (see :data:`FILES`)."""
    argument = argue(evidence, graph_sha256=graph_sha256, domain_sha256=domain_sha256)
    violations = check(argument)
    env = _environment()
    context = _context(evidence, argument, violations)
    data = {"evidence": evidence.to_dict(), "argument": argument.to_dict()}
    html = env.get_template("report.html.j2").render(
        **context, diagram=svg(argument), embedded=_embedded(data), margins=_margins(evidence)
    )
    markdown = env.get_template("report.md.j2").render(**context)
    return {
        "report.html": html,
        "report.md": markdown,
        "evidence.json": evidence.to_json(),
        "evidence.schema.json": json.dumps(schema(), indent=2, sort_keys=True) + "\n",
        "argument.gsn.yaml": yaml_text(argument),
        "junit.xml": junit(evidence),
    }


def render(
    evidence: Evidence,
    out_dir: Path,
    *,
    graph_sha256: str | None = None,
    domain_sha256: str | None = None,
) -> dict[str, Path]:
    """Write every output into ``out_dir`` (created if missing); return the paths by file name."""
    written: dict[str, Path] = {}
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        for name, text in texts(evidence, graph_sha256=graph_sha256, domain_sha256=domain_sha256).items():
            path = out_dir / name
            path.write_bytes(text.encode("utf-8"))
            written[name] = path
    except OSError as error:
        raise RenderError(f"{out_dir}: cannot write the report: {error}") from None
    return written
