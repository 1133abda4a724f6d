"""Shared pieces of the subcommands: the arm argument, JSON output, atomic output folders."""

from __future__ import annotations

import argparse
import contextlib
import errno
import fnmatch
import json
import math
import os
import re
import shutil
import stat
import sys
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..arm import ArmSpec, load_arm
from ..errors import ConfigError

__all__ = ["write_text_atomic", "report_assumed", "one_line", "path_argument", "MAX_MESSAGE", "progress", "end_progress", "check_out_target", "check_sample_period", "add_arm_argument", "add_json_flag", "add_out_option", "arm_from_args", "jsonable",
           "emit", "output_dir", "table"]


#: The longest error line flexarm prints [characters]; a longer message is cut in the middle.
MAX_MESSAGE = 400


def one_line(message: str, limit: int = MAX_MESSAGE) -> str:
    """``message`` on one line (newlines folded) of at most ``limit`` characters."""
    text = " ".join(str(message).split())
    if len(text) > limit:
        keep = (limit - 5) // 2
        text = f"{text[:keep]} ... {text[-keep:]}"
    return text


def path_argument(value: str) -> str:
    """An argparse ``type`` for a path: not empty, no NUL byte, names the system can hold (255 bytes
    a name, 4096 the path)."""
    if value == "" or "\0" in value:
        raise argparse.ArgumentTypeError(f"{value!r} is not a path (expected a file or folder name)")
    try:
        encoded = [os.fsencode(part) for part in Path(value).parts]
    except UnicodeError:
        raise argparse.ArgumentTypeError("the path is not valid in this system's encoding") from None
    if len(os.fsencode(value)) > 4096 or any(len(part) > 255 for part in encoded):
        raise argparse.ArgumentTypeError(f"{one_line(value, 60)!r} is too long a path (at most 255 bytes a "
                                         "name, 4096 in all)")
    return value


def add_arm_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("arm", nargs="?", default=None, type=path_argument,
                        help="arm description (TOML); the built-in paper arm without one")


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object to standard output")


def add_out_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", default=None, type=path_argument, help="folder to write figures and data to")


#: The sensor presets ``--sensors`` offers (:data:`flexarm.plant.sensors.PRESETS`; named here so
#: that building the parser imports no numerical code).
SENSOR_PRESETS = ("ideal", "static", "dynamic", "raw")


def add_sensors_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sensors", choices=SENSOR_PRESETS, default=None, metavar="PRESET",
                        help="replace the arm file's [sensors] by a preset: ideal (true angles), static "
                             "(accelerometer tilt), dynamic (gyro-fused inclinometer), raw (6-axis IMU: specific "
                             "force and rates; only the lqr cases take it); docs/sensors.md")


def arm_from_args(args: argparse.Namespace) -> ArmSpec:
    """The arm of ``args.arm`` (its ``[sensors]`` replaced by the ``--sensors`` preset, if any); the
    values it assumed are printed (stderr) and kept for ``--json``."""
    arm = load_arm(args.arm)
    report_assumed(args, arm)
    if getattr(args, "sensors", None) is not None:
        from ..plant.sensors import arm_with_sensors

        arm = arm_with_sensors(arm, args.sensors)
    return arm


_UNITS = {"actuator.torque_limit": "N m", "cylinder.stiffness": "N m/rad", "cylinder.damping": "N m s/rad",
          "damping.modal_ratio": ""}


def report_assumed(args: argparse.Namespace, arm: ArmSpec) -> None:
    """Print the values ``arm`` assumed (not in its file) to stderr, once, and keep them in ``args``
    for :func:`emit`, which puts them under ``assumed`` in the JSON."""
    seen = getattr(args, "assumed_values", None)
    if seen is None:
        seen = args.assumed_values = []
    for name, value, how in arm.assumed:
        if any(a["field"] == name for a in seen):
            continue
        seen.append({"field": name, "value": value, "unit": _UNITS.get(name, ""), "source": how})
        unit = f" {_UNITS[name]}" if _UNITS.get(name) else ""
        print(f"flexarm: assumed {name} = {value:.4g}{unit} (not in {arm.source}: {how})", file=sys.stderr)


