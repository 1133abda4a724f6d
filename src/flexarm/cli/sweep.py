"""``flexarm sweep SPEC.toml [--out DIR] [--scheduler local|ADDRESS] [--workers N] [--json]``.

Monte Carlo and fault sweeps of the designs (:mod:`flexarm.sweep`): the spec is checked before
anything runs, the samples run on Dask (a local cluster on the machine's cores by default), rows
stream to Parquet under ``DIR`` (default: the spec's name beside it, ``.sweep``), a killed sweep
started again with the same spec and folder resumes, and the summary (pass rates with their
confidence intervals, the worst samples as ``flexarm simulate`` commands, the sensitivity ranking,
figures) is written to ``DIR/summary.json`` and printed.  A progress bar with the rate and the time
left goes to standard error.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ._common import end_progress, emit, path_argument, progress, table

BAR = 24


def register(sub) -> None:
    p = sub.add_parser("sweep", help="Monte Carlo / fault sweep of the designs on Dask (Parquet rows, summary)")
    p.add_argument("spec", metavar="SPEC.toml", type=path_argument, help="the sweep's spec (arm, cases, [vary], [pass])")
    p.add_argument("--out", metavar="DIR", default=None, type=path_argument,
                   help="the sweep's folder (default: SPEC's name with .sweep beside it); an existing one resumes")
    p.add_argument("--scheduler", default="local", metavar="local|ADDRESS",
                   help="local (default: a local Dask cluster) or a running scheduler's address, tcp://host:port")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes of the local cluster (default: the machine's cores)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(run=run)


def _clock(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:02d}:{s % 60:02d}"


_last_shown = [-math.inf]
#: Seconds between progress lines when standard error is not a terminal (a log file).
LOG_EVERY = 10.0


def show_progress(state) -> None:
    """``[#####.....] done/total samples  rate/s  elapsed  ETA`` on standard error (in a log file: one
    line every :data:`LOG_EVERY` seconds and the last)."""
    if not sys.stderr.isatty() and state.done < state.total and state.elapsed_s - _last_shown[0] < LOG_EVERY:
        return
    _last_shown[0] = state.elapsed_s
    filled = int(BAR * state.done / state.total) if state.total else BAR
    progress(f"sweep [{'#' * filled}{'.' * (BAR - filled)}] {state.done}/{state.total} samples  "
             f"{state.rate:.3g} samples/s  {_clock(state.elapsed_s)} elapsed  ETA {_clock(state.eta_s)}")


def _text(run) -> str:
    s = run.summary
    rows = [[name, c["n"], c["passed"], c["pass_rate"], f"[{c['pass_rate_ci'][0]:.4f}, {c['pass_rate_ci'][1]:.4f}]",
             c["settle_1deg_s"]["median"], c["settle_1deg_s"]["p90"], c["errors"]]
            for name, c in s["cases"].items()]
    lines = [f"sweep {s['fingerprint']} of {s['source']}: {s['samples']} samples, seed {s['seed']}, "
             f"{s['duration']:g} s per run; pass = {s['criteria']}",
             f"ran {run.ran} samples now, {run.resumed} found done, {run.wall_time_s:.1f} s; rows in {run.folder}",
             "",
             table(rows, ["case", "n", "passed", "pass rate", f"CI ({s['ci_method']})", "median <1deg [s]",
                          "p90 <1deg [s]", "errors"], floatfmt="{:.4g}")]
    for name, items in s["sensitivity"].items():
        ranked = [f"{e['dimension']} (rho {_rho(e['rho_passed'])} with pass, {_rho(e['rho_settle'])} with settling)"
                  for e in items[:4] if e["rho_passed"] is not None or e["rho_settle"] is not None]
        lines.append(f"\n{name}: " + (f"what explains it ({s['sensitivity_method']}): {', '.join(ranked)}" if ranked
                                        else "no ranking (pass/fail and settling do not vary, or nothing is varied)"))
        for w in s["worst"][name][:3]:
            settle = "never below 1 deg" if w["settle_1deg_s"] is None else f"below 1 deg after {w['settle_1deg_s']:.3g} s"
            lines.append(f"  worst: sample {w['sample']} {'passed' if w['passed'] else 'FAILED'}, {settle}"
                         + (f" ({w['error']})" if w["error"] else "") + f":\n    {w['command']}")
    if s.get("figures"):
        lines.append(f"\nfigures: {', '.join(s['figures'])}; summary.json")
    return "\n".join(lines)


def _rho(x) -> str:
    return "n/a" if x is None else f"{x:+.2f}"


def run(args: argparse.Namespace) -> int:
    import logging

    import distributed  # noqa: F401 - its import sets its loggers' levels; ours follow -v

    from ..sweep import load_spec, run_sweep

    logging.getLogger("distributed").setLevel(logging.WARNING - 10 * getattr(args, "verbose", 0))

    spec = load_spec(args.spec)
    out = Path(args.out) if args.out else Path(args.spec).with_suffix(".sweep")

    def started(to_run: int, done: int, workers: int) -> None:
        print(f"flexarm sweep: {to_run} samples x {len(spec.cases)} cases to run on {workers} workers"
              + (f" ({done} done before)" if done else ""), file=sys.stderr, flush=True)

    _last_shown[0] = -math.inf
    result = run_sweep(spec, out, args.scheduler, args.workers, progress=show_progress, on_start=started)
    end_progress()
    result = save_figures(spec, result)
    emit(args, result.summary, _text(result))
    return 0


def save_figures(spec, result):
    """Draw the sweep's figures (:func:`flexarm.sweep.figures.sweep_figures`), save each as a PNG in its
    folder and name them in its ``summary.json`` (``"figures"``); the run with that summary."""
    import dataclasses

    from ..sweep.figures import sweep_figures
    from ..sweep.run import SUMMARY
    from ..sweep.store import ResultStore, write_json_atomic
    from ._figures import save_png

    names = []
    for name, fig in sweep_figures(spec, ResultStore(result.folder, spec).read()).items():
        save_png(fig, result.folder / name)
        names.append(name)
    summary = {**result.summary, "figures": names}
    write_json_atomic(result.folder / SUMMARY, summary)
    return dataclasses.replace(result, summary=summary)
