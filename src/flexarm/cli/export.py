"""``flexarm export [ARM] --controller CASE [--format json|c] [--gains FILE] [--out FILE]``.

Writes a designed controller in a form that runs on the machine: its split-form matrices (JSON), or
a self-contained C99 header with ``reset`` and ``step`` (see :mod:`flexarm.controllers.export`).
"""

from __future__ import annotations

import argparse
import json
import sys

from ..controllers.export import export_controller, to_c, to_dict
from ..sim.scenarios import make_controller
from ._common import add_arm_argument, arm_from_args, jsonable, write_text_atomic

# case name -> make_controller kind
CASES = {"adrc_paper": "adrc", "pid_paper": "pid", "pid_tuned": "pid_tuned", "adrc2_tuned": "adrc2_tuned",
         "adrc4_tuned": "adrc4_tuned", "adrc_tuned": "adrc_tuned", "lqg_tuned": "lqg_tuned", "lqi_tuned": "lqi_tuned",
         "lqr": "lqr"}


def register(sub) -> None:
    p = sub.add_parser("export", help="write a designed controller as JSON matrices or a C header")
    add_arm_argument(p)
    p.add_argument("--controller", choices=sorted(CASES), default="adrc_tuned", help="which design (default adrc_tuned)")
    p.add_argument("--format", choices=["json", "c"], default="json", help="JSON matrices (default) or a C99 header")
    p.add_argument("--gains", metavar="FILE", default=None, help="gains file (default: the packaged tuned gains)")
    p.add_argument("--prefix", default="flexarm", help="C identifier prefix (default flexarm)")
    p.add_argument("--out", metavar="FILE", default=None, help="file to write (default: standard output)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    arm = arm_from_args(args)
    controller = make_controller(arm, CASES[args.controller], gains_file=args.gains)
    export = export_controller(controller, args.controller)
    if args.format == "c":
        text = to_c(export, args.prefix)
    else:
        text = json.dumps(jsonable({"arm": arm.source, **to_dict(export)}), indent=2) + "\n"
    if args.out is None:
        sys.stdout.write(text)
        return 0
    path = write_text_atomic("--out", args.out, text)
    print(f"flexarm export: wrote {args.controller} ({export.order} states, dt = {export.dt:g} s) to {path}",
          file=sys.stderr)
    return 0