def write_text_atomic(option: str, path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a unique temporary file beside it, renamed over it.

    A reader sees the old file or the new one, never a part; a file of the user's (``<file>.tmp``
    or any other) is never touched, the temporary name being unique (``.<name>.flexarm-<pid>-*``)
    and left-overs of a killed run (their pid dead) removed at the next write.  A symlink is
    followed: the file it points to is written, the link stays.  A device or a pipe (``/dev/null``)
    is written to, never replaced.  The new file keeps the old one's permissions.  ``option`` names the command-line field in the error when the path cannot be
    written.  Returns the path (as given).
    """
    given = Path(path)
    try:
        real = Path(os.path.realpath(given))
        if str(path) == "" or real.is_dir() or not real.parent.is_dir():
            raise ConfigError(option, str(path), "a file path in an existing folder")
    except OSError as exc:  # a name too long, a loop of symlinks
        raise ConfigError(option, str(path), f"a file path that can be used ({exc.strerror})") from None
    try:
        special = real.exists() and not real.is_file()
    except OSError:
        special = False
    if special:  # /dev/null, /dev/stdout, a pipe: written to, never renamed over
        try:
            with open(real, "w", encoding="utf-8") as handle:
                handle.write(text)
        except OSError as exc:
            raise ConfigError(option, str(path), f"a file that can be written ({exc.strerror})") from None
        return given
    _clean_stale(real.parent, real.name)
    tmp = None
    try:
        fd, name = tempfile.mkstemp(prefix=_staging_prefix(real.name), dir=real.parent)
        tmp = Path(name)
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        try:
            mode = stat.S_IMODE(real.stat().st_mode)
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, real)
    except OSError as exc:
        if tmp is not None:
            with contextlib.suppress(OSError):
                tmp.unlink()
        raise ConfigError(option, str(path), f"a file that can be written ({exc.strerror})") from None
    return given


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Temporary names beside an output: ``.<name>.flexarm-<pid>-<random>`` (folders and files).
_STAGING = re.compile(r"\.(?P<name>.+)\.flexarm-(?P<pid>\d+)-\w+$")


def _staging_prefix(name: str) -> str:
    return f".{name}.flexarm-{os.getpid()}-"


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def _clean_stale(parent: Path, name: str) -> None:
    """Remove the temporary files and folders of ``name`` that killed runs left in ``parent``."""
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for entry in entries:
        m = _STAGING.match(entry.name)
        if m is None or m["name"] != name or _pid_alive(int(m["pid"])):
            continue
        with contextlib.suppress(OSError):
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            else:
                os.unlink(entry.path)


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
    try:
        if target.exists() and not target.is_dir():
            raise ConfigError("--out", str(target), "a folder (a file of that name exists)")
        parent = target.resolve().parent
        if not parent.is_dir():
            raise ConfigError("--out", str(target), f"a folder whose parent {parent} exists")
    except OSError as exc:  # a name too long, a loop of symlinks
        raise ConfigError("--out", str(target), f"a folder path that can be used ({exc.strerror})") from None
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
        if getattr(args, "assumed_values", None) is not None and "assumed" not in payload:
            payload = {**payload, "assumed": args.assumed_values}
        json.dump(jsonable(payload), sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text.rstrip("\n") + "\n")


@contextlib.contextmanager
def output_dir(path: str | Path, owns: tuple[str, ...] = ()) -> Iterator[Path]:
    """Write into a temporary folder beside ``path``; swap it in whole, only on success.

    A reader of ``path`` sees the old folder or the new one, never a mix: the body writes into
    ``.<name>.flexarm-<pid>-<random>`` beside it, the files of ``path`` that this command does not
    write are carried over (hard links, else copies), and the two folders are exchanged by one
    ``renameat2(RENAME_EXCHANGE)`` (Linux); where that call is missing, by two renames, between which
    (microseconds) ``path`` is briefly absent, never mixed.  The old content is then removed.
    Nothing is changed when the body raises; temporary folders of runs killed before they finished
    (their pid dead) are removed at the next run.  ``owns`` are glob patterns of the files this
    command writes (for example ``"case_*.png"``): earlier files that match them but were not written
    this time are not carried over, so a folder never mixes two runs' results.  Other files (the
    user's) are kept.  A symlink ``path`` is followed: the folder it points to is replaced, the link
    stays.
    """
    target = check_out_target(path)
    real = Path(os.path.realpath(target))
    parent = real.parent
    _clean_stale(parent, real.name)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=_staging_prefix(real.name), dir=parent))
        os.chmod(tmp, 0o777 & ~_umask())
    except OSError as exc:
        raise ConfigError("--out", str(target), f"a folder that can be written ({exc.strerror})") from None
    try:
        yield tmp
        try:
            if real.is_dir():
                shutil.copymode(real, tmp)
                _carry_over(real, tmp, owns)
                _swap(tmp, real)
            else:
                os.rename(tmp, real)
        except OSError as exc:
            raise ConfigError("--out", str(target), f"a folder that can be written ({exc.strerror})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)  # the old content after the swap, or the unfinished new one


def _carry_over(old: Path, new: Path, owns: tuple[str, ...]) -> None:
    """Link (or copy) into ``new`` the entries of ``old`` that ``new`` lacks and ``owns`` does not claim."""
    fresh = set(os.listdir(new))
    for entry in os.scandir(old):
        if entry.name in fresh or any(fnmatch.fnmatchcase(entry.name, p) for p in owns):
            continue
        dest = os.path.join(new, entry.name)
        if entry.is_symlink():
            os.symlink(os.readlink(entry.path), dest)
        elif entry.is_dir():
            shutil.copytree(entry.path, dest, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(entry.path, dest)


def _link_or_copy(src: str, dest: str) -> None:
    try:
        os.link(src, dest, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dest, follow_symlinks=False)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _renameat2():
    """libc's ``renameat2`` (glibc >= 2.28), or None."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn


def _swap(new: Path, target: Path) -> None:
    """Exchange the folders ``new`` and ``target`` atomically (afterwards ``new`` holds the old content)."""
    fn = _renameat2()
    if fn is not None:
        import ctypes

        if fn(_AT_FDCWD, os.fsencode(new), _AT_FDCWD, os.fsencode(target), _RENAME_EXCHANGE) == 0:
            return
        err = ctypes.get_errno()
        if err not in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
            raise OSError(err, os.strerror(err), str(target))
    # two renames: the target is absent (not mixed) between them
    aside = Path(tempfile.mkdtemp(prefix=_staging_prefix(target.name), dir=target.parent))
    os.rename(target, aside / "old")
    os.rename(new, target)
    os.rename(aside, new)  # so that the caller removes the old content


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
