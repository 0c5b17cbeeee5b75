"""Entry point of ``arbiter``: one sub-command per module of this package.

Each sub-command module defines ``register(subparsers)`` that adds its parser and sets
``func(args) -> int`` as the default; the exit code is what ``func`` returns.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = [
    "COMMANDS",
    "build_parser",
    "main",
]

COMMANDS: tuple[str, ...] = ("demo", "verify", "simulate")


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
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    code: int = args.func(args)
    return code


if __name__ == "__main__":
    sys.exit(main())
