"""Entry point of ``arbiter``: one sub-command per module of this package.

Each sub-command module defines ``register(subparsers)`` that adds its parser and sets
``func(args) -> int`` as the default; the exit code is what ``func`` returns. Whatever the
sub-command, Ctrl-C ends it without a traceback (exit 130) and a closed output pipe
(``arbiter verify | head``) ends it quietly (exit 141, as a shell reports SIGPIPE).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence
from typing import Any

from arbiter.output import silence_stdout

__all__ = [
    "COMMANDS",
    "EXIT_BROKEN_PIPE",
    "EXIT_INTERRUPTED",
    "add_command",
    "build_parser",
    "main",
]

COMMANDS: tuple[str, ...] = ("demo", "verify", "simulate", "fuzz", "replay", "report", "safety_case")

EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141


def add_command(
    subparsers: Any, name: str, *, help: str, doc: str | None, run: Callable[[argparse.Namespace], int]
) -> argparse.ArgumentParser:
    """Add the sub-command ``name``: listed with ``help``, described by ``doc`` (its module's
    docstring) past the first paragraph as written, running ``run``."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        name,
        help=help,
        description=doc.split("\n\n", 1)[1] if doc else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.set_defaults(func=run)
    return parser


def build_parser() -> argparse.ArgumentParser:
    """The full parser, with every sub-command whose module is present."""
    parser = argparse.ArgumentParser(
        prog="arbiter",
        description="Build, prove, test and argue the safety of arbitration graphs.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"arbiter.{name}")
        except ModuleNotFoundError as error:
            if error.name == f"arbiter.{name}":
                continue
            raise
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``arbiter`` with ``argv`` (default: the process arguments); return the exit code."""
    try:
        return _run(argv)
    except KeyboardInterrupt:
        print("\narbiter: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        silence_stdout()
        return EXIT_BROKEN_PIPE


def _run(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        sys.stdout.flush()
        return 2
    code: int = args.func(args)
    sys.stdout.flush()
    return code


if __name__ == "__main__":
    sys.exit(main())
