"""The issue's targets, on synthetic logs of test arms whose parameters the identifier does not know.

The truth is the true arm's motor-locked test arm: its modes' frequencies, damping ratios and
sensor shapes (complex eigenvectors of the first-order form) and its parameters.  The identifier
starts from the arm file given (E, tip mass and damping different) and sees only the CSV.
Targets: f1, f2 within 0.5 %, zeta1 within 15 %, EI within 2 %, the tip mass within 0.05 kg,
R1 and R2 within 3 %; from a 10 Hz log the same for the first mode.
"""

from dataclasses import replace

import pytest

import flexarm
from flexarm.identify import arm_parameters, identify, model_modes, read_log, synthetic_log

pytestmark = pytest.mark.slow

OTHER_ARM = """
[arm]
elevation_deg = 45.0
[root]
length = 0.5
mass = 8.0
[beam]
length = 3.5
youngs_modulus = 70e9
density = 2700.0
[beam.section]
shape = "rect_tube"
width = 0.040
height = 0.025
wall = 0.002
[tip]
mass = 0.5
[damping]
modal_ratio = 0.005
"""


def true_arm(start, youngs_modulus, tip_mass, damping):
    return replace(start, beam=replace(start.beam, youngs_modulus=youngs_modulus), tip_mass=tip_mass,
                   modal_damping=damping, source="<true arm>")


def run(tmp_path, start, truth, rate, kind="free decay", duration=60.0, seed=5):
    path = tmp_path / f"log_{rate:g}_{kind.replace(' ', '_')}.csv"
    synthetic_log(truth, duration, rate, noise_deg=0.05, kind=kind, seed=seed).to_csv(path)
    return identify(read_log(path), start)


def check_targets(result, truth, modes=2):
    true_modes = model_modes(truth, 3)
    pairs = dict((k, j) for j, k in result.calibration.pairs)
    for k in range(modes):
        m, t = result.identification.modes[pairs[k]], true_modes[k]
        assert m.frequency == pytest.approx(t.frequency, rel=0.005)
        assert m.ratio == pytest.approx(t.shape[2] / t.shape[1], rel=0.03)
        if k == 0:
            assert m.damping_ratio == pytest.approx(t.damping_ratio, rel=0.15)
    p = arm_parameters(truth)
    cal = result.calibration
    assert cal.value("bending_stiffness") == pytest.approx(p["bending_stiffness"], rel=0.02)
    assert cal.value("tip_mass") == pytest.approx(p["tip_mass"], abs=0.05)
    return true_modes


@pytest.fixture(scope="module")
def paper100(tmp_path_factory):
    """(start, truth, result) of the paper arm's 100 Hz free decay, shared by the tests below."""
    start = flexarm.default_arm()
    truth = true_arm(start, 32e9, 0.3, 0.006)
    return start, truth, run(tmp_path_factory.mktemp("paper100"), start, truth, 100.0)


@pytest.mark.parametrize("rate", [100.0, 10.0])
def test_paper_arm_targets(tmp_path, paper100, rate):
    start, truth, result = paper100
    if rate != 100.0:
        result = run(tmp_path, start, truth, rate)
    assert result.identification.kind == "free decay"
    check_targets(result, truth, modes=2)
    # the parameters' 95 % intervals hold the truth
    for fp in result.calibration.fitted:
        if fp.name in ("bending_stiffness", "tip_mass", "modal_damping"):
            assert fp.ci95[0] <= arm_parameters(truth)[fp.name] <= fp.ci95[1], fp
    assert result.calibration.value("mass_per_length") == start.beam.rhoA
    # the envelope cross-check agrees with SSI on mode 1's damping
    assert result.identification.damping_check.damping_ratio == pytest.approx(
        result.identification.modes[0].damping_ratio, rel=0.1)


def test_another_arm(tmp_path):
    start = flexarm.parse_arm(OTHER_ARM, "<other arm>")
    truth = true_arm(start, 63e9, 0.8, 0.008)
    check_targets(run(tmp_path, start, truth, 100.0), truth, modes=2)


