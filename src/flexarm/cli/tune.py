"""``flexarm tune [ARM] --controller adrc|pid|lqg|lqi|lqr [--structure flat|model] [--sensors PRESET] [--json] [--out DIR]``.

Searches gains for settling time. ``--structure model`` is the model-based ADRC
(:mod:`flexarm.controllers.model_adrc`: weights ``r``, ``q_rate``, ``sigma_w`` and the extended
state's ``sigma_d``); ``lqg`` is the grey-box LQG from the three tilt angles without an extended
state, ``lqi`` the same with integral action on the flat output F; all are designed on the
equivalent model like the flat-output ADRC (``--design-tip-mass``: of the arm with that tip mass).
``lqr`` is the sensor-aware LQG on the nominal test arm's own model (:class:`~flexarm.controllers.specs.LQRSpec`):
its observer models the arm's ``[sensors]`` (``--sensors dynamic``: the filters, the fusion, the
latency), and it writes the case ``lqr_tuned``.

Designs once on the nominal arm, tests at every operating point of the robustness set
(elevation x tip mass), minimises the worst time to stay below 1 deg after the impact, subject to
a stable loop, an actuator-gain window of at least [0.7, 1.5], the actuator limit and a delay
margin (stable and settling with the tilt sensors delayed by ``--delay-margin`` s more than their own
latency, default 5 ms).  Writes
the winner to ``tuned_gains.toml`` in ``--out`` (default: prints only), as the table of a case of the
controller registry (``--case``, default ``<controller>_tuned``), usable by ``flexarm compare
--gains FILE``, ``flexarm simulate --gains FILE``, ``design`` and ``export``.  ``--check-plant exudyn``
runs the winner on the nominal arm on both plants and reports its below-1-deg time on each
(:func:`flexarm.tuning.plant_check.check_on_plants`; ``"check_plant"`` in the JSON).

A feasible point's run has the verdict ``settled`` (:mod:`flexarm.analysis.verdict`); the table
shows each point's verdict.  When no candidate is feasible at every point the command prints the
best one's table, writes nothing and exits 4.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import sys

from ..controllers.registry import SEARCHES
from ..errors import ConfigError
from ._common import add_arm_argument, add_json_flag, add_out_option, add_sensors_option, check_out_target, emit, path_argument, table

#: Exit status of a search with no candidate feasible at every point.
EXIT_INFEASIBLE = 4

HEADER = (
    "Units: omega [rad/s], dt/tf [s], PID gains on F [N m/rad, N m/(rad s), N m s/rad]; ADRC order = chain\n"
    "order of the reduced model (2 = the paper's), flex_zeta / observer_flex_zeta = damping ratios [-];\n"
    "damper_gain [N m/rad], damper_phase [rad], damper_zeta [-]: the mode-2 damper (controllers.damper);\n"
    "LQG weights r [1/(N m)^2], q_rate [1/(rad/s)^2], sigma_w [N m], q_int [1/(rad s)^2] (controllers.lqg);\n"
    "design_tip_mass [kg]: the design model's tip mass; load_estimate (lqr): designed on the tip mass\n"
    "estimated at rest (holding command or sag); structure = \"model\":\n"
    "the model-based ADRC (controllers.model_adrc), sigma_d [N m/sqrt(s)] its extended state.")


def register(sub) -> None:
    p = sub.add_parser("tune", help="search ADRC/PID/LQG gains for the shortest worst-case settling time")
    add_arm_argument(p)
    add_sensors_option(p)
    p.add_argument("--controller", choices=list(SEARCHES), default="adrc",
                   help="what to tune (default adrc); lqg = LQG from the three angles on the equivalent model; "
                        "lqi = the same with integral action on the flat output F (holds F under any load); "
                        "lqr = the LQG on the test arm's model whose observer models the arm's sensors (with "
                        "--sensors dynamic: the case lqr_tuned; --design-tip-mass designs it on the arm carrying it)")
    p.add_argument("--nominal-weight", type=float, default=1.0, metavar="W",
                   help="minimise max(worst, W x nominal point's time): W = 4/3 for targets of 3 s nominal and "
                        "4 s worst (default 1: the worst case alone)")
    p.add_argument("--design-tip-mass", type=float, default=None, metavar="KG",
                   help="design on the nominal arm with this tip mass [kg] (one controller for every point; "
                        "default: the arm file's); written to the gains table as design_tip_mass")
    p.add_argument("--load-estimate", choices=["holding", "sag"], default=None,
                   help="--controller lqr: schedule the design on the load, made at each point for the tip mass "
                        "the arm shows at rest (holding: its holding command; sag: its readings); written to "
                        "the gains table as load_estimate (not with --design-tip-mass)")
    p.add_argument("--load-error", type=float, default=0.0, metavar="FRACTION",
                   help="with --load-estimate: judge each point also with the estimated load off by -FRACTION and "
                        "+FRACTION of itself, the worst of the three runs (default 0: the estimate as made)")
    p.add_argument("--duration", type=float, default=20.0, metavar="S", help="simulated time per run [s] (default 20)")
    p.add_argument("--elevations", type=float, nargs="+", default=None, metavar="DEG",
                   help="root elevations of the robustness set [deg] (default: the arm file's and 15 deg below and "
                        "above it, within -75..75; 15 30 45 for the built-in arm)")
    p.add_argument("--tip-masses", type=float, nargs="+", default=None, metavar="KG",
                   help="tip masses of the robustness set [kg] (default: around the arm file's in steps of the larger "
                        "of half of it and an eighth of the beam's mass, rounded; 0 0.25 0.5 for the built-in arm)")
    p.add_argument("--orders", type=int, nargs="+", default=[2, 4], choices=[2, 4, 6], metavar="N",
                   help="ADRC chain orders to search: 2 = the paper's structure (3rd-order ESO), 4 = the first "
                        "flexible mode in the model (5th-order ESO), 6 = the whole flat model (default 2 4)")
    p.add_argument("--design-fit", default=None, metavar="METHOD",
                   help="equivalent fit of the ADRC/PID/LQG design model (flexarm equivalent --method; default: "
                        "the default fit); written to the gains table as design_fit")
    p.add_argument("--case", default=None, metavar="NAME",
                   help="the case whose table is written (default <controller>_tuned; e.g. adrc2_tuned with "
                        "--orders 2)")
    p.add_argument("--maxiter", type=int, default=40, help="Nelder-Mead iterations after the grid (default 40)")
    p.add_argument("--starts", type=int, default=1, metavar="N",
                   help="multi-start refinement: Nelder-Mead (--maxiter each) from the N best distinct feasible grid "
                        "points, in parallel over --workers; the best of all wins (default 1: the grid winner only)")
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    p.add_argument("--scheduler", default=None, metavar="local|ADDRESS",
                   help="evaluate the grid on Dask, as flexarm sweep does: local (a local cluster of --workers "
                        "processes) or a running scheduler's address (default: a local process pool)")
    p.add_argument("--gain-window-at", choices=["nominal", "all"], default="nominal",
                   help="check the [0.7, 1.5] actuator-gain window at the nominal point (default) or at all")
    p.add_argument("--delay-margin", type=float, default=0.005, metavar="S",
                   help="tilt-sensor delay [s] a feasible candidate must survive (stable and below 1 deg within the "
                        "run), rounded up to whole sample periods; 0 disables (default 0.005)")
    p.add_argument("--delay-max-settle", type=float, default=None, metavar="S",
                   help="the delayed run must stay below 1 deg after at most S seconds (default: within the run, "
                        "a stability test only)")
    p.add_argument("--delay-margin-at", choices=["nominal", "all"], default="nominal",
                   help="ask the delay margin at the nominal point (default) or at all points")
    p.add_argument("--damper", action="store_true",
                   help="ADRC: search the mode-2 damper (damper_gain, damper_phase, damper_zeta) on top of the "
                        "--gains-in file's [--case] table (order 4/6) on a grid, then refine all jointly")
    p.add_argument("--structure", choices=["flat", "model"], default="flat",
                   help="adrc: flat = the ESO on the fused flat output (chain order --orders; default); model = the "
                        "model-based ADRC, an ESO on the whole equivalent model fed the three angles (weights r, "
                        "q_rate, sigma_w and the extended state's sigma_d)")
    p.add_argument("--gains-in", default=None, metavar="FILE", type=path_argument,
                   help="the gains file --damper takes its base table from and --keep-other-tables copies from "
                        "(default: the packaged file)")
    p.add_argument("--keep-other-tables", action="store_true",
                   help="also copy the --gains-in file's other tables (with their provenance: the arm each was tuned "
                        "for) into the written file (default: only the table tuned here)")
    p.add_argument("--check-plant", choices=["exudyn"], default=None,
                   help="run the winner on the nominal arm on the linear and the Exudyn plant (--duration each) and "
                        "report its below-1-deg time on both (pip install exudyn)")
    p.add_argument("--quiet", action="store_true", help="no progress display")
    add_json_flag(p)
    add_out_option(p)
    p.set_defaults(run=run)


def command_line(argv, controller: str) -> str:
    """The ``flexarm tune ...`` command of ``argv`` without machine paths: ``--out DIR`` dropped, every
    other path reduced to its file name (``--controller CONTROLLER`` alone when ``argv`` is not a
    ``tune`` command line, e.g. a call of :func:`flexarm.cli.main` from Python)."""
    from pathlib import PurePath

    argv = list(argv)
    if "tune" not in argv[1:]:
        return f"flexarm tune --controller {controller}"
    rest = argv[argv.index("tune", 1) + 1:]
    out, skip = [], False
    for i, a in enumerate(rest):
        if skip:
            skip = False
            continue
        if a == "--out":
            skip = i + 1 < len(rest)
            continue
        if a.startswith("--out="):
            continue
        out.append(PurePath(a.replace("\\", "/")).name if ("/" in a or "\\" in a) else a)
    return " ".join(["flexarm tune"] + out)


def gains_label(gains) -> str:
    """A gains file's name without folders."""
    from pathlib import PurePath

    src = str(gains.source)
    return src if src.startswith("<") else PurePath(src.replace("\\", "/")).name


