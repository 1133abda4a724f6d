"""``flexarm init [PATH]``: write the built-in arm file for the user to copy and edit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..arm import default_arm_text
from ..errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser("init", help="write the built-in paper arm file to PATH (or standard output)")
    p.add_argument("path", nargs="?", default=None, help="file to write (refuses to overwrite without --force)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    text = default_arm_text()
    if args.path is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.path)
    if path.exists() and not args.force:
        raise ConfigError("path", str(path), "a file that does not exist yet (or pass --force)")
    if not path.resolve().parent.is_dir():
        raise ConfigError("path", str(path), "a path whose folder exists")
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except OSError as exc:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise ConfigError("path", str(path), f"a file that can be written ({exc.strerror})") from None
    print(f"wrote {path}", file=sys.stderr)
    return 0
