"""The report's design and experiment sections: each design's gains, margins and Bode plot; the impact
experiment's table and figures; a sweep's summary and figures.

Designs are the experiment's (the workspace's controllers of the registry's cases: the paper's gains,
the gains file's tables), analysed on the equivalent model as ``flexarm design`` does
(:func:`flexarm.analysis.loop_analysis`, drawn by :func:`flexarm.plots.bode_plot`); the impact runs are
``flexarm.run_case`` on the test arm, as ``flexarm compare`` runs them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..arm import ArmSpec
from ..errors import ConfigError
from .document import Figure, Section, Table, Text
from .model_sections import png

__all__ = ["design_sections", "impact_section", "sweep_section", "report_cases"]

_METRICS = (("stable", "stable"), ("peak_tip_deg", "peak tip [deg]"), ("settle_3deg_s", "< 3 deg after [s]"),
            ("settle_1deg_s", "< 1 deg after [s]"), ("peak_command", "peak u [N m]"), ("rms_command", "RMS u [N m]"),
            ("saturated_fraction", "at limit [-]"))


def report_cases(cases=None, gains=None) -> list[str]:
    """The cases of the report: ``cases`` (each checked, with its table in the gains file where it needs
    one) or every case the gains file offers."""
    from ..sweep import case_table, known_cases

    if cases is None:
        offered = []
        for c in known_cases():
            try:
                case_table("--cases", c, gains)
            except ConfigError:
                continue
            offered.append(c)
        return offered
    if not cases:
        raise ConfigError("--cases", "", f"one or more of {', '.join(known_cases())}")
    for c in cases:
        if c not in known_cases():
            raise ConfigError("--cases", c, f"cases of {', '.join(known_cases())}")
        case_table("--cases", c, gains)
    return list(cases)


def design_sections(arm: ArmSpec, fit, cases, gains=None) -> Section:
    """Every controlled case: its parameters, its loop on the equivalent model, its Bode plot."""
    from ..analysis import loop_analysis
    from ..experiments import Workspace
    from ..plots import bode_plot

    ws = Workspace(arm, gains)
    rows, blocks = [], []
    for case in cases:
        if case == "free":
            continue
        controller = ws.controller(case)
        an = loop_analysis(fit.linear, controller)
        lo, hi = an.gain_window
        rows.append((case, type(controller).__name__, controller.dt, an.stable, an.max_real_pole,
                     an.phase_margin_deg, an.gain_margin_db, f"[{lo:.3g}, {hi:.3g}]"))
        params = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                           for k, v in ws.spec(case).to_table().items())
        elsewhere = ws.gains.tuned_elsewhere(ws.arm, (case,)).get(case)
        tuned = "" if elsewhere is None else f" (tuned for {elsewhere.arm or 'another arm'}, not for this arm)"
        blocks.append(Text(f"{case}: {params or 'the controllers module defaults'}{tuned}"))
        blocks.append(Figure(png(bode_plot(an, arm=arm, case=case)),
                             f"{case}: open loop at the plant input on the equivalent model"))
    table = Table(("case", "structure", "dt [s]", "stable", "slowest pole [1/s]", "PM [deg]", "GM [dB]",
                   "actuator-gain window"), tuple(rows),
                  "each design's sampled loop on the equivalent model (unlimited), +- the actuator gain it tolerates")
    return Section("designs", "Designs", (Text(
        f"Designed on the equivalent model of {arm.source}, limited to +-{arm.actuator.torque_limit:g} N m; "
        "the *_paper cases take the paper's gains, the others the gains file's (each says when it was "
        "tuned for another arm)."), table, *blocks))


def impact_section(arm: ArmSpec, cases, duration: float, gains=None) -> Section:
    """The impact experiment: every case's metrics on the test arm, and the tip angles overlaid."""
    from ..analysis.metrics import run_metrics
    from ..experiments import Workspace, run_case
    from ..plots import tip_overlay_plot

    ws = Workspace(arm, gains)
    impact = ws.impact
    results = {case: run_case(ws, case, duration) for case in cases}
    rows = []
    for case, result in results.items():
        m = run_metrics(result).as_dict()
        rows.append((case, result.root, *(m[k] for k, _ in _METRICS)))
    return Section("impact", "The impact experiment", (
        Text(f"On the test arm (linearised Hermite arm, {arm.beam.elements} elements, not the design model): a "
             f"{impact.peak_force:.4g} N half-sine for {impact.duration * 1e3:g} ms at {impact.position:.3g} m "
             f"from O' (impulse {impact.impulse:.4g} N s), {duration:g} s per case. free = motor locked; the "
             "others drive the arm by torque."),
        Table(("case", "root", *(h for _, h in _METRICS)), tuple(rows)),
        Figure(png(tip_overlay_plot(results, arm=arm)),
               "tip-angle deviation after the impact, zoomed to the controlled runs' settling; below: the full runs"),
    ))


def sweep_section(folder: str | Path) -> Section:
    """A sweep's summary (``summary.json`` of ``flexarm sweep``) and its figures."""
    folder = Path(folder)
    path = folder / "summary.json"
    try:
        s = json.loads(path.read_text(encoding="utf-8"))
        cases = s["cases"]
    except (OSError, ValueError, KeyError) as exc:
        raise ConfigError("--sweep", str(folder), f"a flexarm sweep folder with its summary.json ({exc})") from None
    rows = tuple((name, c["n"], c["passed"], c["pass_rate"],
                  f"[{c['pass_rate_ci'][0]:.4f}, {c['pass_rate_ci'][1]:.4f}]" if c["n"] else "-",
                  c["settle_1deg_s"]["median"], c["settle_1deg_s"]["p90"], c["errors"])
                 for name, c in cases.items())
    criteria = ", ".join(f"{k} <= {v:g}" if k != "stable" else "stable" for k, v in s["criteria"].items())
    blocks = [
        Text(f"{s['samples']} samples of {s['source']} (seed {s['seed']}, {s['duration']:g} s per run), each case "
             f"designed once on the nominal arm; a run passes when {criteria}. Pass rates with the "
             f"{s['ci_method']} interval."),
        Table(("case", "n", "passed", "pass rate", "95 % interval", "median < 1 deg [s]", "p90 < 1 deg [s]",
               "errors"), rows),
    ]
    for name, ranking in s.get("sensitivity", {}).items():
        top = tuple((e["dimension"], e["rho_passed"], e["rho_settle"]) for e in ranking)
        if top:
            blocks.append(Table(("dimension", "rho with pass", "rho with settling"), top,
                                f"{name}: what explains the failures ({s['sensitivity_method']})"))
        for w in s.get("worst", {}).get(name, [])[:3]:
            settle = w["settle_1deg_s"]
            what = "never below 1 deg" if settle is None or not math.isfinite(settle) else f"below 1 deg after {settle:.3g} s"
            blocks.append(Text(f"{name}, worst sample {w['sample']} ({'passed' if w['passed'] else 'failed'}, "
                               f"{what}); re-run it with:"))
            blocks.append(Text(w["command"], code=True))
    for name in s.get("figures", []):
        image = folder / name
        if image.is_file():
            blocks.append(Figure(image.read_bytes(), f"sweep: {name}"))
    return Section("sweep", "The sweep", tuple(blocks))
