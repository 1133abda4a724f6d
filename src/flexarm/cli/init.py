"""``flexarm init [PATH] [--example NAME]``: write the built-in arm file (or a packaged example) for the user to copy and edit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..arm import EXAMPLES, example_arm_text, arm_template_text
from ..errors import ConfigError
from ._common import path_argument, write_text_atomic


def register(sub) -> None:
    p = sub.add_parser("init", help="write an arm file to edit (the paper arm's, its drive values left to be derived) to PATH "
                                      "(or standard output)")
    p.add_argument("path", nargs="?", default=None, type=path_argument, help="file to write (refuses to overwrite without --force)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.add_argument("--example", choices=EXAMPLES, default=None,
                   help="a packaged example instead of the paper arm: " + ", ".join(EXAMPLES.values()))
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    text = arm_template_text() if args.example is None else example_arm_text(args.example)
    if args.path is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.path)
    if path.exists() and not args.force:
        raise ConfigError("path", str(path), "a file that does not exist yet (or pass --force)")
    write_text_atomic("path", path, text)
    print(f"wrote {path}", file=sys.stderr)
    return 0
