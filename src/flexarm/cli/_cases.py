"""What the experiment subcommands share: the case and its gain options, the gains file, the run options.

The cases and their parameters are the controller registry's (:mod:`flexarm.controllers.registry`):
``--controller`` chooses a case, and a gain option (``--kp``, ``--omega-o``, ...) replaces that field
of the case's spec, checked by the spec's own rule.  Nothing here imports the numerical stack at
import time.
"""

from __future__ import annotations

import argparse
import math
import sys

from ..arm_identity import arm_name
from ..controllers.registry import SHORT_NAMES, case_names
from ..controllers.specs import ControllerSpec, FlatADRCSpec, PIDSpec
from ..errors import ConfigError
from ._common import path_argument

__all__ = ["CASE_CHOICES", "GAIN_OPTIONS", "MAX_DURATION", "add_gain_options", "add_gains_option", "add_run_options",
           "check_dt", "check_out_file", "check_run_options", "given_gains", "with_gains", "workspace_from_args"]

#: ``--controller`` choices: every case, and the short names.
CASE_CHOICES = list(case_names()) + list(SHORT_NAMES)

#: The gain options: ``{spec field: Param}``; their type, unit and range are the specs'.
GAIN_OPTIONS = {name: FlatADRCSpec.params()[name] for name in
                ("omega_o", "omega_c", "order", "flex_zeta", "observer_flex_zeta")}
GAIN_OPTIONS.update({name: PIDSpec.params()[name] for name in ("kp", "ki", "kd", "tf")})


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_gain_options(p: argparse.ArgumentParser, title: str) -> None:
    """``--omega-o``, ``--omega-c``, ``--order``, ``--flex-zeta``, ``--observer-flex-zeta`` (an ADRC on the
    flat output) and ``--kp``, ``--ki``, ``--kd``, ``--tf`` (a PID)."""
    g = p.add_argument_group(title)
    for name, param in GAIN_OPTIONS.items():
        unit = f" [{param.unit}]" if param.unit else ""
        g.add_argument(_option(name), type=param.kind, default=None, metavar="N" if param.kind is int else "X",
                       help=f"{param.doc}{unit}")


def given_gains(args: argparse.Namespace) -> dict:
    """The gain options given on the command line, ``{spec field: value}``."""
    return {name: getattr(args, name) for name in GAIN_OPTIONS if getattr(args, name, None) is not None}


def with_gains(spec, gains: dict, case: str, option: str = "--controller"):
    """``spec`` with the given gain options replaced, each checked by the spec's rule (named as its option)."""
    if not gains:
        return spec
    missing = [k for k in gains if not hasattr(spec, k)]
    if missing:
        kind = "PID" if missing[0] in PIDSpec.params() else "flat-output ADRC"
        raise ConfigError(option, case, f"a case whose design is a {kind} (for {_option(missing[0])}; e.g. "
                                        f"{'pid_paper' if kind == 'PID' else 'adrc_paper'})")
    try:
        return spec.replace(**gains)
    except ConfigError as exc:
        field = _option(exc.field) if exc.field in gains else exc.field
        raise ConfigError(field, exc.value, exc.expected) from None


def add_gains_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gains", default=None, metavar="FILE", type=path_argument,
                   help="gains file of the tuned cases (flexarm tune --out); default: the packaged one")


def add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--duration", type=float, default=100.0, metavar="S", help="simulated time [s] (default 100)")
    p.add_argument("--dt", type=float, default=None, metavar="S",
                   help="controller sample period [s] (default: the case's, else 1 / the arm's sensor rate)")
    p.add_argument("--reference", choices=["static", "uniform"], default="static",
                   help="controller target: the tilt readings at rest (default) or the paper's single elevation")
    p.add_argument("--peak-force", type=float, default=None, metavar="N",
                   help="impact peak force [N] (default: sized for the arm file's tip swing, motor locked)")
    add_gains_option(p)
    p.add_argument("--csv-every", type=int, default=10, metavar="K",
                   help="write every K-th sample to the CSV time series (default 10)")