def test_ambient_record(tmp_path):
    """Output-only: 600 s driven by a white random force; frequencies and EI to the same targets,
    the damping ratio within 15 %."""
    start = flexarm.default_arm()
    truth = true_arm(start, 32e9, 0.3, 0.006)
    result = run(tmp_path, start, truth, 100.0, kind="ambient", duration=600.0)
    assert result.identification.kind == "ambient" and result.identification.damping_check is None
    check_targets(result, truth, modes=2)


def test_calibrated_file_loads_and_ei_rhoa_are_not_separable(paper100):
    from flexarm.identify import arm_file_text, update_arm

    start, truth, result = paper100
    text = arm_file_text(result.calibration.arm, ("calibrated",))
    back = flexarm.parse_arm(text, result.calibration.arm.source)
    assert back == result.calibration.arm
    # the all-free sensitivity says EI and rhoA move together
    assert result.calibration.all_free["correlation_bending_stiffness_mass_per_length"] > 0.99
    # fitting both: the ratio is right, each alone is not determined
    both = update_arm(start, result.identification.modes, 50.0,
                      ("bending_stiffness", "mass_per_length", "tip_mass", "modal_damping", "cylinder_stiffness"))
    ei = {p.name: p for p in both.fitted}
    assert ei["bending_stiffness"].value / ei["mass_per_length"].value == pytest.approx(
        truth.beam.EI / truth.beam.rhoA, rel=0.02)
    assert abs(both.correlation[0, 1]) > 0.99
    assert any("only their ratio" in n for n in both.notes)


def test_redesign_on_the_calibrated_arm(paper100):
    """The loop: designed on the calibrated file, the packaged model-based ADRC settles on the true
    plant as fast as when designed on the true arm, and faster than on the file we started from;
    settling_on_plant on one arm reproduces run_case."""
    from flexarm.identify import settling_on_plant

    start, truth, result = paper100
    calibrated = result.calibration.arm
    own = flexarm.run_metrics(flexarm.run_case(truth, "adrc_tuned", 30.0))
    oracle = settling_on_plant(truth, truth)
    assert oracle.settle_1deg_s == pytest.approx(own.settle_1deg_s, abs=1e-9)
    before = settling_on_plant(truth, start)
    after = settling_on_plant(truth, calibrated)
    assert after.settle_1deg_s == pytest.approx(oracle.settle_1deg_s, abs=0.05)
    assert after.settle_1deg_s < before.settle_1deg_s - 0.2


@pytest.mark.parametrize("name", ["paper", "cylinder", "hydraulic", "chassis", "faults", "kelvin_voigt"])
def test_the_written_arm_file_reads_back_as_the_same_arm(name):
    """Every table the arm has (drive, chassis, damping model, sensor kind and faults) survives
    ``identify --write``'s text: the same physical hash, so a calibrated cylinder arm stays one."""
    from dataclasses import replace

    from flexarm.arm import example_arm
    from flexarm.arm.sensor_faults import SensorFaultSpec
    from flexarm.arm_identity import physical_hash
    from flexarm.identify import arm_file_text
    from flexarm.plant.sensors import arm_with_sensors

    if name == "faults":
        a = arm_with_sensors(flexarm.default_arm().with_tip_mass(0.4), "dynamic")
        arm = replace(a, sensors=replace(a.sensors, faults=SensorFaultSpec(dropout_rate=0.5, dropout_burst=0.02,
                                                                           stuck_sensor=2, stuck_at=1.0)))
    elif name == "kelvin_voigt":
        arm = replace(flexarm.default_arm().with_elevation_deg(40.0), damping_model="kelvin_voigt",
                      damping_coefficient=2e-4)
    else:
        arm = example_arm(name)
    back = flexarm.parse_arm(arm_file_text(arm))
    assert physical_hash(back) == physical_hash(arm)
    assert back.drive == arm.drive and back.chassis == arm.chassis and back.sensors == arm.sensors
