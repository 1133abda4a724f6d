"""``flexarm design [ARM] [--controller adrc|pid] [gains] [--dt] [--json] [--out DIR]``.

Flat output of the equivalent model, the paper's ADRC and PID, a tuned PID, and the sampled
loop's poles, margins and actuator-gain window on the (torque-driven) equivalent model.
"""

from __future__ import annotations

import argparse
import math

from ..analysis.frequency import bode_plot, loop_analysis
from ..controllers import PAPER_ADRC, PAPER_PID, design_adrc, design_pid, design_pid_tuned
from ..equivalent import fit_equivalent
from ..errors import ConfigError
from ..flatness import flat_output
from ._common import add_arm_argument, add_json_flag, check_sample_period, add_out_option, arm_from_args, emit, output_dir, table


def register(sub) -> None:
    p = sub.add_parser("design", help="flat output, ADRC and PID gains, closed-loop poles and margins")
    add_arm_argument(p)
    add_json_flag(p)
    add_out_option(p)
    p.add_argument("--controller", choices=["adrc", "pid", "both"], default="both",
                   help="which user-gain controller to analyse beside the paper's (default both)")
    p.add_argument("--omega-o", type=float, default=PAPER_ADRC.omega_o, help="ADRC observer bandwidth [rad/s]")
    p.add_argument("--omega-c", type=float, default=PAPER_ADRC.omega_c, help="ADRC controller bandwidth [rad/s]")
    p.add_argument("--order", type=int, default=2, choices=[2, 4, 6],
                   help="ADRC chain order: 2 = the paper's reduced model (default), 4 / 6 keep more of the flat model")
    p.add_argument("--flex-zeta", type=float, default=None,
                   help="ADRC order 4/6: damp the flexible modes to this ratio in the law (default: all poles at -omega_c)")
    p.add_argument("--observer-flex-zeta", type=float, default=None,
                   help="ADRC order 4/6: likewise in the observer (default: all poles at -omega_o)")
    p.add_argument("--kp", type=float, default=PAPER_PID.kp, help="PID proportional gain on F [N m/rad]")
    p.add_argument("--ki", type=float, default=PAPER_PID.ki, help="PID integral gain [N m/(rad s)]")
    p.add_argument("--kd", type=float, default=PAPER_PID.kd, help="PID derivative gain [N m s/rad]")
    p.add_argument("--tf", type=float, default=PAPER_PID.tf, help="PID derivative filter [s]")
    p.add_argument("--dt", type=float, default=None, help="sample period [s] (default 1/sensors.rate)")
    p.set_defaults(run=run)


def _fmt(x: float, unit: str = "") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.3g}{unit}"


