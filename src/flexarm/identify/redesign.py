"""The loop closed: a controller designed on one arm file, tested on the plant a log came from.

``flexarm.run_case(arm, case)`` designs and tests on the same arm; a calibration asks a different
question: how fast does the real plant settle under the controller designed on the file we
*believed* (the starting arm), against the one designed on the *calibrated* file?
:func:`settling_on_plant` designs a registry case (the packaged structure and weights, e.g. the
model-based ADRC ``adrc_tuned``) on ``design_arm``'s equivalent model exactly as the experiment does,
and runs it on ``plant_arm``'s torque-driven test arm after ``plant_arm``'s bump
(:func:`flexarm.experiments.run_case` with ``design=``).  The controller is handed the plant's
resting tilt angles as its target (a machine reads them before the bump), so that only the design
model differs.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..arm import ArmSpec

__all__ = ["LoopCheck", "settling_on_plant"]


@dataclass(frozen=True)
class LoopCheck:
    """Settling of one design on one plant: below 1 / 3 deg after [s], peak tip [deg], stable."""

    case: str
    design_arm: str
    settle_1deg_s: float
    settle_3deg_s: float
    peak_tip_deg: float
    stable: bool


def settling_on_plant(plant_arm: ArmSpec, design_arm: ArmSpec, case: str = "adrc_tuned", duration: float = 30.0,
                      gains_file=None) -> LoopCheck:
    """Run ``case`` designed on ``design_arm`` on the test arm of ``plant_arm``.

    Parameters
    ----------
    plant_arm : ArmSpec
        The plant (the arm the log came from).
    design_arm : ArmSpec
        The arm file the controller is designed on.
    case : str
        A case of the registry the gains file holds (default the model-based ADRC).
    duration : float
        [s].
    gains_file : str or Path, optional
        Default: the packaged one.
    """
    from ..analysis.metrics import run_metrics
    from ..experiments import run_case
    from ..sim import SimOptions

    result = run_case(plant_arm, case, duration, gains=gains_file, design=design_arm, options=SimOptions(name=case))
    m = run_metrics(result)
    return LoopCheck(case, design_arm.source, m.settle_1deg_s, m.settle_3deg_s, m.peak_tip_deg, m.stable)
