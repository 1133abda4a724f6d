"""``flexarm identify LOG [ARM] [--columns t,a1,a2,a3] [--units deg|rad] [--fit P,..] [--write FILE] [--json] [--out DIR]``.

The modes of a tilt-sensor log (a free decay after a bump, or an ambient record), identified by
SSI-cov with automatic pole picking, and the arm file's uncertain parameters fitted to them
(:func:`flexarm.identify.identify`).  ``--write`` writes the calibrated arm file, ``--out`` the
stabilisation diagram and the JSON report.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import ConfigError
from ..identify.parameters import DEFAULT_FIT, PARAMETERS
from ._common import add_json_flag, add_out_option, emit, jsonable, output_dir, path_argument, table, write_text_atomic


def register(sub) -> None:
    p = sub.add_parser("identify", help="modes from a tilt-sensor log, and the arm file calibrated to them")
    p.add_argument("log", metavar="LOG", type=path_argument, help="CSV log: a time column [s] and the three tilt angles (rod 1, A2, tip)")
    p.add_argument("arm", nargs="?", default=None, type=path_argument,
                   help="the starting arm file (TOML); the built-in paper arm without one")
    p.add_argument("--columns", default=None, metavar="T,A1,A2,A3",
                   help="names of the time and the three angle columns (default: flexarm's t,meas1,meas2,meas3)")
    p.add_argument("--units", choices=["deg", "rad"], default=None,
                   help="unit of the angle columns (default: from the header's brackets)")
    p.add_argument("--fit", default=",".join(DEFAULT_FIT), metavar="P,..",
                   help=f"parameters to fit, from {', '.join(PARAMETERS)} (default: {','.join(DEFAULT_FIT)})")
    p.add_argument("--write", default=None, metavar="FILE", type=path_argument, help="write the calibrated arm file")
    add_json_flag(p)
    add_out_option(p)
    p.set_defaults(run=run)


def _text(report: dict, written: str | None) -> str:
    lg = report["log"]
    lines = [f"log: {lg['source']}, {lg['rate_hz']:.6g} Hz, {lg['duration_s']:.4g} s, {lg['kind']} "
             f"(analysed from {lg['analysed_from_s']:.3g} s)"]
    lines += [f"  {n}" for n in lg["notes"]]
    rows = [[k + 1, m["frequency_hz"], m["frequency_hz_std"], m["damping_ratio"], m["damping_ratio_std"],
             " ".join(f"{s:+.4f}" for s in m["shape"]), m["ratio"], m["stable_orders"]]
            for k, m in enumerate(report["modes"])]
    lines += ["", table(rows, ["mode", "f [Hz]", "std", "zeta [-]", "std", "shape (rod 1, A2, tip)", "R = tip/A2",
                               "orders"], floatfmt="{:.5g}")]
    check = report["damping_check"]
    if check is not None:
        lines.append(f"\nmode 1 damping by the Hilbert envelope: {check['damping_ratio']:.5g}")
    for u in report["unused_modes"]:
        lines.append(f"mode {u['identified']} not used: {u['why']}")
    cal = report["calibrated"]
    rows = [[name, cal[name], cal[f"{name}_std"], f"[{cal[name + '_ci95'][0]:.5g}, {cal[name + '_ci95'][1]:.5g}]",
             cal["units"][name]] for name in report["fit"]["parameters"]]
    lines += ["", table(rows, ["parameter", "value", "std", "95 % interval", "unit"], floatfmt="{:.5g}")]
    lines += [f"held: {name} = {value:.5g}" for name, value in cal["held"].items()]
    res = [[q, r["identified"], r["identified_std"], r["initial"], r["model"], r["normalised"]]
           for q, r in report["residuals"].items()]
    lines += ["", table(res, ["quantity", "identified", "std", "starting arm", "calibrated", "residual / std"],
                        floatfmt="{:.5g}")]
    lines += [f"note: {n}" for n in report["notes"]]
    if written:
        lines.append(f"\ncalibrated arm file: {written}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ..identify import arm_file_text, check_fit, identify, read_log

    from ._common import arm_from_args

    columns = None if args.columns is None else tuple(args.columns.split(","))
    fit = check_fit(n.strip() for n in args.fit.split(",") if n.strip())
    if args.write is not None:
        from pathlib import Path

        target = Path(args.write)
        if target.is_dir() or not target.resolve().parent.is_dir():
            raise ConfigError("--write", str(target), "a file path in an existing folder")
    arm = arm_from_args(args)
    log = read_log(args.log, columns, args.units)
    result = identify(log, arm, fit)
    report = result.as_dict()
    if args.write is not None:
        header = (f"flexarm arm file calibrated by flexarm identify from {log.source}",
                  f"starting arm: {arm.source}; fitted: {', '.join(fit)}",
                  *(f"{p.name} = {p.value:.6g} +- {p.std:.2g} (95 % [{p.ci95[0]:.6g}, {p.ci95[1]:.6g}])"
                    for p in result.calibration.fitted),
                  *result.calibration.notes)
        write_text_atomic("--write", args.write, arm_file_text(result.calibration.arm, header))
        report["written"] = args.write
    if args.out:
        from ..identify.plots import stabilisation_plot
        from ._figures import save_png

        with output_dir(args.out) as tmp:
            save_png(stabilisation_plot(result.identification, arm=arm), tmp / "stabilisation.png", dpi=130)
            (tmp / "identify.json").write_text(json.dumps(jsonable(report), indent=2, allow_nan=False) + "\n")
        print(f"flexarm identify: wrote stabilisation.png, identify.json to {args.out}", file=sys.stderr)
    emit(args, report, _text(report, args.write))
    return 0