def _options(args):
    """The objective's and the search's options, every argument checked (named as its option)."""
    from ..tuning.objective import ObjectiveOptions
    from ..tuning.search import SearchOptions

    if args.structure != "flat" and args.controller != "adrc":
        raise ConfigError("--structure", args.structure, "--controller adrc (the structure of the ADRC)")
    if args.load_estimate is not None and args.controller != "lqr":
        raise ConfigError("--load-estimate", args.load_estimate, "--controller lqr (the design scheduled on the load)")
    if getattr(args, "sensors", None) == "raw":
        raise ConfigError("--sensors", "raw", "a tilt preset (the search's gain-window check closes the loop on the "
                                              "three tilt angles, a raw design reads nine values: tune with --sensors "
                                              "dynamic and run the result with --sensors raw, docs/sensors.md)")
    if args.load_error and args.load_estimate is None:
        raise ConfigError("--load-error", args.load_error, "0 without --load-estimate (the error of the estimate)")
    try:
        objective = ObjectiveOptions(duration=args.duration, gain_window_at=args.gain_window_at,
                                     design_fit=args.design_fit, delay_margin=args.delay_margin,
                                     delay_margin_at=args.delay_margin_at, nominal_weight=args.nominal_weight,
                                     delay_max_settle=args.delay_max_settle, load_error=args.load_error)
        search = SearchOptions(workers=args.workers, maxiter=args.maxiter, starts=args.starts,
                               orders=tuple(args.orders), structure=args.structure,
                               design_tip_mass=args.design_tip_mass, scheduler=args.scheduler,
                               load_estimate=args.load_estimate)
    except ConfigError as exc:
        raise ConfigError("--" + exc.field.replace("_", "-"), exc.value, exc.expected) from None
    return objective, search


