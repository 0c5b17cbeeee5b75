"""``arbiter report``: the safety-case report of an evidence bundle.

Reads ``EVIDENCE.json`` (as written by ``arbiter safety-case``; a directory stands for its
evidence.json), builds the GSN argument and writes into ``-o OUT_DIR``: report.html, report.md,
evidence.json, evidence.schema.json, argument.gsn.yaml, junit.xml, the figures as figures/*.svg
and the worst campaign runs' scenarios as replays/*.xml. With ``--graph MODULE:ATTR`` the evidence
is compared with that graph as it is now: proofs of another graph or domain are marked stale.
Exit code 0 when the top goal is supported, 1 when it is not (red, amber, grey or stale), 2 for a
missing or invalid bundle or an unusable graph.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from arbiter.cli import add_command
from arbiter.errors import UsageError

__all__ = ["register", "run", "write"]


def register(subparsers: Any) -> None:
    """Add the ``report`` sub-command."""
    parser = add_command(
        subparsers, "report", help="write the safety-case report of an evidence bundle", doc=__doc__, run=run
    )
    parser.add_argument(
        "evidence",
        type=Path,
        metavar="EVIDENCE.json",
        help="an evidence bundle, or the directory holding evidence.json",
    )
    parser.add_argument("-o", "--out", type=Path, required=True, metavar="OUT_DIR", help="output directory")
    parser.add_argument(
        "--graph", default=None, metavar="MODULE:ATTR", help="the current graph, to detect stale proofs"
    )


def write(evidence: Any, out: Path, graph: str | None = None) -> int:
    """Render ``evidence`` into ``out``; print where and the top goal's status; return the exit code."""
    from reports.evidence import domain_fingerprint, graph_fingerprint
    from reports.gsn import argue
    from reports.render import render

    graph_sha = domain_sha = None
    if graph is not None:
        from arbiter.simulate import load_experiment

        root = load_experiment(graph).graph
        graph_sha, domain_sha = graph_fingerprint(root), domain_fingerprint(root)
    written = render(evidence, out, graph_sha256=graph_sha, domain_sha256=domain_sha)
    top = argue(evidence, graph_sha256=graph_sha, domain_sha256=domain_sha).nodes[0]
    print(f"top goal: {top.status}: {top.text}")
    folders: dict[str, int] = {}
    for name in sorted(written):
        folder, slash, _ = name.partition("/")
        if slash:
            folders[folder] = folders.get(folder, 0) + 1
        else:
            print(f"  {written[name]}")
    for folder, count in sorted(folders.items()):
        print(f"  {out / folder}/ ({count} files)")
    return 0 if top.status == "supported" else 1


def run(args: argparse.Namespace) -> int:
    """Load, argue, render."""
    from reports.evidence import EvidenceError, load
    from reports.render import RenderError

    try:
        path = args.evidence / "evidence.json" if args.evidence.is_dir() else args.evidence
        evidence = load(path)
        return write(evidence, args.out, args.graph)
    except (EvidenceError, RenderError, UsageError) as error:
        print(f"arbiter report: {error}")
        return 2
