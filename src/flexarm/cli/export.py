"""``flexarm export [ARM] --controller CASE [--format json|c] [--gains FILE] [--out FILE]``.

Writes a designed controller (any case of the controller registry but ``free``) in a form that runs
on the machine: its split-form matrices (JSON), or a self-contained C99 header with ``reset`` and
``step`` (see :mod:`flexarm.controllers.export`).
"""

from __future__ import annotations

import argparse
import json
import sys

from ..controllers.registry import SHORT_NAMES, case_names
from ..errors import ConfigError
from ._cases import add_gains_option, check_out_file
from ._common import add_arm_argument, path_argument

CHOICES = list(case_names(controlled=True)) + [k for k, v in SHORT_NAMES.items() if v in case_names(controlled=True)]


def register(sub) -> None:
    p = sub.add_parser("export", help="write a designed controller as JSON matrices or a C header")
    add_arm_argument(p)
    p.add_argument("--controller", choices=CHOICES, default="adrc_tuned", metavar="CASE",
                   help="which design: " + ", ".join(CHOICES) + " (default adrc_tuned)")
    p.add_argument("--format", choices=["json", "c"], default="json", help="JSON matrices (default) or a C99 header")
    add_gains_option(p)
    p.add_argument("--prefix", default="flexarm", help="C identifier prefix (default flexarm)")
    p.add_argument("--out", metavar="FILE", default=None, type=path_argument, help="file to write (default: standard output)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..controllers.export import export_controller, to_c, to_dict
    from ..controllers.registry import resolve_case
    from ._cases import tuned_for, warn_tuned_elsewhere, workspace_from_args
    from ._common import jsonable, write_text_atomic

    if not args.prefix.isidentifier():
        raise ConfigError("--prefix", args.prefix, "a C identifier (letters, digits, underscores)")
    if args.out is not None:
        check_out_file("--out", args.out)
    name = resolve_case(args.controller, "--controller").name
    ws = workspace_from_args(args)
    warn_tuned_elsewhere("export", ws, (name,))
    from_file = ws.gains.spec(name) is not None
    tuned = tuned_for(ws, name)
    provenance = (f"arm: {ws.arm.source}",
                  f"gains: table [{name}] of {ws.gains.source}" if from_file else f"gains: {name}, built-in (registry)",
                  *((f"tuned for: {tuned['arm'] or 'an arm not recorded'}"
                     + (" (NOT this arm)" if tuned["this_arm"] is False else ""),) if tuned is not None else ()),
                  f"design: {ws.spec(name)!r}", _margins_line(ws, name))
    export = export_controller(ws.controller(name), name, holding_torque=ws.test_arm("torque").holding_torque,
                               provenance=provenance)
    if args.format == "c":
        text = to_c(export, args.prefix)
    else:
        text = json.dumps(jsonable({"arm": ws.arm.source, **to_dict(export)}), indent=2) + "\n"
    if args.out is None:
        sys.stdout.write(text)
        return 0
    path = write_text_atomic("--out", args.out, text)
    print(f"flexarm export: wrote {name} ({export.order} states, dt = {export.dt:g} s) to {path}", file=sys.stderr)
    return 0


def _margins_line(ws, name: str) -> str:
    """The loop's margins on the torque-driven test arm (linear), one line for the header."""
    import numpy as np

    from ..analysis.frequency import loop_analysis
    from ..errors import FlexArmError

    try:
        an = loop_analysis(ws.test_arm("torque").linear, ws.controller(name))
    except (FlexArmError, ValueError, np.linalg.LinAlgError) as exc:
        return f"margins: not computed ({exc})"
    lo, hi = an.gain_window
    return (f"margins on the test arm (torque-driven, linear): {'stable' if an.stable else 'NOT stable'}, phase margin "
            f"{an.phase_margin_deg:.3g} deg at {an.gain_crossover:.3g} rad/s, gain margin {an.gain_margin_db:.3g} dB "
            f"at {an.phase_crossover:.3g} rad/s, actuator-gain window [{lo:.3g}, {hi:.3g}]")
