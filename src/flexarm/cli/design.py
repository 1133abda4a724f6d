"""``flexarm design [ARM] [--controller CASE ...] [gains] [--gains FILE] [--dt] [--json] [--out DIR]``.

The flat output of the equivalent model, and for every case of the controller registry (default:
the paper's and those of the gains file; ``--controller`` picks some) the sampled loop's poles,
margins and actuator-gain window on the torque-driven equivalent model (``--plant test``: on the
test arm), and with ``--out`` its Bode and Nyquist PNGs (``bode_CASE.png``, ``nyquist_CASE.png``).  Gain options add the loops ``adrc`` / ``pid``: the paper's designs with those gains.
``--cross-check`` also runs python-control's margin searches (seconds per loop).
"""

from __future__ import annotations

import argparse
import math

from ..arm_identity import is_paper_arm
from ..controllers.registry import SHORT_NAMES, case_names
from ._cases import add_gain_options, add_gains_option, check_dt, given_gains, with_gains
from ._common import add_arm_argument, add_json_flag, add_out_option, check_out_target, emit, table

CHOICES = list(case_names(controlled=True)) + [k for k, v in SHORT_NAMES.items() if v in case_names(controlled=True)]


def register(sub) -> None:
    p = sub.add_parser("design", help="flat output, and every design's gains, closed-loop poles and margins")
    add_arm_argument(p)
    add_json_flag(p)
    add_out_option(p)
    p.add_argument("--controller", choices=CHOICES, nargs="+", default=None, metavar="CASE",
                   help="the cases to analyse: " + ", ".join(CHOICES) + " (default: every case the gains file "
                        "provides, and the paper's)")
    add_gain_options(p, "gains of the loops adrc / pid (the paper's designs with these gains)")
    add_gains_option(p)
    p.add_argument("--dt", type=float, default=None, help="sample period [s] of every loop (default: each case's, "
                                                          "else 1/sensors.rate)")
    p.add_argument("--plant", choices=["design", "test"], default="design",
                   help="the plant the loops are closed on: design = the torque-driven equivalent model (default), "
                        "test = the torque-driven test arm (the high-fidelity model none of the grey-box designs know)")
    p.add_argument("--cross-check", action="store_true",
                   help="also run python-control's margin searches on every loop (seconds per loop)")
    p.set_defaults(run=run)


def _fmt(x: float, unit: str = "") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.3g}{unit}"


def _user_loops(gains: dict) -> dict:
    """``{"adrc": ADRC gains, "pid": PID gains}`` of the gain options given."""
    from ..controllers.specs import PIDSpec

    pid = {k: v for k, v in gains.items() if k in PIDSpec.params()}
    return {"adrc": {k: v for k, v in gains.items() if k not in pid}, "pid": pid}


