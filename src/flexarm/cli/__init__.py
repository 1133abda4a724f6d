"""The ``flexarm`` command line: one subcommand per stage, ``--json`` everywhere.

Each subcommand lives in its own module of this package with a ``register(subparsers)``
function.  Errors the user can cause print one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from ..errors import FlexArmError
from ._common import end_progress

__all__ = ["main", "build_parser"]

# Subcommand modules, in the order of the pipeline.
COMMANDS = ["init", "modes", "equivalent", "design", "simulate", "compare", "tune", "export", "identify", "sweep", "report", "move"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="flexarm",
        description="Long flexible arms that stop shaking: beam modes, equivalent model, "
                    "flat output, ADRC/PID, and the impact experiment on a high-fidelity arm.")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="log more (repeatable)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING - 10 * args.verbose, format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.run(args) or 0)
    except FlexArmError as exc:
        end_progress()
        print(f"flexarm {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("flexarm: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
