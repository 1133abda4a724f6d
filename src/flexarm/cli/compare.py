"""``flexarm compare [ARM] [--out DIR] [--no-bound] [--json]``: the paper's impact experiment, all cases in one table.

Cases: every case of the controller registry the gains file provides (``free`` with the motor
locked, the paper's PID and ADRC gains, the tuned designs, the ``lqr`` reference), each with the
static tip error an unknown load leaves, and the actuator limit's lower bound on the settling time
(``--no-bound`` skips it).  With ``--out``: one figure per case (three tilt angles and the command,
as the paper's Figs. 5, 7, 8), ``tip_overlay.png``, CSV time series and ``metrics.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from ._cases import add_run_options, check_run_options
from ._common import add_arm_argument, add_json_flag, add_out_option, add_sensors_option, check_out_target, emit, table


def _offset_cell(value: float):
    return "-" if math.isnan(value) else round(value, 3) + 0.0


def _provenance_note(ws, cases, given_gains) -> str:
    """What the footnote says of the tuned tables' provenance (the arm each was tuned for)."""
    elsewhere = ws.gains.tuned_elsewhere(ws.arm, cases)
    unknown = [c for c in cases if c in ws.gains.specs and ws.gains.provenance(c).matches(ws.arm) is None]
    note = ""
    if elsewhere:
        note += (f"; {', '.join(elsewhere)} tuned for another arm or other values of it (their rows say which; "
                 "flexarm tune ARM --out DIR tunes for this one)")
    if unknown and not (ws.arm.source == "<built-in paper arm>" or given_gains):
        where = "the packaged cylinder example" if ws.arm.drive.is_cylinder else "the built-in paper arm"
        note += f"; {', '.join(unknown)}: the arm tuned for is not recorded (packaged: tuned on {where})"
    elif unknown:
        note += f"; {', '.join(unknown)}: the arm tuned for is not recorded"
    return note


def _settle_cell(margin, diverged: bool) -> str:
    if diverged:
        return "diverges"
    t = margin.settle_time
    return "never" if math.isinf(t) else f"{t:.2f} ({margin.last_peak_ratio:.3f})"


def cross_table(cross: dict, cases) -> str:
    """Both plants' below-1-deg times (with the last excursion's peak over the band), peaks and the gap."""
    rows = []
    for name in cases:
        g = cross[name]
        rows.append([name, _settle_cell(g.linear, g.linear_diverged), _settle_cell(g.exudyn, g.exudyn_diverged),
                     "-" if math.isnan(g.gap_s) else f"{g.gap_s:+.2f}", round(g.linear_peak_tip_deg, 2) + 0.0,
                     round(g.exudyn_peak_tip_deg, 2) + 0.0,
                     "-" if math.isnan(g.exudyn.after_ratio) else f"{g.exudyn.after_ratio:.3f}"])
    return ("linear vs Exudyn, tip below 1 deg after [s] (last excursion's peak / 1 deg), same damping:\n"
            + table(rows, ["case", "linear", "Exudyn", "gap [s]", "peak tip lin [deg]", "peak tip Exudyn [deg]",
                           "Exudyn largest peak after / 1 deg"]))


DRIVE_COLUMNS = [("peak_speed_mm_s", "peak speed [mm/s]"), ("peak_force_n", "peak force [N]"),
                 ("peak_duty", "peak duty [-]"), ("limit_fraction", "at a limit [-]"),
                 ("stuck_fraction", "screw stuck [-]"), ("thermal_duty", "thermal duty [-]"),
                 ("reversals_per_s", "reversals [1/s]"), ("peak_pressure_pa", "peak pressure [Pa]")]


def _drive_object(ws) -> dict:
    """The top-level ``drive`` of the JSON: the drive's type and limits."""
    d = ws.arm.drive
    chassis = ws.arm.chassis
    out = {"type": d.type, "chassis": "rigid" if chassis.rigid else {
        "stiffness": chassis.stiffness, "damping": chassis.damping, "inertia": chassis.inertia}}
    if not d.is_cylinder:
        out["torque_limit_nm"] = ws.arm.actuator.torque_limit
        return out
    if d.hydraulic:
        out.update({"no_load_speed_mm_s": d.speed * 1e3, "stall_force_n": d.force_limit, "opening_limit": 1.0,
                    "stroke_m": list(d.stroke), "supply_pressure_pa": d.supply_pressure,
                    "tank_pressure_pa": d.tank_pressure, "deadband": d.deadband,
                    "oil_stiffness_n_m": d.oil_stiffness(d.length(ws.arm.elevation, ws.arm.root.length))})
    else:
        out.update({"no_load_speed_mm_s": d.no_load_speed * 1e3, "stall_force_n": d.stall_force, "duty_limit": 1.0,
                    "stroke_m": list(d.stroke), "self_locking": d.self_locking, "efficiency": d.efficiency,
                    "rated_force_n": d.rated, "duty_rating": d.duty_rating})
    out.update({"moment_arm_m": d.moment_arm(ws.arm.elevation, ws.arm.root.length),
                "static_force_n": ws.test_arm("torque").drive.static_force})
    return out


