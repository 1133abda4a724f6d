"""``flexarm simulate [ARM] --controller CASE [gains] [--duration S] [--json] [--out DIR]``.

One run of the impact experiment on the high-fidelity test arm: ``CASE`` is a case of the
controller registry (``free`` is the free decay with the motor locked; ``none``, ``pid``, ``adrc``
are short for ``free``, ``pid_paper``, ``adrc_paper``); gain options replace fields of the case's
design (for example ``--controller pid --kp 60``).

The run's verdict (:mod:`flexarm.analysis.verdict`: ``settled``, ``not settled within the run``,
``limit cycle``, ``diverged``) is the table's first column and ``metrics.verdict`` in the JSON; the
command exits 3 for a diverged run or a limit cycle (after printing everything).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..controllers.registry import case_names
from ..errors import ConfigError
from ._cases import CASE_CHOICES, add_gain_options, add_run_options, check_run_options, given_gains, with_gains
from ._common import add_arm_argument, add_json_flag, add_out_option, add_sensors_option, check_out_target, emit, table

#: Exit status of a run that diverged or ended in a limit cycle.
EXIT_FAILED_RUN = 3

METRIC_COLUMNS = [("verdict", "verdict"), ("peak_tip_deg", "peak tip [deg]"), ("settle_3deg_s", "< 3 deg after [s]"),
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
    add_sensors_option(p)
    p.add_argument("--vary", action="append", default=[], metavar="NAME=VALUE",
                   help="run on ARM with this dimension of flexarm sweep changed (repeatable), the controller "
                        "still designed on ARM: a sweep's row again")
    add_json_flag(p)
    add_out_option(p)
    p.set_defaults(run=run)


def case_row(name: str, m: dict) -> list:
    return [name] + [m[k] for k, _ in METRIC_COLUMNS]


def verdict_keys(verdict) -> dict:
    """The verdict's keys of a run's metrics in the JSON (beside ``stable``, which keeps its meaning)."""
    return {"verdict": verdict.outcome, "verdict_reason": verdict.reason,
            "tail_saturated_fraction": verdict.tail_saturated_fraction,
            "closed_loop_growth_rate": verdict.growth_rate}


def run(args: argparse.Namespace) -> int:
    check_run_options(args)
    if args.out:
        check_out_target(args.out)
    gains = given_gains(args)
    from ..analysis.metrics import run_metrics, sensor_error_deg
    from ..controllers.registry import resolve_case
    from ..analysis.verdict import run_verdict
    from ..experiments import case_verdict, run_case
    from ..sim import SimOptions
    from ._cases import tuned_for, tuned_label, warn_tuned_elsewhere, workspace_from_args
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
    warn_tuned_elsewhere("simulate", ws, (name,))
    provenance, label = tuned_for(ws, name), tuned_label(ws, name)  # of the arm it is designed on (ARM)
    if args.vary:
        from ..experiments import Workspace
        from ..sweep import varied_run

        result, varied = varied_run(ws.arm, name, args.vary, args.duration, gains=args.gains)
        ws = Workspace(varied, ws.gains)
        m = run_metrics(result)
        verdict = run_verdict(result, None, m)  # designed on another arm: the run's own growth test
    elif args.plant == "exudyn":
        from ..experiments.exudyn import run_case_exudyn

        result = run_case_exudyn(ws, spec, args.duration, dt=args.dt, reference=args.reference, name=name)
        m = run_metrics(result)
        run_spec = spec if args.dt is None else spec.replace(dt=args.dt)
        verdict = case_verdict(ws, ws.controller(run_spec, args.reference), result, metrics=m)
    else:
        result = run_case(ws, spec, args.duration, reference=args.reference, options=SimOptions(dt=args.dt, name=name))
        m = run_metrics(result)
        run_spec = spec if args.dt is None else spec.replace(dt=args.dt)
        verdict = case_verdict(ws, ws.controller(run_spec, args.reference), result, metrics=m)
    metrics = {**m.as_dict(), **verdict_keys(verdict)}
    metrics["sensor_error_deg"] = sensor_error_deg(result)
    payload = {
        "arm": ws.arm.source,
        "controller": name,
        "plant": result.info.get("plant", "linear"),
        "damping": ws.damping.describe() if args.plant == "linear" else result.info["damping"],
        "verdict": verdict.outcome,
        "tuned_for": provenance,
        "gains": gains or None,
        "spec": {"type": type(spec).__name__, **spec.to_table()},
        "root": result.root,
        "dt": result.dt,
        "duration": result.duration,
        "reference": args.reference,
        "impact": result.info["impact"],
        "sensors": result.info["sensors"],
        "holding_torque": result.holding_torque,
        "locked_frequencies_hz": [w / (2 * math.pi) for w in ws.test_arm("locked").frequencies()[:3]],
        "metrics": metrics,
        "wall_time_s": result.info["wall_time_s"],
    }
    if args.out:
        from ..plots import run_plot
        from ._figures import save_png

        with output_dir(args.out) as tmp:
            save_png(run_plot(result, arm=ws.arm, case=name, verdict=verdict), tmp / "run.png")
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
        table([case_row(label, metrics)], ["case"] + [h for _, h in METRIC_COLUMNS]),
    ]
    faults = result.info.get("sensor_faults") or {}
    if faults.get("injected", "none") != "none" or faults.get("faulty_samples"):
        text.append(f"\nsensor faults injected: {faults.get('injected', 'none')}; the controller rejected readings "
                    f"in {faults['faulty_samples']} samples, held the safe command (u = 0) for "
                    f"{faults['safe_time']:.3g} s, recoveries: {faults['recoveries']}")
    text.append(f"\nverdict: {verdict.outcome}: {verdict.reason}")
    emit(args, payload, "\n".join(text))
    if verdict.failed:
        print(f"flexarm simulate: the run ended in a {verdict.outcome}" if verdict.outcome == "limit cycle"
              else "flexarm simulate: the run diverged", f"(exit {EXIT_FAILED_RUN})", file=sys.stderr)
        return EXIT_FAILED_RUN
    return 0
