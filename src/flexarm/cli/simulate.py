"""``flexarm simulate [ARM] --controller CASE [gains] [--duration S] [--json] [--out DIR]``.

One run of the impact experiment on the high-fidelity test arm: ``CASE`` is a case of the
controller registry (``free`` is the free decay with the motor locked; ``none``, ``pid``, ``adrc``
are short for ``free``, ``pid_paper``, ``adrc_paper``); gain options replace fields of the case's
design (for example ``--controller pid --kp 60``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..controllers.registry import case_names
from ..errors import ConfigError
from ._cases import CASE_CHOICES, add_gain_options, add_run_options, check_run_options, given_gains, with_gains
from ._common import add_arm_argument, add_json_flag, add_out_option, check_out_target, emit, table

METRIC_COLUMNS = [("stable", "stable"), ("peak_tip_deg", "peak tip [deg]"), ("settle_3deg_s", "< 3 deg after [s]"),
                  ("settle_1deg_s", "< 1 deg after [s]"), ("peak_command", "peak u [N m]"),
                  ("rms_command", "RMS u [N m]"), ("saturated_fraction", "at limit [-]"),
                  ("root_excursion_deg", "root excursion [deg]")]


def register(sub) -> None:
    p = sub.add_parser("simulate", help="one impact run on the high-fidelity arm (any case of the registry)")
    add_arm_argument(p)
    p.add_argument("--controller", choices=CASE_CHOICES, default="adrc", metavar="CASE",
                   help="a case: " + ", ".join(case_names()) + "; none / pid / adrc = free / pid_paper / "
                        "adrc_paper (default adrc)")
    add_gain_options(p, "gains (replace the case's; default: the case's own)")
    add_run_options(p)
    p.add_argument("--plant", choices=["linear", "exudyn"], default="linear",
                   help="the plant: the linearised test arm (default) or the geometrically exact Exudyn arm "
                        "(pip install exudyn; the arm file's [damping] model on both)")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=VALUE",
                   help="run on ARM with this dimension of flexarm sweep changed (repeatable), the controller "
                        "still designed on ARM: a sweep's row again")
    add_json_flag(p)
    add_out_option(p)
    p.set_defaults(run=run)


def case_row(name: str, m: dict) -> list:
    return [name] + [("yes" if m[k] else "NO") if k == "stable" else m[k] for k, _ in METRIC_COLUMNS]


def run(args: argparse.Namespace) -> int:
    check_run_options(args)
    if args.out:
        check_out_target(args.out)
    gains = given_gains(args)
    from ..analysis.metrics import run_metrics
    from ..controllers.registry import resolve_case
    from ..experiments import run_case
    from ._cases import workspace_from_args
    from ._common import jsonable, output_dir

    name = resolve_case(args.controller, "--controller").name
    if args.plant == "exudyn":
        from ..plant.exudyn import require_exudyn  # Exudyn only when asked

        if args.vary:
            raise ConfigError("--vary", args.vary[0], "no value with --plant exudyn (the sweep's runs are linear)")
        require_exudyn()
    if args.vary:  # designed on ARM, run on ARM with the sweep's dimensions changed (flexarm.sweep.rerun)
        fixed = {"--dt": args.dt, "--peak-force": args.peak_force, "gain options": gains or None,
                 "--reference": None if args.reference == "static" else args.reference}
        for option, value in fixed.items():
            if value is not None:
                raise ConfigError(option, value, "no value with --vary (the sweep's runs take the case as it is)")
    ws = workspace_from_args(args)
    spec = with_gains(ws.spec(name), gains, args.controller)
    if args.vary:
        from ..experiments import Workspace
        from ..sweep import varied_run

        result, varied = varied_run(ws.arm, name, args.vary, args.duration, gains=args.gains)
        ws = Workspace(varied, ws.gains)
    elif args.plant == "exudyn":
        from ..experiments.exudyn import run_case_exudyn

        result = run_case_exudyn(ws, spec, args.duration, dt=args.dt, reference=args.reference, name=name)
    else:
        result = run_case(ws, spec, args.duration, dt=args.dt, reference=args.reference, name=name)
    metrics = run_metrics(result).as_dict()
    payload = {
        "arm": ws.arm.source,
        "controller": name,
        "plant": result.info.get("plant", "linear"),
        "damping": ws.damping.describe() if args.plant == "linear" else result.info["damping"],
        "gains": gains or None,
        "spec": {"type": type(spec).__name__, **spec.to_table()},
        "root": result.root,
        "dt": result.dt,
        "duration": result.duration,
        "reference": args.reference,
        "impact": result.info["impact"],
        "holding_torque": result.holding_torque,
        "locked_frequencies_hz": [w / (2 * math.pi) for w in ws.test_arm("locked").frequencies()[:3]],
        "metrics": metrics,
        "wall_time_s": result.info["wall_time_s"],
    }
    if args.out:
        from ..analysis.plots import plot_run

        with output_dir(args.out) as tmp:
            plot_run(result, tmp / "run.png", title=f"{name} ({result.root} root)")
            result.to_csv(tmp / "timeseries.csv", every=args.csv_every)
            (tmp / "metrics.json").write_text(json.dumps(jsonable(payload), indent=2, allow_nan=False) + "\n")
        print(f"flexarm simulate: wrote run.png, timeseries.csv, metrics.json to {args.out}", file=sys.stderr)
    imp = result.info["impact"]
    text = [
        f"arm: {ws.arm.source}   controller: {name} ({result.root} root) on the {payload['plant']} plant, "
        f"damping {payload['damping']}, dt = {result.dt:g} s, "
        f"{result.duration:g} s simulated in {result.info['wall_time_s']:.3g} s",
        f"impact: {imp['peak_force']:.4g} N half sine, {imp['duration'] * 1e3:g} ms at {imp['position']:.3g} m "
        f"from O' (impulse {imp['impulse']:.4g} N s)",
        "",
        table([case_row(name, metrics)], ["case"] + [h for _, h in METRIC_COLUMNS]),
    ]
    if result.diverged:
        text.append(f"\ndiverged at t = {result.diverged_time:.3f} s ({result.diverged_signal} beyond 45 deg)")
    emit(args, payload, "\n".join(text))
    return 0