def run(args: argparse.Namespace) -> int:
    check_dt(args)
    if args.out:
        check_out_target(args.out)
    gains = given_gains(args)
    from ..analysis.frequency import loop_analysis
    from ..controllers.registry import resolve_case
    from ._cases import refuse_raw_sensors, warn_tuned_elsewhere, workspace_from_args
    from ._common import output_dir

    names = None if args.controller is None else [resolve_case(c, "--controller").name for c in args.controller]
    ws = workspace_from_args(args)
    refuse_raw_sensors(ws.arm, "design")
    names = [n for n in ws.cases() if n != "free"] if names is None else list(dict.fromkeys(names))
    warn_tuned_elsewhere("design", ws, names)
    eq, flat = ws.fit, ws.flat
    model, ref = (eq.linear if args.plant == "design" else ws.test_arm("torque").linear), tuple(eq.static.angles)
    lim = ws.arm.actuator.torque_limit

    def with_dt(spec):
        return spec if args.dt is None else spec.replace(dt=args.dt)

    specs = {name: with_dt(ws.spec(name)) for name in names}
    user = {"adrc": with_dt(with_gains(ws.spec("adrc_paper"), _user_loops(gains)["adrc"], "adrc_paper")),
            "pid": with_dt(with_gains(ws.spec("pid_paper"), _user_loops(gains)["pid"], "pid_paper"))}
    for loop, g in _user_loops(gains).items():
        if g and user[loop] != with_dt(ws.spec(f"{loop}_paper")):
            specs[loop] = user[loop]
    controllers = {name: ws.controller(spec, ref) for name, spec in specs.items()}
    analyses = {name: loop_analysis(model, c, cross_check=args.cross_check) for name, c in controllers.items()}
    adrc, pid = ws.controller(user["adrc"], ref), ws.controller(user["pid"], ref)
    tuned = ws.controller(with_dt(ws.spec("pid_tuned")), ref) if "pid_tuned" in ws.cases() else None

    if args.out:
        from ..analysis.nyquist import nyquist_response
        from ..plots import bode_plot, nyquist_plot
        from ._figures import save_png

        on = "the equivalent model" if args.plant == "design" else "the test arm"
        with output_dir(args.out, owns=("bode_*.png", "nyquist_*.png")) as tmp:
            for name, an in analyses.items():
                save_png(bode_plot(an, arm=ws.arm, case=f"{name} on {on}"), tmp / f"bode_{name}.png")
                save_png(nyquist_plot(nyquist_response(model, controllers[name]), arm=ws.arm, case=f"{name} on {on}"),
                         tmp / f"nyquist_{name}.png")

    payload = {
        "arm": ws.arm.source,
        "gains": ws.gains.source,
        "flat_output": {"c": flat.c, "a": flat.a, "normalisation": flat.normalisation, "beta": flat.beta,
                        "p": flat.p, "paper_p": 0.3562},
        "adrc": {"omega_o": adrc.omega_o, "omega_c": adrc.omega_c, "b0": adrc.b0,
                 "model_term": adrc.model_term, "dt": adrc.dt, "order": adrc.order,
                 "model_terms": adrc.model_terms, "flex_zeta": user["adrc"].flex_zeta,
                 "observer_flex_zeta": user["adrc"].observer_flex_zeta},
        "pid": {"kp": pid.kp, "ki": pid.ki, "kd": pid.kd, "tf": pid.tf, "dt": pid.dt, "kaw": pid.kaw},
        "pid_tuned": None if tuned is None else {"kp": tuned.kp, "ki": tuned.ki, "kd": tuned.kd, "tf": tuned.tf,
                                                 "kaw": tuned.kaw},
        "plant": args.plant,
        "u_limit": lim,
        "static_angles_deg": [math.degrees(a) for a in ref],
        "holding_torque": eq.static.holding_torque,
        "specs": {name: {"type": type(spec).__name__, **spec.to_table()} for name, spec in specs.items()},
        "closed_loop": {name: an.summary() for name, an in analyses.items()},
    }
    rows = []
    for name, an in analyses.items():
        lo, hi = an.gain_window
        rows.append([name, type(specs[name]).__name__.removesuffix("Spec"), controllers[name].dt,
                     "yes" if an.stable else "NO", an.max_real_pole, _fmt(an.phase_margin_deg),
                     _fmt(an.gain_margin_db), f"[{_fmt(lo)}, {_fmt(hi)}]"])
    c = ", ".join(f"{x:.4f}" for x in flat.c)
    text = [
        f"arm: {ws.arm.source}   loops on the {'equivalent model' if args.plant == 'design' else 'test arm'}, "
        f"torque-driven, u_limit = +-{lim:g} N m; gains file {ws.gains.source}",
        f"flat output F = c^T dth, c = [{c}] (sum(c) = 1); p = c3 = {flat.p:.4f}"
        + (" (paper: 0.3562)" if is_paper_arm(ws.arm) else ""),
        f"u = a0 F + a2 F'' + a4 F'''' + a6 F^(6): a = [{', '.join(f'{x:.5g}' for x in flat.a)}]",
        f"ADRC (order {adrc.order}): omega_o = {adrc.omega_o:g}, omega_c = {adrc.omega_c:g} rad/s, "
        f"b0 = 1/a{adrc.order} = {adrc.b0:.5g}, a0/a{adrc.order} = {adrc.model_term:.5g} 1/s^{adrc.order}",
        f"PID: kp = {pid.kp:g}, ki = {pid.ki:g}, kd = {pid.kd:g}, tf = {pid.tf:g} s"
        + ("" if tuned is None else f"; tuned PID: kp = {tuned.kp:.4g}, ki = {tuned.ki:.4g}, kd = {tuned.kd:.4g}, "
                                    f"tf = {tuned.tf:.4g} s"),
        "",
        table(rows, ["loop", "design", "dt [s]", "stable", "slowest pole [1/s]", "PM [deg]", "GM [dB]",
                     "gain window"]),
    ]
    if "pid_paper" in analyses and not analyses["pid_paper"].stable:
        who = "The paper's PID" if is_paper_arm(ws.arm) else "pid_paper"
        text.append(f"\n{who} is UNSTABLE on the torque-driven model: kp = {specs['pid_paper'].kp:g} does not "
                    f"beat the gravity term -a0 = {-flat.a[0]:.4g} N m/rad.")
    if args.cross_check:
        text.append("\npython-control's margin search on the same frequency data (PM [deg], GM [dB]): " + "; ".join(
            f"{name} {an.python_control['phase_margin_deg_grid']:.4g}, {an.python_control['gain_margin_db_grid']:.4g}"
            for name, an in analyses.items()))
    emit(args, payload, "\n".join(text))
    return 0
