"""The safety argument in Goal Structuring Notation, generated from an evidence bundle.

Never edited by hand: every goal, strategy and solution comes from the bundle, and each node's status
is what the evidence says about it. ``not supported`` (counter-evidence: a counterexample or a failed
property), ``stale`` (evidence of another graph or scenario file than the current one), ``weak``
(bounded, vacuous or unknown verdicts; open known-unsafe scenarios), ``undeveloped`` (coverage is
missing, so the claim has no evidence yet) and ``supported``. A goal or strategy shows the worst
status of itself and everything below it, so the top goal is only green when the whole argument is.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, TypeAlias

from reports.evidence import Evidence
from reports.runs import file_sha256

__all__ = [
    "PREFIX",
    "RANK",
    "Argument",
    "Node",
    "NodeStatus",
    "NodeType",
    "argue",
    "scenario_is_stale",
]

NodeType: TypeAlias = Literal["Goal", "Strategy", "Solution", "Context", "Assumption", "Justification"]
NodeStatus: TypeAlias = Literal["supported", "undeveloped", "weak", "stale", "not supported"]

#: Worse statuses rank higher; a parent takes the highest rank below it.
RANK: dict[NodeStatus, int] = {"supported": 0, "undeveloped": 1, "weak": 2, "stale": 3, "not supported": 4}
PREFIX: dict[NodeType, str] = {
    "Goal": "G",
    "Strategy": "S",
    "Solution": "Sn",
    "Context": "C",
    "Assumption": "A",
    "Justification": "J",
}
_WEAK = {"bounded", "vacuous", "unknown"}


@dataclass(frozen=True, slots=True)
class Node:
    """One GSN element. ``evidence`` points into the bundle (``verification/2``); ``detail`` holds what
    an assessor needs beside the claim (a counterexample, a replay command)."""

    id: str
    type: NodeType
    text: str
    status: NodeStatus = "supported"
    supported_by: tuple[str, ...] = ()
    in_context_of: tuple[str, ...] = ()
    undeveloped: bool = False
    evidence: str = ""
    detail: str = ""


@dataclass(frozen=True, slots=True)
class Argument:
    """A GSN argument: nodes in generation order, plus the known-unsafe scenarios and residual risk."""

    nodes: tuple[Node, ...]
    known_unsafe: tuple[dict[str, Any], ...] = ()
    residual_risk: dict[str, Any] = field(default_factory=dict)

    def node(self, node_id: str) -> Node:
        """The node called ``node_id``."""
        for item in self.nodes:
            if item.id == node_id:
                return item
        raise KeyError(f"no GSN node {node_id!r} in this argument")

    def goals(self, status: NodeStatus) -> tuple[str, ...]:
        """Ids of the goals with ``status``."""
        return tuple(n.id for n in self.nodes if n.type == "Goal" and n.status == status)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "nodes": [
                {
                    "id": n.id,
                    "type": n.type,
                    "text": n.text,
                    "status": n.status,
                    "supportedBy": list(n.supported_by),
                    "inContextOf": list(n.in_context_of),
                    "undeveloped": n.undeveloped,
                    "evidence": n.evidence,
                    "detail": n.detail,
                }
                for n in self.nodes
            ],
            "known_unsafe": list(self.known_unsafe),
            "residual_risk": self.residual_risk,
        }


class _Builder:
    """Numbers nodes per type in creation order, so equal evidence gives equal ids."""

    def __init__(self) -> None:
        self.nodes: dict[str, Node] = {}
        self.counts: dict[str, int] = {}
        self.shared: dict[str, str] = {}

    def add(self, kind: NodeType, text: str, **fields: Any) -> str:
        prefix = PREFIX[kind]
        self.counts[prefix] = self.counts.get(prefix, 0) + 1
        node_id = f"{prefix}{self.counts[prefix]}"
        self.nodes[node_id] = Node(node_id, kind, text, **fields)
        return node_id

    def once(self, key: str, kind: NodeType, text: str) -> str:
        """A node shared by several parents (an assumption), created on first use."""
        if key not in self.shared:
            self.shared[key] = self.add(kind, text)
        return self.shared[key]

    def link(self, parent: str, children: Iterable[str], context: Iterable[str] = ()) -> None:
        node = self.nodes[parent]
        self.nodes[parent] = replace(
            node,
            supported_by=node.supported_by + tuple(children),
            in_context_of=node.in_context_of + tuple(context),
        )


def scenario_is_stale(file: str, recorded: str, name: str = "") -> bool:
    """Whether the scenario file is gone or its bytes no longer hash to ``recorded``.

    A bundle read on another machine names a path that may not exist there; a built-in scenario is
    then looked up in this installation's library by ``name``.
    """
    from scenario_library import library

    path = Path(file)
    if not path.is_file() and name in library.names():
        path = library.path(name)
    return not path.is_file() or file_sha256(path) != recorded


def _counterexample_text(result: Mapping[str, Any], spec: str) -> str:
    lines = []
    for witness in result.get("counterexamples", []):
        lines.append(str(witness.get("summary", "counterexample")))
        ticks = witness.get("ticks") or []
        if ticks:
            lines.append("situation: " + json.dumps(ticks[0].get("situation", {}), sort_keys=True))
    lines.append(f"replay: arbiter verify --graph {spec}")
    return "\n".join(lines)


def argue(
    evidence: Evidence,
    *,
    graph_sha256: str | None = None,
    domain_sha256: str | None = None,
) -> Argument:
    """The GSN argument for ``evidence``.

    ``graph_sha256`` / ``domain_sha256`` are the current graph's fingerprints (when known): evidence of
    another graph is stale. Scenario files are re-hashed from their recorded paths.
    """
    config = evidence.configuration
    spec = config.spec
    b = _Builder()
    top = b.add("Goal", f"The behavior generation of graph {config.graph} is acceptably safe within its ODD")
    c_graph = b.add(
        "Context", f"Arbitration graph {config.graph} ({spec}), structure sha256 {config.graph_sha256}"
    )
    c_domain = b.add("Context", f"Domain: {config.domain} (sha256 {config.domain_sha256})")
    c_odd = b.add("Context", "Operational design domain: " + json.dumps(config.odd, sort_keys=True))
    b.link(top, [], [c_graph, c_domain, c_odd])
    stale_graph = (graph_sha256 is not None and graph_sha256 != config.graph_sha256) or (
        domain_sha256 is not None and domain_sha256 != config.domain_sha256
    )

    # Arbitration structure: one goal per Z3 property.
    s_structure = b.add("Strategy", "Argument over the arbitration structure: Z3 proofs under the domain")
    rate = evidence.indicators.get("domain_violation_rate")
    a_domain = b.add(
        "Assumption",
        f"Every situation satisfies the domain {config.domain}; monitored at run time"
        f" (violation rate {rate if rate is not None else 'not measured'})",
    )
    proof_goals = []
    for index, result in enumerate(evidence.verification):
        status: NodeStatus = "supported"
        detail = result.get("explanation", "")
        if result["status"] == "counterexample":
            status, detail = "not supported", _counterexample_text(result, spec)
        elif result["status"] in _WEAK:
            status = "weak"
        if stale_graph:
            status = "stale"
        goal = b.add(
            "Goal", f"Property '{result['name']}' holds for {config.graph}", status=status, detail=detail
        )
        solution = b.add(
            "Solution",
            f"Z3 verdict: {result['status']}",
            evidence=f"verification/{index}",
            detail=str(result.get("rests_on", "")),
        )
        assumptions = [
            b.once(
                f"command:{name}",
                "Assumption",
                f"The command of {name} succeeds where its precondition holds",
            )
            for name in result.get("commands", [])
        ]
        b.link(goal, [solution], assumptions)
        proof_goals.append(goal)
    b.link(s_structure, proof_goals, [a_domain])

    # Behaviors: closed-loop properties and command preconditions.
    s_behaviors = b.add(
        "Strategy", "Argument over the behaviors: safety properties and command preconditions"
    )
    names: dict[str, None] = {}
    for run in evidence.scenarios:
        names.update((str(v["property"]), None) for v in run.verdicts)
    failures = dict(evidence.campaign["failures"]) if evidence.campaign else {}
    names.update((name, None) for name in failures)
    behavior_goals = []
    for name in names:
        failed_in = [run for run in evidence.scenarios if name in run.failed]
        count = int(failures.get(name, 0))
        status = "not supported" if failed_in or count else "supported"
        detail = "; ".join(
            [f"failed in scenario {run.name}: {run.replay} --graph {spec}" for run in failed_in]
            + ([f"failed in {count} campaign runs"] if count else [])
        )
        goal = b.add(
            "Goal", f"Safety property '{name}' holds in every closed-loop run", status=status, detail=detail
        )
        solution = b.add(
            "Solution",
            f"Verdicts of {len(evidence.scenarios)} scenario runs and the campaign",
            evidence="scenarios",
        )
        b.link(goal, [solution])
        behavior_goals.append(goal)
    totals: dict[str, int] = {}
    for run in evidence.scenarios:
        for behavior, count in run.command_failures.items():
            totals[behavior] = totals.get(behavior, 0) + count
    for behavior, precondition in sorted(evidence.preconditions.items()):
        count = totals.get(behavior, 0)
        goal = b.add(
            "Goal",
            f"The command of {behavior} succeeds wherever its precondition holds: {precondition}",
            status="not supported" if count else "supported",
            detail=f"{count} failed command ticks in scenario runs" if count else "",
        )
        solution = b.add(
            "Solution", f"Closed-loop command failures of {behavior}: {count}", evidence="scenarios"
        )
        assumption = b.once(
            f"command:{behavior}",
            "Assumption",
            f"The command of {behavior} succeeds where its precondition holds",
        )
        b.link(goal, [solution], [assumption])
        behavior_goals.append(goal)
    b.link(s_behaviors, behavior_goals)

    # Scenarios: the built-in library, real CommonRoad files and the campaign.
    s_scenarios = b.add(
        "Strategy",
        "Argument over scenarios: built-in library, real CommonRoad files and a random campaign in the ODD",
    )
    groups = (
        ("builtin", "Every built-in scenario runs without a failed property", "no built-in scenario was run"),
        (
            "file",
            "Every real CommonRoad scenario given by path runs without a failed property",
            "no CommonRoad file was given (arbiter safety-case --scenario FILE.xml)",
        ),
    )
    scenario_groups = []
    for source, claim, gap in groups:
        group = b.add("Goal", claim)
        scenario_goals = []
        for index, run in enumerate(evidence.scenarios):
            if run.source != source:
                continue
            recorded = config.scenario_files.get(run.name, "")
            stale = recorded != run.sha256 or scenario_is_stale(run.file, run.sha256, run.name)
            failed = run.failed
            status = "not supported" if failed else "stale" if stale else "supported"
            detail = (f"failed: {', '.join(failed)}; " if failed else "") + (
                "scenario file changed since the evidence was produced; " if stale else ""
            )
            goal = b.add(
                "Goal",
                f"Scenario {run.name} is passed safely",
                status=status,
                detail=detail + f"replay: {run.replay} --graph {spec}",
            )
            solution = b.add(
                "Solution",
                f"Run of {run.name}: {run.outcome}, min TTC {run.metrics.get('min_ttc')}",
                evidence=f"scenarios/{index}",
            )
            b.link(goal, [solution])
            scenario_goals.append(goal)
        if scenario_goals:
            b.link(group, scenario_goals)
        else:
            b.nodes[group] = replace(b.nodes[group], undeveloped=True, status="undeveloped", detail=gap)
        scenario_groups.append(group)
    residual: dict[str, Any] = {}
    if evidence.campaign is not None:
        bound = evidence.campaign["failure_bound"]
        runs = int(evidence.campaign["runs"])
        residual = {
            "runs": runs,
            "failed_runs": bound["failed_runs"],
            "upper": bound["high"],
            "confidence": bound["confidence"],
        }
        reproduced = int(evidence.campaign["reproduced"])
        replays = "; ".join(str(w["replay"]) for w in evidence.campaign["worst"])
        unreproduced = ""
        if reproduced < runs:
            unreproduced = f"only {reproduced}/{runs} runs reproduced their stored outcome when replayed; "
        g_campaign = b.add(
            "Goal",
            f"Random scenarios in the ODD fail at a rate of at most {bound['high']:.4f}"
            f" ({bound['confidence']:.0%} Clopper-Pearson; {bound['failed_runs']}/{runs} runs failed)",
            status="not supported" if bound["failed_runs"] else "weak" if unreproduced else "supported",
            detail=unreproduced + replays,
        )
        b.link(g_campaign, [b.add("Solution", f"Campaign of {runs} runs", evidence="campaign")])
    else:
        g_campaign = b.add(
            "Goal", "Random scenarios in the ODD are tested", undeveloped=True, status="undeveloped"
        )
    known = tuple(evidence.known_unsafe)
    g_known = b.add(
        "Goal",
        f"Known-unsafe scenarios are identified ({len(known)} open)",
        status="weak" if known else "supported",
        detail="; ".join(f"{k['name']} ({k['property']}): {k['replay']}" for k in known),
    )
    j_known = b.add(
        "Justification",
        "ISO 21448: known-unsafe scenarios are the campaign failures and open regression-corpus entries",
    )
    b.link(g_known, [b.add("Solution", "Known-unsafe scenario list", evidence="known_unsafe")], [j_known])
    b.link(s_scenarios, [*scenario_groups, g_campaign, g_known])

    # Coverage.
    s_coverage = b.add("Strategy", "Argument over coverage of the graph and the ODD")
    coverage = evidence.coverage
    missing = list(coverage["leaves"]["missing"])
    mcdc = coverage.get("mcdc", {})
    cells = coverage.get("odd_cells", {})
    claims = [
        ("Every behavior was selected in some run", not missing, "missing: " + ", ".join(missing)),
        (
            "Every condition atom's MC/DC pair was shown",
            mcdc.get("shown") == mcdc.get("total"),
            f"{mcdc.get('shown')}/{mcdc.get('total')} pairs shown",
        ),
        (
            "Every ODD cell was reached",
            cells.get("total") is not None and cells.get("reached") == cells.get("total"),
            f"{cells.get('reached')}/{cells.get('total')} cells reached",
        ),
    ]
    pairs = coverage.get("odd_pairs")
    if pairs is not None:
        claims.append(
            (
                "Every pair of values of two ODD parameters was reached (2-way coverage)",
                pairs["reached"] == pairs["total"],
                f"{pairs['reached']}/{pairs['total']} pairs reached",
            )
        )
    coverage_goals = []
    for text, complete, gap in claims:
        if complete:
            goal = b.add("Goal", text)
            b.link(goal, [b.add("Solution", "Coverage summary", evidence="coverage")])
        else:
            goal = b.add("Goal", text, status="undeveloped", undeveloped=True, detail=gap)
        coverage_goals.append(goal)
    b.link(s_coverage, coverage_goals)

    b.link(top, [s_structure, s_behaviors, s_scenarios, s_coverage])
    return Argument(_propagate(b.nodes, top), known, residual)


def _propagate(nodes: dict[str, Node], root: str) -> tuple[Node, ...]:
    """Give each goal and strategy the worst status of itself and what supports it."""
    done: dict[str, NodeStatus] = {}

    def worst(node_id: str) -> NodeStatus:
        if node_id in done:
            return done[node_id]
        node = nodes[node_id]
        status = node.status
        for child in node.supported_by:
            below = worst(child)
            if RANK[below] > RANK[status]:
                status = below
        done[node_id] = status
        return status

    worst(root)
    return tuple(replace(n, status=done.get(n.id, n.status)) for n in nodes.values())
