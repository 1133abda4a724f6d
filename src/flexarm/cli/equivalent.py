"""``flexarm equivalent [ARM] [--method NAME] [--json]``: the three-rod / two-spring model (Table 1)."""

from __future__ import annotations

import argparse
import math

from ..arm_identity import is_paper_arm
from ..errors import ConfigError
from ._common import add_arm_argument, add_json_flag, arm_from_args, emit, table

#: The equivalence methods as ``--help`` lists them (a test holds this to flexarm.equivalent.METHODS).
METHOD_HELP = "static-w1 (default), paper, lsq, static-modal, static-hinged"

MEANING = {
    "S2": "static elevation of rod 2 = beam at sensor 2 (A2)",
    "S3": "static elevation of rod 3 = beam at the tip",
    "M": "static moment at O' = beam root moment",
    "w1": "clamped frequency 1 = beam's",
    "w2": "clamped frequency 2 = beam's",
    "R1": "mode-1 ratio dth3/dth2 = beam's phi'(L)/phi'(A2)",
    "R2": "mode-2 ratio dth3/dth2 = beam's",
    "wh1": "hinged (torque-driven, no gravity) frequency 1 = beam's on a free hinge",
    "wh2": "hinged frequency 2 = beam's on a free hinge",
}


def register(sub) -> None:
    p = sub.add_parser("equivalent", help="the equivalent three-rod / two-spring model (the paper's Table 1)")
    add_arm_argument(p)
    add_json_flag(p)
    p.add_argument("--method", default=None, metavar="METHOD", help=f"equivalence conditions: {METHOD_HELP}")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import difflib

    from ..equivalent import CONDITIONS, DEFAULT_METHOD, HINGED_CONDITIONS, METHODS, fit_equivalent

    method = DEFAULT_METHOD if args.method is None else args.method
    if method not in METHODS:
        close = difflib.get_close_matches(method, METHODS, n=1)
        raise ConfigError("--method", method, f"one of {', '.join(METHODS)}" + (f" (did you mean {close[0]}?)"
                                                                               if close else ""))
    arm = arm_from_args(args)
    fit = fit_equivalent(arm, method=method)
    model, t, lin = fit.model, fit.targets, fit.linear
    payload = {
        "arm": arm.source,
        "method": fit.method,
        "conditions_used": list(fit.conditions_used),
        "rods": {"length": list(model.lengths), "mass": list(model.masses),
                 "centroid": list(model.centroids), "inertia": list(model.inertias)},
        "springs": {"stiffness": list(model.stiffness), "damping": list(model.damping)},
        "residuals": {name: fit.residuals[name] for name in CONDITIONS},
        "static_angles_deg": list(fit.static.angles_deg),
        "beam_static_angles_deg": [arm.elevation_deg, math.degrees(t.angle_sensor2), math.degrees(t.angle_tip)],
        "holding_torque": fit.static.holding_torque,
        "root_moment": {"equivalent": fit.static.spring_moments[0], "beam": t.root_moment},
        "frequencies": {"equivalent": list(fit.clamped.omega), "beam": list(t.omega),
                        "equivalent_loaded": list(fit.clamped_loaded.omega)},
        "ratios": {"equivalent": list(fit.clamped.ratios), "beam": list(t.ratios)},
        "hinged": {"equivalent": list(fit.hinged.omega), "beam": list(t.hinged_omega),
                   "equivalent_loaded": list(fit.hinged.omega_loaded),
                   "ratios": {"equivalent": list(fit.hinged.ratios), "beam": list(t.hinged_ratios)},
                   "residuals": dict(fit.hinged.residuals)},
        "sag_method": t.sag_theory,
        "linear": {"M": lin.M, "C": lin.C, "K": lin.K, "B": lin.B, "C_out": lin.C_out,
                   "coordinates": list(lin.coordinates), "input": lin.input,
                   "poles": [[p.real, p.imag] for p in lin.poles()]},
    }
    params = [
        ["l1, l2, l3 [m]", *model.lengths],
        ["m1, m2, m3 [kg]", *model.masses],
        ["d1, d2, d3 [m]", *model.centroids],
        ["Ic1, Ic2, Ic3 [kg m^2]", *model.inertias],
        ["k1, k2 [N m/rad]", *model.stiffness, ""],
        ["c1, c2 [N m s/rad]", *model.damping, ""],
    ]
    how = "imposed" if fit.method in ("static-w1", "static-modal", "static-hinged") else "fitted"   # exact vs lsq
    residuals = {**fit.residuals, **fit.hinged.residuals}
    res_rows = [[name, (how if name in fit.conditions_used else "left"), residuals[name], MEANING[name]]
                for name in CONDITIONS + HINGED_CONDITIONS]
    freq_rows = [[n + 1, fit.clamped.omega[n], t.omega[n], fit.clamped.omega[n] / t.omega[n] - 1,
                  fit.clamped.ratios[n], t.ratios[n], fit.clamped_loaded.omega[n]] for n in range(2)]
    h = fit.hinged
    hinged_rows = [[n + 1, h.omega[n], t.hinged_omega[n], h.omega[n] / t.hinged_omega[n] - 1,
                    h.ratios[n], t.hinged_ratios[n], h.omega_loaded[n]] for n in range(2)]
    ang = fit.static.angles_deg
    text = [
        f"arm: {arm.source}   equivalent model by method {fit.method!r} "
        f"(static targets: {t.sag_theory} sag at {arm.elevation_deg:g} deg)",
        "",
        "Table 1: the equivalent three-rod / two-spring model",
        table(params, ["parameter", "1", "2", "3"], floatfmt="{:.5g}"),
        "",
        table(res_rows, ["condition", "", "residual [-]", "meaning"], floatfmt="{:+.3e}"),
        "",
        "clamped two-rod part (rod 1 held; unloaded, like the beam's modes) vs the beam:",
        table(freq_rows, ["mode", "omega eq [rad/s]", "omega beam [rad/s]", "rel. error",
                          "R eq", "R beam", "omega eq loaded [rad/s]"], floatfmt="{:.4g}"),
        "  (R = tip angle / sensor-2 angle" + ("; the paper prints R1 = 1.47, its beam gives "
                                               f"{t.ratios[0]:.2f}: a slip in the paper)" if is_paper_arm(arm) else ")"),
        "",
        "hinged (torque-driven: rod 1 free on O, no spring at O; unloaded) vs the beam on a free hinge:",
        table(hinged_rows, ["mode", "omega eq [rad/s]", "omega beam [rad/s]", "rel. error",
                            "R eq", "R beam", "omega eq with gravity [rad/s]"], floatfmt="{:.4g}"),
        "  (with gravity: the flexible poles of the linear model below, damping aside)",
        "",
        f"static angles th1, th2, th3: {ang[0]:.3f}, {ang[1]:.3f}, {ang[2]:.3f} deg   "
        f"(beam: {arm.elevation_deg:.3f}, {math.degrees(t.angle_sensor2):.3f} at A2, "
        f"{math.degrees(t.angle_tip):.3f} at the tip)",
        f"holding torque at O: {fit.static.holding_torque:.4g} N m;   moment at O': "
        f"{fit.static.spring_moments[0]:.4g} N m (beam {t.root_moment:.4g} N m)",
        "linear model poles [1/s]: " + ", ".join(
            f"{p.real:.4g}{p.imag:+.4g}j" if abs(p.imag) > 0 else f"{p.real:.4g}"
            for p in sorted(lin.poles(), key=lambda p: (abs(p.imag), p.real)) if p.imag >= 0),
    ]
    emit(args, payload, "\n".join(text))
    return 0
