"""From a log to a calibrated arm: modal identification, then model updating, in one call.

:func:`identify` is the library function behind ``flexarm identify``: the starting arm sets what
the identification expects (its first locked frequency sets the Hankel's length) and is the model
the identified modes update (:func:`flexarm.identify.updating.update_arm`).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..arm import ArmSpec
from .log import SensorLog
from .modal import ModalIdentification, identify_modes
from .parameters import UNITS
from .updating import DEFAULT_FIT, Calibration, model_modes, update_arm

__all__ = ["IdentifyResult", "identify"]

#: The starting arm may be this much stiffer than the real one: the lowest frequency expected is
#: its first locked frequency divided by this.
FREQUENCY_MARGIN = 1.5


@dataclass(frozen=True, eq=False)
class IdentifyResult:
    """The identification and the calibration of one log."""

    identification: ModalIdentification
    calibration: Calibration

    def as_dict(self) -> dict:
        """The JSON report: modes (ascending, SI), the ratios R1, R2, the calibrated parameters and the residuals."""
        ident, cal = self.identification, self.calibration
        modes = [{"frequency_hz": m.frequency, "frequency_hz_std": m.frequency_std,
                  "damping_ratio": m.damping_ratio, "damping_ratio_std": m.damping_ratio_std,
                  "shape": list(m.shape), "shape_std": list(m.shape_std), "ratio": m.ratio, "ratio_std": m.ratio_std,
                  "mpc": m.mpc, "stable_orders": m.orders, "reference_order": m.reference_order,
                  "bootstrap_found": m.bootstrap_found, "std_bootstrap": m.std_bootstrap, "std_orders": m.std_orders}
                 for m in ident.modes]
        ratios = {}
        for j, k in cal.pairs:
            if k in (0, 1):
                m = ident.modes[j]
                ratios[f"R{k + 1}"] = m.ratio
                ratios[f"R{k + 1}_std"] = m.ratio_std
        calibrated = {p.name: p.value for p in cal.fitted}
        calibrated.update({f"{p.name}_std": p.std for p in cal.fitted})
        calibrated.update({f"{p.name}_ci95": list(p.ci95) for p in cal.fitted})
        calibrated["youngs_modulus"] = cal.arm.beam.youngs_modulus
        calibrated["held"] = cal.held
        calibrated["units"] = {p.name: UNITS[p.name] for p in cal.fitted}
        check = ident.damping_check
        return {
            "log": {"source": ident.log.source, "rate_hz": ident.log.rate, "duration_s": ident.log.duration,
                    "kind": ident.kind, "analysed_from_s": ident.start, "notes": list(ident.log.notes),
                    "excitation": ident.excitation},
            "arm": cal.start.source,
            "modes": modes,
            "ratios": ratios,
            "damping_check": None if check is None else {
                "method": "Hilbert envelope of the liveliest channel band-passed around mode 1",
                "damping_ratio": check.damping_ratio, "band_hz": list(check.band), "window_s": list(check.window)},
            "calibrated": calibrated,
            "residuals": {r.quantity: {"identified": r.identified, "identified_std": r.identified_std,
                                       "initial": r.initial, "model": r.model, "residual": r.residual,
                                       "normalised": r.normalised} for r in cal.residuals},
            "pairs": [{"identified": j + 1, "model_mode": k + 1} for j, k in cal.pairs],
            "unused_modes": [{"identified": j + 1, "why": why} for j, why in cal.unused],
            "fit": {"chi2": cal.chi2, "dof": cal.dof, "correlation": cal.correlation,
                    "parameters": [p.name for p in cal.fitted], "all_free": cal.all_free},
            "notes": list(cal.notes),
            "uncertainty": "standard deviations: bootstrap over segments of the Hankel and spread over the stable "
                           "model orders, in quadrature; parameters: (J^T J)^-1 of the weighted residuals, times the "
                           "reduced chi-square when above 1",
        }


def identify(log: SensorLog, arm: ArmSpec, fit=DEFAULT_FIT) -> IdentifyResult:
    """Identify the modes of ``log`` and fit ``fit`` of ``arm`` to them.

    Parameters
    ----------
    log : SensorLog
        :func:`flexarm.identify.read_log`.
    arm : ArmSpec
        The starting arm.
    fit : sequence of str
        Parameters to fit (:data:`flexarm.identify.updating.PARAMETERS`).
    """
    lowest = model_modes(arm, 1)[0].frequency / FREQUENCY_MARGIN
    ident = identify_modes(log, lowest)
    calibration = update_arm(arm, ident.modes, 0.5 * log.rate, fit)
    return IdentifyResult(ident, calibration)