def run(args: argparse.Namespace) -> int:
    arm = arm_from_args(args)
    dt = arm.sensors.dt if args.dt is None else args.dt
    check_sample_period("--dt", dt)
    eq = fit_equivalent(arm)
    model = eq.linear
    flat = flat_output(model)
    ref = eq.static.angles
    lim = arm.actuator.torque_limit
    controllers = {
        "adrc_paper": design_adrc(flat, PAPER_ADRC.omega_o, PAPER_ADRC.omega_c, dt, lim, ref),
        "pid_paper": design_pid(flat, PAPER_PID.kp, PAPER_PID.ki, PAPER_PID.kd, PAPER_PID.tf, dt, lim, theta_ref=ref),
    }
    tuned, tuned_gains = design_pid_tuned(model, flat, dt, lim, ref)
    controllers["pid_tuned"] = tuned
    extra = {"order": args.order, "flex_zeta": args.flex_zeta, "observer_flex_zeta": args.observer_flex_zeta}
    user_adrc = (args.omega_o, args.omega_c) != (PAPER_ADRC.omega_o, PAPER_ADRC.omega_c) or args.order != 2
    user_pid = (args.kp, args.ki, args.kd, args.tf) != (PAPER_PID.kp, PAPER_PID.ki, PAPER_PID.kd, PAPER_PID.tf)
    adrc = design_adrc(flat, args.omega_o, args.omega_c, dt, lim, ref, **extra)
    pid = design_pid(flat, args.kp, args.ki, args.kd, args.tf, dt, lim, theta_ref=ref)
    if user_adrc and args.controller in ("adrc", "both"):
        controllers["adrc"] = adrc
    if user_pid and args.controller in ("pid", "both"):
        controllers["pid"] = pid
    analyses = {name: loop_analysis(model, c) for name, c in controllers.items()}

    if args.out:
        with output_dir(args.out) as tmp:
            for name, an in analyses.items():
                bode_plot(an, tmp / f"bode_{name}.png", title=name)

    payload = {
        "arm": arm.source,
        "flat_output": {"c": flat.c, "a": flat.a, "normalisation": flat.normalisation, "beta": flat.beta,
                        "p": flat.p, "paper_p": 0.3562},
        "adrc": {"omega_o": adrc.omega_o, "omega_c": adrc.omega_c, "b0": adrc.b0,
                 "model_term": adrc.model_term, "dt": dt, "order": adrc.order,
                 "model_terms": adrc.model_terms, "flex_zeta": args.flex_zeta,
                 "observer_flex_zeta": args.observer_flex_zeta},
        "pid": {"kp": pid.kp, "ki": pid.ki, "kd": pid.kd, "tf": pid.tf, "dt": dt, "kaw": pid.kaw},
        "pid_tuned": {"kp": tuned.kp, "ki": tuned.ki, "kd": tuned.kd, "tf": tuned.tf, "kaw": tuned.kaw},
        "u_limit": lim,
        "static_angles_deg": [math.degrees(a) for a in ref],
        "holding_torque": eq.static.holding_torque,
        "closed_loop": {name: an.summary() for name, an in analyses.items()},
    }
    rows = []
    for name, an in analyses.items():
        lo, hi = an.gain_window
        rows.append([name, "yes" if an.stable else "NO", an.max_real_pole, _fmt(an.phase_margin_deg),
                     _fmt(an.gain_margin_db), f"[{_fmt(lo)}, {_fmt(hi)}]"])
    c = ", ".join(f"{x:.4f}" for x in flat.c)
    text = [
        f"arm: {arm.source}   equivalent model, torque-driven, dt = {dt:g} s, u_limit = +-{lim:g} N m",
        f"flat output F = c^T dth, c = [{c}] (sum(c) = 1); p = c3 = {flat.p:.4f} (paper: 0.3562)",
        f"u = a0 F + a2 F'' + a4 F'''' + a6 F^(6): a = [{', '.join(f'{x:.5g}' for x in flat.a)}]",
        f"ADRC (order {adrc.order}): omega_o = {adrc.omega_o:g}, omega_c = {adrc.omega_c:g} rad/s, "
        f"b0 = 1/a{adrc.order} = {adrc.b0:.5g}, a0/a{adrc.order} = {adrc.model_term:.5g} 1/s^{adrc.order}",
        f"PID: kp = {pid.kp:g}, ki = {pid.ki:g}, kd = {pid.kd:g}, tf = {pid.tf:g} s; tuned PID: kp = {tuned.kp:.4g}, "
        f"ki = {tuned.ki:.4g}, kd = {tuned.kd:.4g}, tf = {tuned.tf:.4g} s",
        "",
        table(rows, ["loop", "stable", "slowest pole [1/s]", "PM [deg]", "GM [dB]", "gain window"]),
    ]
    if not analyses["pid_paper"].stable:
        text.append(f"\nThe paper's PID is UNSTABLE on the torque-driven model: kp = {PAPER_PID.kp:g} does not "
                    f"beat the gravity term -a0 = {-flat.a[0]:.4g} N m/rad.")
    emit(args, payload, "\n".join(text))
    return 0