def run(args: argparse.Namespace) -> int:
    from ..controllers.registry import search_case

    objective, search = _options(args)
    case = search_case(args.controller, args.case)
    if args.out:
        check_out_target(args.out)
    if args.check_plant == "exudyn":
        from ..plant.exudyn import require_exudyn

        try:
            require_exudyn()
        except ConfigError as exc:
            raise ConfigError("--check-plant", "exudyn", exc.expected) from None
    from ..controllers.gains_file import gains_text, load_gains
    from ..tuning.points import robustness_set, set_around, set_rule_text
    from ..tuning.grids import damper_grid
    from ..tuning.search import tune
    from ..arm_identity import arm_name, physical_hash
    from ._common import arm_from_args, jsonable, output_dir

    arm = arm_from_args(args)
    default_els, default_masses = set_around(arm)
    elevations = default_els if args.elevations is None else tuple(args.elevations)
    tip_masses = default_masses if args.tip_masses is None else tuple(args.tip_masses)
    try:
        points = robustness_set(elevations, tip_masses)
    except ConfigError as exc:
        raise ConfigError("--" + exc.field.replace("_deg", "").replace("_", "-"), exc.value, exc.expected) from None
    if args.elevations is None and args.tip_masses is None:
        set_line = set_rule_text(arm)
    else:
        set_line = (f"robustness set (given): elevations {' '.join(f'{e:g}' for e in elevations)} deg x tip masses "
                    f"{' '.join(f'{m:g}' for m in tip_masses)} kg")
    print(f"flexarm tune: {set_line}", file=sys.stderr, flush=True)  # before the search, --quiet or not
    gains_in = load_gains(args.gains_in, "--gains-in")
    grid = None
    if args.damper:
        base = gains_in.spec(case) if args.controller == "adrc" else None
        if base is None:
            raise ConfigError("--damper", case, "an ADRC table of that name in the --gains-in file")
        if (base.design_fit or objective.design_fit) != objective.design_fit:
            raise ConfigError("--design-fit", objective.design_fit, f"the base table's design_fit {base.design_fit}")
        grid = damper_grid(base)

    def progress(stage, done, total, best):
        if not args.quiet:
            b = "none feasible" if best >= 1e3 else f"{best:.3f} s"
            print(f"\r{stage:6s} {done:4d}/{total:<4d} best worst-case {b:<14s}", end="", file=sys.stderr, flush=True)

    try:
        res = tune(arm, args.controller, points, grid=grid, progress=progress, objective=objective, search=search)
    except ConfigError as exc:
        if exc.field != "duration":
            raise
        # a run's own check (at least ten samples), raised in the search: name the option
        raise ConfigError("--duration", exc.value, exc.expected) from None
    if not args.quiet:
        print(f"\rsearch done: {res.evaluations} candidates in {res.wall_time_s:.1f} s" + " " * 20, file=sys.stderr)
    best = res.best
    from .simulate import command_unit
    # the equivalent fit a grey-box design was made on (the lqr family is designed on the test arm)
    spec = best.spec.replace(design_fit=objective.design_fit) if hasattr(best.spec, "design_fit") else best.spec
    params = spec.to_table()
    payload = {
        "arm": arm.source, "controller": args.controller, "case": case, "params": params,
        "feasible": best.feasible, "worst_settle_1deg_s": best.worst_settle_1deg_s,
        "grid_best": {"params": res.grid_best.spec.to_table(), "cost": res.grid_best.cost},
        "orders": list(args.orders) if args.controller == "adrc" and args.structure == "flat" else None,
        "structure": args.structure if args.controller == "adrc" else None,
        "starts": args.starts, "evaluations": res.evaluations, "wall_time_s": res.wall_time_s,
        "gain_window_at": args.gain_window_at, "delay_margin_s": args.delay_margin,
        "delay_margin_at": args.delay_margin_at, "nominal_weight": args.nominal_weight,
        "delay_max_settle_s": args.delay_max_settle, "load_error": args.load_error,
        "points": [p.as_dict() for p in best.points],
        "robustness_set": {"elevations_deg": list(elevations), "tip_masses": list(tip_masses), "rule": set_line},
    }
    check = None
    if args.check_plant is not None:
        from ..tuning.plant_check import check_on_plants

        if not args.quiet:
            print(f"checking the winner on the {args.check_plant} plant ...", file=sys.stderr, flush=True)
        check = check_on_plants(arm, spec, args.duration)
        payload["check_plant"] = {"plant": args.check_plant, **check.as_dict()}
    cmd = command_line(sys.argv, args.controller)
    now = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    payload["provenance"] = {"arm": arm_name(arm), "arm_hash": physical_hash(arm), "produced_by": cmd}
    if args.out and best.feasible:  # an infeasible search writes nothing (said below, with the exit status)
        result = {"arm": arm_name(arm), "arm_hash": physical_hash(arm), "produced_by": cmd, "date": now,
                  "worst_settle_1deg_s": best.worst_settle_1deg_s,
                  "feasible": best.feasible, "points": [p.label for p in points],
                  "settle_1deg_s": [p.settle_1deg_s for p in best.points], "delay_margin_s": args.delay_margin,
                  "delay_margin_at": args.delay_margin_at, "nominal_weight": args.nominal_weight,
                  "delay_max_settle_s": math.inf if args.delay_max_settle is None else args.delay_max_settle,
                  "delay_settle_1deg_s": [p.delay_settle_1deg_s for p in best.points]}
        if args.load_estimate is not None:
            result["load_error"] = args.load_error
        header = (f"flexarm tuned gains. [{case}] tuned for the arm {arm_name(arm)} (arm hash {physical_hash(arm)}) by: "
                  f"{cmd}\non {now}, points {', '.join(p.label for p in points)}; designed once on the nominal arm."
                  + ("\nThe other tables are copied from " + gains_label(gains_in) + " with their result records (the arm "
                     "each was tuned for)." if args.keep_other_tables else "") + "\n" + HEADER)
        kept = gains_in if args.keep_other_tables else gains_in.only(())
        with output_dir(args.out) as tmp:
            (tmp / "tuned_gains.toml").write_text(gains_text(kept.with_case(case, spec, result), header),
                                                  encoding="utf-8")
            (tmp / "tune.json").write_text(json.dumps(jsonable(payload), indent=2, allow_nan=False) + "\n")
        print(f"flexarm tune: wrote tuned_gains.toml and tune.json to {args.out}", file=sys.stderr)

    def delay_cell(p):
        if math.isnan(p.delay_settle_1deg_s):
            return "-"
        return p.delay_settle_1deg_s if p.delay_ok else "FAILS"

    rows = [[p.point.label, p.verdict, "yes" if p.gain_window_ok else "NO", p.settle_3deg_s,
             p.settle_1deg_s, delay_cell(p), p.peak_tip_deg, p.peak_command, p.saturated_fraction]
            for p in best.points]
    text = [
        f"arm: {arm.source}   tuned: {args.controller} -> [{case}] (designed once on the nominal arm)",
        set_line,
        "winner: " + ", ".join(f"{k} = {v:.5g}" if isinstance(v, float) else f"{k} = {v}" for k, v in params.items()),
        f"worst case below 1 deg after {best.worst_settle_1deg_s:.3f} s"
        + ("" if best.feasible else "  (NOT feasible at every point)"),
        "",
        f"delay margin: {args.delay_margin * 1e3:g} ms at {args.delay_margin_at} point(s)"
        + ("" if args.delay_margin > 0 else " (disabled)"),
        table(rows, ["point", "verdict", "gain window", "< 3 deg [s]", "< 1 deg [s]",
                     f"< 1 deg, {args.delay_margin * 1e3:g} ms delay [s]", "peak tip [deg]",
                     f"peak u [{command_unit(arm)}]", "at limit [-]"]),
    ]
    if check is not None:
        def cell(m):
            return f"{m.settle_time:.3f} s (last peak {m.last_peak_ratio:.2f} of the band)" \
                if math.isfinite(m.settle_time) else "not settled"
        text += ["", f"the winner on the nominal arm, {args.duration:g} s on each plant: below 1 deg on the linear plant "
                     f"{cell(check.linear)}, on {args.check_plant} {cell(check.exudyn)}; peak tip "
                     f"{check.linear_peak_tip_deg:.2f} / {check.exudyn_peak_tip_deg:.2f} deg"]
    emit(args, payload, "\n".join(text))
    if not best.feasible:
        print("flexarm tune: no candidate is feasible at every point" + (f"; {args.out} not written" if args.out else "")
              + f" (exit {EXIT_INFEASIBLE})", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0
