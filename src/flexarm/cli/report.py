"""``flexarm report [ARM] [--sweep DIR] [--cases A,B] [--duration S] [--gains FILE] --out report.html``.

One self-contained HTML file (figures embedded, no network) a colleague can read or print: the arm,
its modes and static sag, the equivalent model with its residuals, the flat output, each design with
its gains, margins and Bode plot, the impact experiment's table and figures, and a sweep's summary.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..errors import ConfigError
from ._common import add_arm_argument, arm_from_args, end_progress, path_argument, progress, write_text_atomic


def register(sub) -> None:
    p = sub.add_parser("report", help="one self-contained HTML design report (arm, model, designs, experiment, sweep)")
    add_arm_argument(p)
    p.add_argument("--sweep", metavar="DIR", default=None, type=path_argument, help="a flexarm sweep folder to summarise in the report")
    p.add_argument("--cases", default=None, metavar="A,B,...",
                   help="the experiment's cases to design and run (default: every case the gains file offers)")
    p.add_argument("--duration", type=float, default=30.0, metavar="S", help="simulated time per impact run [s]")
    p.add_argument("--gains", default=None, metavar="FILE", type=path_argument, help="gains file of the tuned cases (default: packaged)")
    p.add_argument("--out", metavar="FILE", required=True, type=path_argument, help="the HTML file to write")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if not (math.isfinite(args.duration) and 1.0 <= args.duration <= 3600.0):
        raise ConfigError("--duration", args.duration, "a duration in [1, 3600] s")
    out = Path(args.out)
    if not out.name.endswith((".html", ".htm")) or out.is_dir() or not out.resolve().parent.is_dir():
        raise ConfigError("--out", args.out, "an .html file in an existing folder")
    cases = None if args.cases is None else [c.strip() for c in args.cases.split(",") if c.strip()]
    from ..report import build_report, to_html

    arm = arm_from_args(args)
    from ._cases import refuse_raw_sensors

    refuse_raw_sensors(arm, "report")
    report = build_report(arm, args.sweep, cases, args.duration, args.gains,
                          progress=lambda title: progress(f"flexarm report: {title} ..."))
    end_progress()
    path = write_text_atomic("--out", args.out, to_html(report))
    print(f"flexarm report: wrote {path} ({path.stat().st_size / 1e6:.2f} MB, {len(report.sections)} sections)",
          file=sys.stderr)
    return 0
