"""``flexarm init [PATH]``: write the built-in arm file for the user to edit.

The values the paper assumed for its own arm (actuator limit, locked cylinder, modal damping) are
commented out in the copy: an edited file gets them derived from its arm, and every command says so.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..arm import arm_template_text
from ..errors import ConfigError
from ._common import path_argument, write_text_atomic


def register(sub) -> None:
    p = sub.add_parser("init", help="write an arm file to edit (the paper arm's, its assumed drive values left to derive) to PATH (or standard output)")
    p.add_argument("path", nargs="?", default=None, type=path_argument, help="file to write (refuses to overwrite without --force)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    text = arm_template_text()
    if args.path is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.path)
    if path.exists() and not args.force:
        raise ConfigError("path", str(path), "a file that does not exist yet (or pass --force)")
    write_text_atomic("path", path, text)
    print(f"wrote {path}", file=sys.stderr)
    return 0