def register(sub) -> None:
    p = sub.add_parser("compare", help="the paper's impact experiment: every case on the test arm, and the bound")
    add_arm_argument(p)
    add_sensors_option(p)
    add_run_options(p)
    p.add_argument("--no-bound", action="store_true",
                   help="skip the actuator limit's lower bound on the settling time (a linear program, a few s)")
    p.add_argument("--quiet", action="store_true", help="no progress display on standard error")
    p.add_argument("--plant", choices=["linear", "exudyn"], default="linear",
                   help="the plant of the table: the linearised test arm (default) or the geometrically exact Exudyn "
                        "arm (pip install exudyn; implies --cross-plant)")
    p.add_argument("--cross-plant", action="store_true",
                   help="run every case on both plants and add their below-1-deg times and margins side by side")
    p.add_argument("--workers", type=int, default=2, metavar="N",
                   help="processes for the Exudyn runs (default 2)")
    add_json_flag(p)
    add_out_option(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_run_options(args)
    if args.workers < 1:
        from ..errors import ConfigError

        raise ConfigError("--workers", args.workers, "a whole number of processes >= 1")
    if args.out:
        check_out_target(args.out)
    if args.plant == "exudyn" or args.cross_plant:
        from ..plant.exudyn import require_exudyn  # Exudyn only when asked

        require_exudyn()
    from ..analysis.metrics import sensor_error_deg
    from ..experiments import CompareOptions, compare
    from ._cases import workspace_from_args
    from ._common import end_progress, jsonable, output_dir, progress
    from ._cases import tuned_for, tuned_label, warn_tuned_elsewhere
    from .simulate import case_row, command_unit, metric_headers, verdict_keys

    ws = workspace_from_args(args)
    started = time.perf_counter()

    def show(stage, i, n):
        if args.quiet:
            return
        if stage == "bound":
            progress(f"[{n}/{n}] runs done ({time.perf_counter() - started:5.1f} s); lower bound ...")
        else:
            progress(f"[{i + 1}/{n}] {stage:<12} ({time.perf_counter() - started:5.1f} s)")

    options = CompareOptions(args.duration, dt=args.dt, reference=args.reference, bound=not args.no_bound,
                             plant=args.plant, cross_plant=args.cross_plant, workers=args.workers)
    res = compare(ws, None, options, progress=show)
    warn_tuned_elsewhere("compare", ws, ws.cases())    # after the runs: a bad option is the only line
    if ws.arm.sensors.kind == "raw":
        left = [n for n in ws.cases(any_sensors=True) if n not in ws.cases()]
        if left:
            print(f"flexarm compare: left out with raw IMU readings (their designs read tilt angles): "
                  f"{', '.join(left)}", file=sys.stderr)
    cases, impact, results = res.cases, ws.impact, res.results
    if not args.quiet:
        end_progress(f"[{len(cases)}/{len(cases)}] done ({time.perf_counter() - started:5.1f} s)")
    metrics = {}
    for name in cases:
        metrics[name] = {**res.metrics[name].as_dict(), **verdict_keys(res.verdicts[name])}
        metrics[name]["diverged_signal"] = results[name].diverged_signal
        metrics[name]["tip_offset_per_load_step_deg"] = res.offsets[name].root_deg
        metrics[name]["tip_offset_tip_load_deg"] = res.offsets[name].tip_deg
        metrics[name]["sensor_error_deg"] = sensor_error_deg(results[name])
    from ..analysis.drive_metrics import drive_metrics

    drive = ws.arm.drive
    drive_rows = {}
    for name in cases:
        dm = drive_metrics(results[name], ws.test_arm(res.workspace.spec(name).ROOT))
        if dm is not None:
            drive_rows[name] = dm.as_dict()
            metrics[name].update(drive_rows[name])
    bound = None if res.bound is None else res.bound.summary()
    payload = {
        "arm": ws.arm.source,
        "gains": ws.gains.source,
        "plant": res.plant,
        "damping": ws.damping.describe(),
        "duration": args.duration,
        "reference": args.reference,
        "impact": {"peak_force": impact.peak_force, "duration": impact.duration, "position": impact.position,
                   "impulse": impact.impulse},
        "bounds": {"settle_1deg_lower_bound": bound},
        "drive": _drive_object(ws),
        "load_step_nm": res.load_step,
        "tip_load_kg": res.tip_load,
        "cases": {name: {**metrics[name], "root": results[name].root, "dt": results[name].dt,
                         "u_limit": results[name].u_limit, "tuned_for": tuned_for(ws, name)} for name in cases},
    }
    if res.cross:
        payload["cross_plant"] = {name: res.cross[name].as_dict() for name in cases}
    if args.out:
        from ..plots import run_plot, tip_overlay_plot
        from ._figures import save_png

        with output_dir(args.out, owns=("case_*.png", "timeseries_*.csv")) as tmp:
            for name, result in results.items():
                save_png(run_plot(result, arm=ws.arm, case=name, metrics=res.metrics[name], verdict=res.verdicts[name]),
                         tmp / f"case_{name}.png")
                result.to_csv(tmp / f"timeseries_{name}.csv", every=args.csv_every)
            save_png(tip_overlay_plot(results, arm=ws.arm, metrics=res.metrics, verdicts=res.verdicts), tmp / "tip_overlay.png")
            (tmp / "metrics.json").write_text(json.dumps(jsonable(payload), indent=2, allow_nan=False) + "\n")
        print(f"flexarm compare: wrote {len(results)} figures, tip_overlay.png, CSV and metrics.json to {args.out}",
              file=sys.stderr)
    limit = ws.arm.actuator.torque_limit
    text = [
        f"arm: {ws.arm.source}   impact: {impact.peak_force:.4g} N half sine, {impact.duration * 1e3:g} ms at "
        f"{impact.position:.3g} m from O'; {args.duration:g} s per case; targets: {args.reference} angles\n"
        f"plant: {res.plant}   damping: {ws.damping.describe()}",
        "",
        table([case_row(tuned_label(ws, name), metrics[name]) + [_offset_cell(metrics[name]["tip_offset_per_load_step_deg"]),
                                                 _offset_cell(metrics[name]["tip_offset_tip_load_deg"])]
               for name in cases],
              ["case"] + metric_headers(command_unit(ws.arm, [results[n].root for n in cases]))
              + [f"tip offset, {res.load_step:g} N m at root [deg]", f"tip offset, {res.tip_load:g} kg at tip [deg]"]),
        ("lower bound: not computed (--no-bound)" if bound is None else
         "lower bound (actuator limit" + (f" and nut speed within {bound['speed_limit'] * 1e3:.3g} mm/s"
                                          if "speed_limit" in bound else "")
         + ", LP on the linear test arm): no controller stays below 1 deg before "
         f"{bound['lower_bound_s']:.3g} s"),
        "",
        (f"drive: {drive.type}, no-load speed {drive.speed * 1e3:.3g} mm/s, stall force {drive.force_limit:.4g} N, "
         + ("opening in [-1, 1]" if drive.hydraulic else
            f"duty in [-1, 1]{' (self-locking)' if drive.self_locking else ''}") + "; free = the drive held still (its "
         "axial stiffness between rod 1 and the chassis); the lower bound is the frictionless drive's."
         if drive.is_cylinder else
         "free = motor locked (cylinder as spring and damper); the others drive the arm by torque at O, "
         f"limited to +-{limit:g} N m about the holding torque."),
        f"tip offset: the static tip-angle error an unknown load leaves: {res.load_step:g} N m at the root (0 = "
        "integral action or an extended state at the input),\n"
        f"or {res.tip_load:g} kg hung at the tip (its weight; the beam bends, so even a loop that holds F = 0 sees "
        "the tip sag a few degrees).",
        f"tuned cases: the gains file {ws.gains.source}" + _provenance_note(ws, cases, args.gains),
    ]
    if drive_rows:
        text[3:3] = ["", table([[n] + [drive_rows[n][k] for k, _ in DRIVE_COLUMNS] for n in drive_rows],
                               ["case"] + [h for _, h in DRIVE_COLUMNS])]
    failed = [n for n in cases if res.verdicts[n].outcome != "settled"]
    if failed:
        text.append("not settled on the test arm:\n" + "\n".join(
            f"  {n}: {res.verdicts[n].outcome}: {res.verdicts[n].reason}" for n in failed))
    injected = {(results[n].info.get("sensor_faults") or {}).get("injected", "none") for n in cases} - {"none"}
    if injected:
        text.append("sensor faults injected: " + "; ".join(sorted(injected)) + "; per case, samples with a rejected "
                    "reading / time at the safe command: " + ", ".join(
                        f"{n} {metrics[n]['sensor_faults']} / {metrics[n]['safe_mode_s']:.3g} s" for n in cases
                        if metrics[n].get("sensor_faults")))
    if res.cross:
        text += ["", cross_table(res.cross, cases)]
    emit(args, payload, "\n".join(text))
    return 0
