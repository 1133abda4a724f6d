"""``flexarm move [ARM] --from DEG --to DEG --time S|min [--profile NAME] [--controller CASE] [--json] [--out DIR]``.

A luffing move on the test arm (:func:`flexarm.experiments.run_move`): the flat output's
rest-to-rest plan with its feedforward (``flat``), the operator's trapezoid (``trapezoid``, also
``ramp``) or the trapezoid shaped by a ZV, ZVD or EI shaper, tracked by a case of the registry.
``--profile all`` runs every profile for the same move; ``--plant exudyn`` runs on the geometrically
exact arm (planned along the exact statics unless ``--schedule no``).  ``--time min`` plans the shortest flat
move the drive's limits allow.  On an arm with an electric cylinder the cylinder is the actuator
(its duty the command) and the flat profile keeps it at a constant speed between smooth ramps.
The command exits 3 when a profile's run diverged (after printing everything), as ``simulate`` does.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..errors import ConfigError
from ._cases import CASE_CHOICES, MAX_DURATION, add_gains_option
from ._common import add_arm_argument, add_json_flag, add_out_option, check_out_target, emit, table

#: :data:`flexarm.experiments.moves.PROFILES` and its aliases (kept here: no numerical import to parse).
PROFILE_CHOICES = ["flat", "trapezoid", "zv", "zvd", "ei", "ramp", "all"]
PLANTS = ["linear", "exudyn"]
ESTIMATE_WORDS = {"holding": "holding command", "sag": "readings' sag at rest"}

METRIC_COLUMNS = [("residual_peak_deg", "residual peak [deg]"), ("residual_rms_deg", "residual RMS [deg]"),
                  ("within_1deg_s", "< 1 deg from [s]"), ("within_half_deg_s", "< 0.5 deg from [s]"),
                  ("within_tenth_deg_s", "< 0.1 deg from [s]"), ("tracking_error_deg", "tracking [deg]"),
                  ("peak_command", "peak u"), ("peak_speed_deg_s", "peak speed [deg/s]"),
                  ("peak_speed_mm_s", "nut speed [mm/s]"), ("peak_force_n", "force [N]"),
                  ("limits_held", "limits held")]


def register(sub) -> None:
    p = sub.add_parser("move", help="a luffing move: flat-output plan against the trapezoid and input shapers")
    add_arm_argument(p)
    p.add_argument("--from", dest="from_deg", type=float, required=True, metavar="DEG", help="start elevation [deg]")
    p.add_argument("--to", dest="to_deg", type=float, required=True, metavar="DEG", help="target elevation [deg]")
    p.add_argument("--time", required=True, metavar="S",
                   help="move time [s], or 'min': the shortest flat move within the drive's limits")
    p.add_argument("--profile", choices=PROFILE_CHOICES, default="flat",
                   help="flat (default), trapezoid (= ramp), zv, zvd, ei, or all of them")
    p.add_argument("--controller", choices=CASE_CHOICES, default="adrc_tuned", metavar="CASE",
                   help="the case holding the arm (default adrc_tuned; any case that drives the root)")
    p.add_argument("--plant", choices=PLANTS, default="linear",
                   help="linear: the linearised test arm at the start elevation (default); exudyn: the geometrically "
                        "exact arm, which travels the move")
    p.add_argument("--schedule", choices=["auto", "yes", "no"], default="auto",
                   help="plan along the exact statics over the move (auto: on exudyn only)")
    p.add_argument("--tip-mass", type=float, default=0.0, metavar="KG",
                   help="an unknown mass at the plant's tip [kg] (the plan and the design do not know it)")
    p.add_argument("--transition", choices=["auto", "polynomial", "cruise"], default="auto",
                   help="the flat profile's transition: the polynomial of degree 15, or the cylinder at a constant "
                        "speed between smooth ramps (auto: cruise on a cylinder)")
    p.add_argument("--load-estimate", choices=["none", "holding", "sag"], default="none",
                   help="plan for the tip mass the arm at rest shows: its holding command (holding) or its "
                        "readings' sag (sag); default none: the nominal arm")
    p.add_argument("--tail", type=float, default=10.0, metavar="S", help="simulated time after the move [s]")
    add_gains_option(p)
    add_json_flag(p)
    add_out_option(p)
    p.set_defaults(run=run)


def _time(value: str):
    if value == "min":
        return "min"
    try:
        t = float(value)
    except ValueError:
        raise ConfigError("--time", value, "a move time [s] or 'min'") from None
    if not (math.isfinite(t) and 0.0 < t <= MAX_DURATION):
        raise ConfigError("--time", value, f"a move time in (0, {MAX_DURATION:g}] s or 'min'")
    return t


def _cell(v, key=""):
    if v is None:
        return "never" if key.startswith("within") else "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    return v


def run(args: argparse.Namespace) -> int:
    time = _time(args.time)
    for option, v in (("--from", args.from_deg), ("--to", args.to_deg)):
        if not (math.isfinite(v) and -90.0 < v < 90.0):
            raise ConfigError(option, v, "an elevation in (-90, 90) deg")
    if args.to_deg == args.from_deg:
        raise ConfigError("--to", args.to_deg, f"an elevation other than --from {args.from_deg:g} deg")
    if not (math.isfinite(args.tip_mass) and args.tip_mass >= 0.0):
        raise ConfigError("--tip-mass", args.tip_mass, "a mass >= 0 kg")
    if not (math.isfinite(args.tail) and 2.0 <= args.tail <= MAX_DURATION):
        raise ConfigError("--tail", args.tail, f"a time after the move in [2, {MAX_DURATION:g}] s")
    if args.out:
        check_out_target(args.out)
    from ..controllers.registry import resolve_case

    from ..experiments import MoveOptions
    from ..experiments.moves import PROFILES, run_moves, speed_bound_time
    from ._cases import workspace_from_args
    from ._common import jsonable, output_dir

    case = resolve_case(args.controller, "--controller").name
    ws = workspace_from_args(args)
    schedule = None if args.schedule == "auto" else args.schedule == "yes"
    try:
        options = MoveOptions(controller=case, tip_mass=args.tip_mass, tail=args.tail, plant=args.plant,
                              schedule=schedule, transition=args.transition,
                              load_estimate=args.load_estimate)
        profiles = PROFILES if args.profile == "all" else (args.profile,)
        found = run_moves(ws, args.from_deg, args.to_deg, time, options, profiles)
        shortest, moves = found.shortest_s, list(found.moves)
        time = shortest if time == "min" else time
    except ConfigError as exc:
        if exc.field in ("time", "controller", "plant", "transition", "load_estimate"):  # name the option
            raise ConfigError(f"--{exc.field.replace('_', '-')}", exc.value, exc.expected) from None
        raise
    speed_bound = speed_bound_time(ws, args.from_deg, args.to_deg)
    payloads = [dict(m.as_dict(), arm=ws.arm.source, shortest_flat_time_s=shortest, speed_bound_time_s=speed_bound)
                for m in moves]
    payload = payloads[0] if len(payloads) == 1 else {"arm": ws.arm.source, "moves": payloads}
    if args.out:
        from ..plots import moves_plot
        from ._figures import save_png

        with output_dir(args.out, owns=("timeseries_*.csv",)) as tmp:
            save_png(moves_plot(moves, arm=ws.arm), tmp / "move.png")
            for m in moves:
                m.result.to_csv(tmp / f"timeseries_{m.profile}.csv", every=10)
            (tmp / "metrics.json").write_text(json.dumps(jsonable(payload), indent=2, allow_nan=False) + "\n")
        print(f"flexarm move: wrote move.png, timeseries_*.csv, metrics.json to {args.out}", file=sys.stderr)
    rows = [[m.profile] + [_cell(m.metrics.as_dict()[k], k) for k, _ in METRIC_COLUMNS] for m in moves]
    first = moves[0]
    text = [f"arm: {ws.arm.source}   move {args.from_deg:g} -> {args.to_deg:g} deg in {time:g} s on the "
            f"{first.plant} plant{' (planned along the exact statics)' if first.scheduled else ''}, held by {case}"
            + (" driving the cylinder's duty" if first.drive is not None else "")
            + (f", {args.tip_mass:g} kg unknown at the tip" if args.tip_mass else "")
            + (f" (planned for {first.estimated_tip_mass:.3g} kg more, from the {ESTIMATE_WORDS[args.load_estimate]})"
               if first.estimated_tip_mass is not None else ""),
            f"shortest flat move within the drive's limits: {shortest:.4g} s"
            + ("" if speed_bound is None else f" (any move at the cylinder's no-load speed: {speed_bound:.4g} s)"),
            "", table(rows, ["profile"] + [h for _, h in METRIC_COLUMNS])]
    for m in moves:
        if m.shaper is not None:
            text.append(f"{m.profile} shaper: {m.shaper.omega / (2 * math.pi):.3g} Hz, damping {m.shaper.zeta:.3g}, "
                        f"{m.shaper.duration:.3g} s long")
    for m in moves:
        if m.ramp_s is not None:
            text.append(f"flat: the cylinder at a constant speed between ramps of {m.ramp_s:.3g} s")
        if m.metrics.limits_exceeded:
            text.append(f"{m.profile}: limits reached: {', '.join(m.metrics.limits_exceeded)}")
    emit(args, payload, "\n".join(text))
    diverged = [m.profile for m in moves if m.result.diverged]
    if diverged:
        from .simulate import EXIT_FAILED_RUN

        print(f"flexarm move: the run diverged ({', '.join(diverged)}) (exit {EXIT_FAILED_RUN})", file=sys.stderr)
        return EXIT_FAILED_RUN
    return 0
