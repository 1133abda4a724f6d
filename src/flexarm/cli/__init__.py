"""The ``flexarm`` command line: one subcommand per stage, ``--json`` everywhere.

Each subcommand lives in its own module of this package with a ``register(subparsers)``
function.  No failure prints a Python traceback (``--debug`` shows it); the exit status says
what happened (:data:`EXIT_CODES`, also in ``flexarm --help`` and the README).
"""

from __future__ import annotations

import os

# Before numpy is imported: the matrices here are small (tens of states), and on a 2-core machine
# OpenBLAS's thread pool costs more than it gives; a user's own setting wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import importlib
import logging
import sys

from ..errors import FlexArmError
from ._common import end_progress, one_line

__all__ = ["main", "build_parser", "EXIT_CODES"]

# Subcommand modules, in the order of the pipeline.
COMMANDS = ["init", "modes", "equivalent", "design", "simulate", "compare", "tune", "export", "identify", "sweep", "report", "move"]

#: The exit statuses of ``flexarm``.
EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3
EXIT_INFEASIBLE = 4
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130
EXIT_CODES = {
    EXIT_OK: "done",
    EXIT_BAD_INPUT: "bad input: an option, an arm or gains file, an output path (one line naming it)",
    EXIT_DIVERGED: "simulate: the run diverged or ended in a limit cycle (its verdict says which)",
    EXIT_INFEASIBLE: "tune: no candidate is feasible at every point of the robustness set",
    EXIT_INTERNAL: "internal error: a bug in flexarm (one line; --debug shows the traceback)",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C, SIGINT)",
}


class ArgumentParser(argparse.ArgumentParser):
    """argparse with its errors as one line, ``flexarm CMD: error: ...``, and exit status 2."""

    def error(self, message: str):
        prog = self.prog if self.prog.startswith("flexarm") else "flexarm"
        print(f"{prog}: error: {one_line(message)} (see {prog} --help)", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _epilog() -> str:
    lines = ["exit status:"] + [f"  {code:<4} {meaning}" for code, meaning in EXIT_CODES.items()]
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="flexarm",
        description="Long flexible arms that stop shaking: beam modes, equivalent model, "
                    "flat output, ADRC/PID, and the impact experiment on a high-fidelity arm.",
        epilog=_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-v", "--verbose", action="count", default=0, help="log more (repeatable)")
    parser.add_argument("--debug", action="store_true",
                        help="on an internal error, show the Python traceback (exit status 70)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def _parse(parser: argparse.ArgumentParser, argv: list[str] | None) -> argparse.Namespace | int:
    try:
        return parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or an argparse error (2, already printed)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT


def main(argv: list[str] | None = None) -> int:
    """Run ``flexarm`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    args = _parse(parser, argv)
    if isinstance(args, int):
        return args
    debug = args.debug
    logging.basicConfig(level=logging.WARNING - 10 * args.verbose, format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.run(args) or 0)
    except FlexArmError as exc:
        end_progress()
        print(f"flexarm {args.command}: error: {one_line(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        end_progress()
        print("flexarm: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_OK
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001 - the last resort: one line, never a traceback
        end_progress()
        if debug:
            import traceback

            traceback.print_exc()
        what = one_line(f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__)
        print(f"flexarm {args.command}: internal error: {what} (run with --debug for the traceback)",
              file=sys.stderr)
        return EXIT_INTERNAL


def _quiet_stdout() -> None:
    """After a closed pipe (``flexarm ... | head``): send what is left to /dev/null, so exit is silent."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