#: The longest run the options accept [s] (the loop also caps the number of samples).
MAX_DURATION = 1.0e5


def check_dt(args) -> None:
    """``--dt``, by the specs' own rule for ``dt`` (the limit a gains table's ``dt`` has)."""
    if args.dt is not None:
        ControllerSpec.params()["dt"].check("--dt", args.dt)


def check_run_options(args) -> None:
    """The run options, checked before any work."""
    if not (math.isfinite(args.duration) and 0 < args.duration <= MAX_DURATION):
        raise ConfigError("--duration", args.duration, f"a duration in (0, {MAX_DURATION:g}] s")
    check_dt(args)
    if args.peak_force is not None and not (math.isfinite(args.peak_force) and args.peak_force > 0):
        raise ConfigError("--peak-force", args.peak_force, "a finite force > 0 N")
    if args.csv_every < 1:
        raise ConfigError("--csv-every", args.csv_every, "a whole number >= 1")


def check_out_file(option: str, path) -> None:
    """A file to write (``export``, ``init``), checked before any work: not a folder, in an existing folder."""
    from pathlib import Path

    p = Path(path)
    try:
        usable = str(path) != "" and not p.is_dir() and p.resolve().parent.is_dir()
    except OSError:  # a name too long, a loop of symlinks
        usable = False
    if not usable:
        raise ConfigError(option, str(path), "a file path in an existing folder")


def refuse_raw_sensors(arm, command: str) -> None:
    """One line for ``command`` on an arm whose sensors read raw IMU values: its loop analysis is on
    the three tilt angles."""
    if arm.sensors.kind == "raw":
        raise ConfigError("sensors.kind", "raw", f"tilt sensors for flexarm {command} (its loop analysis reads the "
                                                 "three tilt angles; simulate and compare take raw readings: "
                                                 "docs/sensors.md)")


def workspace_from_args(args: argparse.Namespace):
    """The arm's :class:`~flexarm.experiments.Workspace` with the ``--gains`` file (and ``--peak-force``)."""
    from ..controllers.gains_file import load_gains
    from ..experiments import Workspace
    from ._common import arm_from_args

    arm = arm_from_args(args)
    # without --gains the workspace takes the packaged file (the drive's for a cylinder arm)
    gains = None if args.gains is None else load_gains(args.gains, "--gains")
    return Workspace(arm, gains, getattr(args, "peak_force", None))


def tuned_for(ws, case: str) -> dict | None:
    """The provenance of ``case``'s gains-file table and whether it is this arm's (``this_arm``: True,
    False, or None when not recorded); None when the case does not come from the gains file."""
    if case not in ws.gains.specs:
        return None
    p = ws.gains.provenance(case)
    return {**p.as_dict(), "this_arm": p.matches(ws.arm)}


def tuned_label(ws, case: str) -> str:
    """``case``, with "(tuned for <arm>)" when its table was tuned for another arm."""
    t = tuned_for(ws, case)
    if t is None or t["this_arm"] is not False:
        return case
    return f"{case} (tuned for {t['arm']}" + (", other values)" if t["arm"] == arm_name(ws.arm) else ")")


def warn_tuned_elsewhere(command: str, ws, cases) -> None:
    """One stderr line per arm the used gains-file tables were tuned for, when that is not ``ws``'s arm."""
    by_arm: dict = {}
    for case, p in ws.gains.tuned_elsewhere(ws.arm, cases).items():
        by_arm.setdefault(p.arm or "another arm", []).append(case)
    this = arm_name(ws.arm)
    for other, names in by_arm.items():
        what = (f"for {other} with other values (its physical content differs: a changed value, sensors or drive)"
                if other == this else f"for {other}, not for this arm ({this})")
        print(f"flexarm {command}: warning: {', '.join(names)} of the gains file {_gains_name(ws.gains)} "
              f"{'was' if len(names) == 1 else 'were'} tuned {what}; "
              "flexarm tune ARM --out DIR tunes for it", file=sys.stderr)


def _gains_name(gains) -> str:
    from pathlib import PurePath

    src = str(gains.source)
    return src if src.startswith("<") else PurePath(src).name
