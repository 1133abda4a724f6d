"""The report's model sections: the arm, its modes and static sag, the equivalent model, the flat output.

Gathered through the library's public functions (``flexarm.beam``, ``flexarm.equivalent``,
``flexarm.flatness``), the same the ``modes``, ``equivalent`` and ``design`` commands print from.
"""

from __future__ import annotations

import io
import math

from ..arm import ArmSpec
from .document import Figure, Section, Table, Text

__all__ = ["arm_section", "modes_section", "equivalent_section", "flat_section", "png"]


def png(fig) -> bytes:
    """A matplotlib figure (of :mod:`flexarm.plots`) as PNG bytes, for embedding; no file is written."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    fig.clf()
    return buf.getvalue()


def arm_section(arm: ArmSpec) -> Section:
    """The arm file's values, SI (angles in degrees)."""
    b, s = arm.beam, arm.beam.section
    shape = (f"rect_tube {s.width * 1e3:g} x {s.height * 1e3:g} x {s.wall * 1e3:g} mm" if s.shape == "rect_tube"
             else "custom")
    rows = [
        ("source", arm.source, ""),
        ("elevation of the root segment", arm.elevation_deg, "deg"),
        ("root segment O-O': length, mass", f"{arm.root.length:g} m, {arm.root.mass:g} kg", ""),
        ("beam: length", b.length, "m"),
        ("beam: Young's modulus", b.youngs_modulus, "Pa"),
        ("beam: density", b.density, "kg/m^3"),
        ("beam: section", shape, ""),
        ("beam: EI, rhoA, mass", f"{b.EI:.4g} N m^2, {b.rhoA:.4g} kg/m, {b.mass:.4g} kg", ""),
        ("beam: Hermite elements of the test arm", b.elements, ""),
        ("tip mass", arm.tip_mass, "kg"),
        ("modal damping ratio", arm.modal_damping, "-"),
        ("locked drive: stiffness, damping", f"{arm.cylinder.stiffness:g} N m/rad, {arm.cylinder.damping:g} N m s/rad", ""),
        ("actuator: torque limit, lag", f"+-{arm.actuator.torque_limit:g} N m, {arm.actuator.lag:g} s", ""),
        ("sensors: rate, noise, resolution, delay",
         f"{arm.sensors.rate:g} Hz, {math.degrees(arm.sensors.noise):g} deg, "
         f"{math.degrees(arm.sensors.quantisation):g} deg, {arm.sensors.delay:g} s", ""),
        ("impact: place, duration, size",
         f"{arm.impact.position_fraction:g} of the beam, {arm.impact.duration * 1e3:g} ms, "
         + (f"{arm.impact.peak_force:g} N" if arm.impact.peak_force is not None
            else f"sized for {math.degrees(arm.impact.tip_swing):g} deg tip swing (motor locked)"), ""),
    ]
    return Section("arm", "The arm", (Table(("quantity", "value", "unit"), tuple(rows)),))


def modes_section(arm: ArmSpec, count: int = 4) -> Section:
    """The clamped beam's modes, the sensor places, the static sag (linear and elastica)."""
    from ..beam import beam_modes, sensor_placement, static_sag

    modes = beam_modes(arm, count)
    place = sensor_placement(modes)
    rows = tuple((n + 1, modes.omega[n], modes.freq_hz[n], place.R[n]) for n in range(modes.count))
    sags = {theory: static_sag(arm, theory) for theory in ("linear", "elastica")}
    sag_rows = tuple((theory, math.degrees(float(s.angle_at(place.A2))), math.degrees(s.tip_angle), s.tip_deflection,
                      s.root_moment) for theory, s in sags.items())
    from ..plots import mode_shapes_plot
    from ..plots.common import new_figure

    fig = new_figure(10.0, 3.8)
    ax1, ax2 = fig.subplots(1, 2)
    mode_shapes_plot(modes, place, ax1, arm=arm)
    for theory, s in sags.items():
        ax2.plot(s.x, s.y, label=theory)
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.set_title(f"static sag at {arm.elevation_deg:g} deg", fontsize=9)
    ax2.set_xlabel("x from O' [m]")
    ax2.set_ylabel("y [m]")
    ax2.legend(fontsize=8)
    ax2.grid(True, alpha=0.3)
    return Section("modes", "Modes and static sag", (
        Text(f"Modes of the beam clamped at O' ({modes.solver}); hinge of the equivalent model A1 = {place.A1:.4f} m "
             f"(mode-2 slope zero), tilt sensor 2 at A2 = {place.A2:.4f} m (mode-2 curvature zero) from O'; "
             "R = phi'(L) / phi'(A2)."),
        Table(("mode", "omega [rad/s]", "f [Hz]", "R [-]"), rows),
        Table(("theory", "sensor 2 [deg]", "tip [deg]", "tip deflection [m]", "root moment [N m]"), sag_rows,
              f"static sag at {arm.elevation_deg:g} deg"),
        Figure(png(fig), "left: the first mode shapes with the hinge A1 and the sensors at A2 and the tip; right: the sagged beam"),
    ))


def equivalent_section(arm: ArmSpec):
    """``(section, fit)``: the three-rod model, its residuals, its frequencies beside the beam's."""
    from ..equivalent import CONDITIONS, fit_equivalent

    fit = fit_equivalent(arm)
    m, t = fit.model, fit.targets
    params = (("length [m]", *m.lengths), ("mass [kg]", *m.masses), ("centroid [m]", *m.centroids),
              ("inertia [kg m^2]", *m.inertias), ("spring stiffness [N m/rad]", *m.stiffness, None),
              ("spring damping [N m s/rad]", *m.damping, None))
    residuals = tuple((name, "imposed" if name in fit.conditions_used else "left", fit.residuals[name])
                      for name in CONDITIONS)
    freqs = tuple((n + 1, fit.clamped.omega[n], t.omega[n], fit.clamped.omega[n] / t.omega[n] - 1.0) for n in range(2))
    poles = sorted((p for p in fit.linear.poles() if p.imag >= 0), key=lambda p: (abs(p.imag), p.real))
    section = Section("equivalent", "The equivalent model", (
        Text(f"Three rods and two torsion springs fitted by method {fit.method!r} (static targets: the "
             f"{t.sag_theory} sag); residuals are equivalent minus beam, dimensionless."),
        Table(("parameter", "rod / spring 1", "2", "3"), params),
        Table(("condition", "", "residual [-]"), residuals, "equivalence conditions"),
        Table(("clamped mode", "equivalent [rad/s]", "beam [rad/s]", "relative error"), freqs),
        Text(f"Static angles {', '.join(f'{a:.3f}' for a in fit.static.angles_deg)} deg, holding torque "
             f"{fit.static.holding_torque:.4g} N m; linear model poles [1/s]: "
             + ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" if p.imag else f"{p.real:.4g}" for p in poles)),
    ))
    return section, fit


def flat_section(flat) -> Section:
    """The flat output ``F = c^T dtheta`` and the input map ``tau = sum a_k F^(k)``."""
    a = flat.a
    return Section("flat", "The flat output", (
        Text("F = c^T dtheta (normalised so that sum(c) = 1: a weighted mean angle), "
             "tau = a0 F + a2 F'' + a4 F'''' + a6 F^(6); the ADRC's b0 = 1/a2."),
        Table(("", "1", "2", "3"), (("c", *flat.c),)),
        Table(("a0", "a2", "a4", "a6", "b0 = 1/a2"), ((*a, 1.0 / a[1]),)),
    ))
