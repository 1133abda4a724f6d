"""``flexarm modes [ARM] [--json] [-n N] [--method analytic|fem] [--out DIR]``: modes, sag, sensor placement.

With ``--out``: ``modes.png``, the mode shapes and slopes with the hinge A1 and the sensor places.
"""

from __future__ import annotations

import argparse
import math

from ..arm_identity import is_paper_arm
from ..errors import ConfigError
from ._common import add_arm_argument, add_json_flag, add_out_option, arm_from_args, check_out_target, emit, table


def register(sub) -> None:
    p = sub.add_parser("modes", help="beam modes, static sag and where the tilt sensors go")
    add_arm_argument(p)
    add_json_flag(p)
    p.add_argument("-n", "--modes", type=int, default=3, metavar="N", help="number of modes (2..8, default 3)")
    p.add_argument("--method", choices=["analytic", "fem"], default="analytic",
                   help="analytic uniform cantilever (default) or Hermite finite elements")
    add_out_option(p)
    p.set_defaults(run=run)


def _static(arm, sag, placement) -> dict:
    return {
        "elevation_sensor2_deg": math.degrees(float(sag.angle_at(placement.A2))),
        "elevation_tip_deg": math.degrees(sag.tip_angle),
        "tip_deflection": sag.tip_deflection,
        "root_moment": sag.root_moment,
    }


def run(args: argparse.Namespace) -> int:
    if not 2 <= args.modes <= 8:
        raise ConfigError("--modes", args.modes, "a number of modes in [2, 8]")
    if args.out:
        check_out_target(args.out)
    from ..beam import beam_modes, sensor_placement, static_sag

    arm = arm_from_args(args)
    modes = beam_modes(arm, args.modes, args.method)
    place = sensor_placement(modes)
    lin = _static(arm, static_sag(arm, "linear"), place)
    exact = _static(arm, static_sag(arm, "elastica"), place)
    payload = {
        "arm": arm.source,
        "method": modes.solver,
        "omega": modes.omega,
        "freq_hz": modes.freq_hz,
        "A1": place.A1,
        "A2": place.A2,
        "R": list(place.R[:2]),
        "R_all": list(place.R),
        "elevation_deg": round(arm.elevation_deg, 9),
        "static": lin,
        "static_exact": exact,
    }
    rows = [[n + 1, modes.omega[n], modes.freq_hz[n], place.R[n]] for n in range(modes.count)]
    paper = is_paper_arm(arm)  # the paper's numbers beside ours only for its arm
    text = [
        f"arm: {arm.source}   ({modes.solver} modes, beam {arm.beam.length:g} m, EI = {arm.beam.EI:.4g} N m^2, "
        f"rhoA = {arm.beam.rhoA:.4g} kg/m, tip mass {arm.tip_mass:g} kg)",
        "",
        table(rows, ["mode", "omega [rad/s]", "f [Hz]", "R = phi'(L)/phi'(A2)"], floatfmt="{:.5g}"),
        "",
        f"hinge A1 (mode-2 slope = 0)       {place.A1:.4f} m from O'" + ("   (paper: 1.98 m)" if paper else ""),
        f"sensor 2 A2 (mode-2 curvature = 0) {place.A2:.4f} m from O'" + ("   (paper: 0.91 m)" if paper else ""),
        f"R1 = {place.R[0]:.3f}, R2 = {place.R[1]:.3f}" + ("   (paper: 1.47, -2.05; its R1 does not follow from "
                                                           "its beam, see README)" if paper else ""),
        "",
        f"static sag at {arm.elevation_deg:g} deg:",
        table([["linear", lin["elevation_sensor2_deg"], lin["elevation_tip_deg"], lin["tip_deflection"], lin["root_moment"]],
               ["elastica", exact["elevation_sensor2_deg"], exact["elevation_tip_deg"], exact["tip_deflection"],
                exact["root_moment"]]],
              ["theory", "sensor 2 [deg]", "tip [deg]", "tip deflection [m]", "root moment [N m]"]),
    ]
    if args.out:
        import sys

        from ..plots import mode_shapes_plot
        from ._common import output_dir
        from ._figures import save_png

        with output_dir(args.out) as tmp:
            save_png(mode_shapes_plot(modes, place, arm=arm, count=args.modes), tmp / "modes.png")
        print(f"flexarm modes: wrote modes.png to {args.out}", file=sys.stderr)
    emit(args, payload, "\n".join(text))
    return 0
