"""Shared pieces of the subcommands: the arm argument, JSON output, atomic output folders."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..arm import ArmSpec, load_arm
from ..errors import ConfigError

__all__ = ["write_text_atomic", "progress", "end_progress", "check_out_target", "check_sample_period", "add_arm_argument", "add_json_flag", "add_out_option", "arm_from_args", "jsonable",
           "emit", "output_dir", "table"]


def add_arm_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("arm", nargs="?", default=None,
                        help="arm description (TOML); the built-in paper arm without one")


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object to standard output")


def add_out_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", default=None, help="folder to write figures and data to")


#: The sensor presets ``--sensors`` offers (:data:`flexarm.plant.sensors.PRESETS`; named here so
#: that building the parser imports no numerical code).
SENSOR_PRESETS = ("ideal", "static", "dynamic")


def add_sensors_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sensors", choices=SENSOR_PRESETS, default=None, metavar="PRESET",
                        help="replace the arm file's [sensors] by a preset: ideal (true angles), static "
                             "(accelerometer tilt), dynamic (gyro-fused inclinometer); docs/sensors.md")


def arm_from_args(args: argparse.Namespace) -> ArmSpec:
    arm = load_arm(args.arm)
    if getattr(args, "sensors", None) is not None:
        from ..plant.sensors import arm_with_sensors

        arm = arm_with_sensors(arm, args.sensors)
    return arm


def write_text_atomic(option: str, path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file, so that no half-written file is left.

    ``option`` names the command-line field in the error when the path cannot be written.
    """
    path = Path(path)
    if path.is_dir() or not path.resolve().parent.is_dir():
        raise ConfigError(option, str(path), "a file path in an existing folder")
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        raise ConfigError(option, str(path), f"a file that can be written ({exc.strerror})") from None
    return path


_progress_open = False


def progress(message: str) -> None:
    """Show ``message`` on the progress line of standard error (overwriting the last one)."""
    global _progress_open
    if sys.stderr.isatty():
        print(f"\r{message}\033[K", end="", file=sys.stderr, flush=True)
        _progress_open = True
    else:  # a log file: one line per message
        print(message, file=sys.stderr, flush=True)


def end_progress(message: str | None = None) -> None:
    """Finish the progress line (with a last ``message``), so that what follows starts a line."""
    global _progress_open
    if message is not None:
        progress(message)
    if _progress_open:
        print(file=sys.stderr, flush=True)
    _progress_open = False


def check_out_target(path: str | Path) -> Path:
    """The ``--out`` folder, checked before any work is done: not a file, and its parent exists."""
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise ConfigError("--out", str(target), "a folder (a file of that name exists)")
    parent = target.resolve().parent
    if not parent.is_dir():
        raise ConfigError("--out", str(target), f"a folder whose parent {parent} exists")
    return target


def check_sample_period(option: str, dt: float) -> float:
    """A controller sample period [s] the loop, the designs and the memory can take: 10 us .. 0.1 s."""
    if not (math.isfinite(dt) and 1e-5 <= dt <= 0.1):
        raise ConfigError(option, dt, "a sample period in [1e-05, 0.1] s (10 Hz .. 100 kHz)")
    return dt


def jsonable(value: Any) -> Any:
    """Plain JSON types from numpy values; non-finite floats become ``None`` (null)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, complex):
        return [value.real, value.imag]
    return value


def emit(args: argparse.Namespace, payload: dict, text: str) -> None:
    """Print ``payload`` as JSON with ``--json``, else the readable ``text``."""
    if getattr(args, "json", False):
        json.dump(jsonable(payload), sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text.rstrip("\n") + "\n")


@contextlib.contextmanager
def output_dir(path: str | Path, owns: tuple[str, ...] = ()) -> Iterator[Path]:
    """Write into a temporary folder beside ``path``; move the files in only on success.

    Nothing half-written is left behind when the body raises.  ``owns`` are glob patterns of the
    files this command writes (for example ``"case_*.png"``): on success, earlier files in ``path``
    that match them but were not written this time are removed, so that a folder never mixes two
    runs' results.  Other files in ``path`` are left alone.
    """
    target = check_out_target(path)
    parent = target.resolve().parent
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    except OSError as exc:
        raise ConfigError("--out", str(target), f"a folder that can be written ({exc.strerror})") from None
    try:
        yield tmp
        try:
            target.mkdir(exist_ok=True)
            fresh = {item.name for item in tmp.iterdir()}
            for pattern in owns:
                for stale in target.glob(pattern):
                    if stale.is_file() and stale.name not in fresh:
                        stale.unlink()
            for item in tmp.iterdir():
                dest = target / item.name
                if dest.is_dir():
                    shutil.rmtree(dest)
                item.replace(dest)
        except OSError as exc:
            raise ConfigError("--out", str(target), f"a folder that can be written ({exc.strerror})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def table(rows: list[list[Any]], header: list[str], floatfmt: str = "{:.4g}") -> str:
    """A plain-text table with right-aligned columns."""
    def cell(v: Any) -> str:
        if isinstance(v, (float, np.floating)):
            return "inf" if math.isinf(v) else floatfmt.format(v)
        return str(v)

    cells = [[cell(v) for v in row] for row in rows]
    widths = [max(len(h), *(len(r[i]) for r in cells)) if cells else len(h) for i, h in enumerate(header)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(header, widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    return "\n".join(lines)
