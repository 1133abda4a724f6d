"""Bounded reading of flexarm's TOML inputs (arm, gains, sweep spec).

Regular files only, at most :data:`MAX_FILE_BYTES`, nested at most :data:`MAX_DEPTH` deep, no
string longer than :data:`MAX_STRING`.
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path
from typing import Any

from ..errors import ConfigError


#: The largest input file (arm, gains, sweep spec) flexarm reads [bytes].
MAX_FILE_BYTES = 1_000_000
#: The deepest nesting of tables and arrays an input file may have (the schemas need 3).
MAX_DEPTH = 4
#: The longest string value an input file may hold [characters].
MAX_STRING = 4096


def parse_toml(text: str, field: str, shown: str = "<file>", what: str = "file") -> dict:
    """Parse ``text`` as one of flexarm's TOML inputs, bounded in size, nesting and string length.

    ``field`` names the input in the errors (``"arm file"``, ``"--gains"``, a path), ``shown`` is
    the value they show (the path).

    Raises
    ------
    ConfigError
        On a TOML syntax error, a file above :data:`MAX_FILE_BYTES`, nesting deeper than
        :data:`MAX_DEPTH` or a string longer than :data:`MAX_STRING` (naming the key).
    """
    if len(text) > MAX_FILE_BYTES:
        raise ConfigError(field, shown, f"a {what} of at most {MAX_FILE_BYTES} bytes")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(field, shown, f"a valid TOML {what} ({exc})") from None
    except RecursionError:
        raise ConfigError(field, shown, f"a {what} nested at most {MAX_DEPTH} deep") from None
    _check_tree(doc, field, "", 0)
    return doc


def _check_tree(node: Any, field: str, where: str, depth: int) -> None:
    if isinstance(node, (dict, list)):
        if depth > MAX_DEPTH:
            raise ConfigError(f"{field}:{where}", "<nested value>", f"TOML nested at most {MAX_DEPTH} deep")
        items = node.items() if isinstance(node, dict) else ((f"[{i}]", v) for i, v in enumerate(node))
        for key, value in items:
            key = str(key)
            if len(key) > MAX_STRING:
                raise ConfigError(f"{field}:{where}", key, f"a key of at most {MAX_STRING} characters")
            sub = f"{where}{key}" if key.startswith("[") else (f"{where}.{key}" if where else key)
            _check_tree(value, field, sub, depth + 1)
    elif isinstance(node, str) and len(node) > MAX_STRING:
        raise ConfigError(f"{field}:{where}", f"<a string of {len(node)} characters>",
                          f"a string of at most {MAX_STRING} characters")


def read_toml(path: str | Path, field: str = "arm file", what: str = "file") -> dict:
    """Read and parse a TOML input file, bounded as :func:`parse_toml` says.

    Only a regular file is read (not a folder, a device such as ``/dev/zero`` or a FIFO), and never
    more than :data:`MAX_FILE_BYTES` of it.  ``field`` names it in the errors, ``what`` says what it
    should be (``"gains file"``).
    """
    p = Path(path)
    try:
        with open(p, "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise ConfigError(field, str(p), f"a {what} that is a regular file (not a device, a pipe or a folder)")
            data = handle.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(field, str(p), f"an existing {what}") from None
    except IsADirectoryError:
        raise ConfigError(field, str(p), f"a {what} (TOML), not a folder") from None
    except OSError as exc:
        raise ConfigError(field, str(p), f"a readable {what} ({exc.strerror or exc.__class__.__name__})") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(field, str(p), f"a {what} of at most {MAX_FILE_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(field, str(p), f"a readable UTF-8 {what}") from None
    return parse_toml(text, field, str(p), what)
