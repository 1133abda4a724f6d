"""The design report: one self-contained HTML file a colleague can read or print.

``build_report(arm)`` gathers, through the library's public functions, the arm, its modes and static
sag, the equivalent model with its residuals, the flat output, each design with its gains, margins
and Bode plot, the impact experiment's table and figures and, given a ``flexarm sweep`` folder, the
sweep's summary; :func:`to_html` renders it (figures embedded as base64 PNG, no network).
"""

from __future__ import annotations

from ..arm import ArmSpec
from .document import Figure, Report, Section, Table, Text, to_html
from .experiment_sections import design_sections, impact_section, report_cases, sweep_section
from .model_sections import arm_section, equivalent_section, flat_section, modes_section

__all__ = ["Report", "Section", "Table", "Text", "Figure", "build_report", "to_html", "SECTION_KEYS"]

#: The sections of a report, in order (``sweep`` only with a sweep folder).
SECTION_KEYS = ("arm", "modes", "equivalent", "flat", "designs", "impact", "sweep")


def build_report(arm: ArmSpec, sweep=None, cases=None, duration: float = 30.0, gains=None,
                 progress=None) -> Report:
    """The report of ``arm`` (and of the sweep folder ``sweep``).

    Parameters
    ----------
    arm : ArmSpec
    sweep : str or Path, optional
        A ``flexarm sweep`` output folder.
    cases : sequence of str, optional
        The experiment's cases to design and run (default: every case the gains file offers).
    duration : float
        Simulated time of each impact run [s].
    gains : str or Path, optional
        The gains file of the tuned cases (default: the packaged one).
    progress : callable, optional
        ``progress(section_title)`` before each section is gathered.
    """
    from ..flatness import flat_output

    cases = report_cases(cases, gains)
    sweep_part = sweep_section(sweep) if sweep is not None else None   # a bad folder fails before any work
    say = progress or (lambda title: None)
    sections = []
    say("the arm")
    sections.append(arm_section(arm))
    say("modes and static sag")
    sections.append(modes_section(arm))
    say("the equivalent model")
    equivalent, fit = equivalent_section(arm)
    sections.append(equivalent)
    say("the flat output")
    sections.append(flat_section(flat_output(fit.linear)))
    say("designs")
    sections.append(design_sections(arm, fit, cases, gains))
    say("the impact experiment")
    sections.append(impact_section(arm, cases, duration, gains))
    if sweep_part is not None:
        sections.append(sweep_part)
    return Report(f"flexarm design report: {arm.source}",
                  f"beam {arm.beam.length:g} m, E = {arm.beam.youngs_modulus:.3g} Pa, {arm.elevation_deg:g} deg, "
                  f"tip mass {arm.tip_mass:g} kg; cases {', '.join(cases)}", tuple(sections))
