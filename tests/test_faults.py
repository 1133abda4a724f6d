"""Sensor faults cannot poison a controller: the policy, in Python, in the compiled loop and in C.

Independent checks: the guard's decisions are checked against the policy's numbers written out by
hand (a reading just inside / just outside the jump bound), the controllers' commands against a
second implementation (the split form with the same held readings), the compiled loop against the
Python reference loop on the same injected faults, the C header against Python.
"""

import copy
import hashlib
import inspect
import math

import numpy as np
import pytest

from flexarm.arm import SensorFaultSpec
from flexarm.controllers import sensor_faults as sf
from flexarm.controllers.registry import case_names
from flexarm.errors import ConfigError, InputTypeError
from flexarm.sim import SimOptions

CONTROLLED = case_names(controlled=True)


def _ref_stream(ctrl, n, seed=0):
    """A plausible stream of readings: a slow swing about the target plus a little noise [rad]."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)[:, None]
    return ctrl.theta_ref + 0.01 * np.sin(2 * np.pi * 0.7 * ctrl.dt * k + np.arange(3)) + 1e-4 * rng.standard_normal(
        (n, 3))


def faulty_stream(ctrl, n, seed=0):
    """Readings with every kind of fault: NaN, +-inf, 1e200, a frozen sensor, a dropped sensor (NaN
    for a while), random bursts of garbage; plausible again for the last fifth."""
    a = _ref_stream(ctrl, n, seed)
    rng = np.random.default_rng(seed + 1)
    end = int(0.8 * n)
    a[n // 20, 0] = np.nan
    a[n // 20 + 3, 1] = np.inf
    a[n // 20 + 5, 2] = -np.inf
    a[n // 10, :] = 1e200
    a[n // 8:n // 8 + n // 10, 2] = a[n // 8, 2]            # frozen tip sensor
    a[n // 4 + 10:n // 4 + 10 + n // 15, 1] = np.nan       # dropped A2 sensor
    garbage = np.array([np.nan, np.inf, -np.inf, 1e200, -1e200, 3.0, -2.0, 1e-300, 0.0])
    for start in rng.integers(n // 3, end - 50, size=max(3, n // 400)):
        length = int(rng.integers(1, 40))
        ch = rng.integers(0, 3, size=length)
        a[start + np.arange(length), ch] = rng.choice(garbage, size=length)
    return a


# ---------------------------------------------------------------------------------- the policy


def test_guard_source_is_pinned_for_the_compiled_cache():
    """numba's cache does not see a change of the guard: _kernel pins its source (edit both)."""
    from flexarm.plant.sensor_faults import inject
    from flexarm.sim import _kernel

    got = hashlib.sha256((inspect.getsource(sf.guard_step) + inspect.getsource(sf.predict_faulty)
                          + inspect.getsource(inject)).encode()).hexdigest()
    assert got == _kernel.GUARD_SOURCE_SHA256, "guard_step changed: update GUARD_SOURCE_SHA256 in sim/_kernel.py"


def test_policy_numbers_for_the_paper_arm(paper_arm):
    pol = sf.SensorFaultPolicy.for_arm(paper_arm)
    L = paper_arm.root.length + paper_arm.beam.length
    assert pol.max_rate == pytest.approx(10 * math.sqrt(3 * 9.81 / L))
    p = pol.parameters(1e-3)
    assert p[sf.P_JUMP] == pytest.approx(pol.max_rate * 1e-3)
    assert pol.counts(1e-3) == (50, 200, 20)
    assert pol.counts(5e-3) == (10, 40, 4)
    # a noise-free quantised sensor may read a constant: no stuck test
    assert sf.SensorFaultPolicy(quantisation=1e-4).counts(1e-3)[1] == 0
    with pytest.raises(ConfigError, match="fault_policy.max_rate"):
        sf.SensorFaultPolicy(max_rate=-1.0)


FAST_POLICY = sf.SensorFaultPolicy(max_rate=10.0)


def _guard(policy=FAST_POLICY, dt=1e-3, first=(0.5, 0.4, 0.3)):
    p = policy.parameters(dt)
    g = sf.new_guard()
    out = np.empty(3)
    word = sf.guard_reset(np.array(first, dtype=float), np.zeros(3), p, g, out)
    return p, g, out, word


def test_guard_rejects_and_holds_non_finite_absurd_and_impossible_jumps():
    p, g, out, word = _guard()
    assert word == 0
    jump = p[sf.P_JUMP] + p[sf.P_JUMP0]  # 0.01 rad + 1e-9 in one sample
    w = sf.guard_step(np.array([0.5 + 0.999 * jump, np.nan, 1e200]), p, g, out)
    assert w == sf.FAULT_2 | sf.FAULT_3
    np.testing.assert_array_equal(out, [0.5 + 0.999 * jump, 0.4, 0.3])  # sensor 1 accepted, 2 and 3 held
    w = sf.guard_step(np.array([0.5 + 0.999 * jump + 1.001 * jump, np.inf, -np.inf]), p, g, out)
    assert w == sf.FAULT_1 | sf.FAULT_2 | sf.FAULT_3
    # after two samples without a valid reading, sensor 2 may have moved three samples' worth
    w = sf.guard_step(np.array([0.5, 0.4 + 2.99 * jump, 0.3 - 3.01 * jump]), p, g, out)
    assert w == sf.FAULT_3
    assert out[1] == pytest.approx(0.4 + 2.99 * jump) and out[2] == 0.3
    assert sf.guard_step(np.array([0.5, 0.4, math.radians(90.01)]), p, g, out) & sf.FAULT_3


def test_safe_mode_after_the_stated_run_of_faults_and_recovery_by_itself():
    p, g, out, _ = _guard()
    n_fault, _, n_recover = sf.SensorFaultPolicy().counts(1e-3)
    ok = np.array([0.5, 0.4, 0.3])
    bad = np.array([0.5, np.nan, 0.3])
    words = [sf.guard_step(bad, p, g, out) for _ in range(n_fault)]
    assert not any(w & sf.SAFE for w in words[:-1]) and words[-1] & sf.SAFE
    words = [sf.guard_step(ok, p, g, out) for _ in range(n_recover)]
    assert all(w & sf.SAFE for w in words[:-1])
    assert words[-1] & sf.RECOVERED and not words[-1] & sf.SAFE
    assert int(g[sf.G_TOTAL]) == n_fault and int(g[sf.G_SAFE_N]) == 1 + n_recover - 1


def test_stuck_sensor_only_while_another_moves():
    pol = sf.SensorFaultPolicy(max_rate=10.0, noise=1e-4)
    p, g, out, _ = _guard(pol)
    n_stuck = pol.counts(1e-3)[1]
    rng = np.random.default_rng(0)
    words = []
    for _ in range(n_stuck + 5):
        a = np.array([0.5, 0.4, 0.3]) + 1e-4 * rng.standard_normal(3)
        a[0] = 0.5  # sensor 1 frozen, the others alive (noise)
        words.append(sf.guard_step(a, p, g, out))
    assert not any(w & sf.STUCK for w in words[:n_stuck - 2])
    assert words[-1] & sf.STUCK and words[-1] & sf.FAULT_1 and words[-1] & sf.SAFE
    # every sensor frozen (the arm at rest, no noise): nothing moves, nothing is stuck
    p, g, out, _ = _guard(sf.SensorFaultPolicy())
    assert not any(sf.guard_step(np.array([0.5, 0.4, 0.3]), p, g, out) for _ in range(1000))


def test_a_bad_first_reading_starts_in_safe_mode():
    p, g, out, word = _guard(first=(np.nan, 0.4, 0.3))
    assert word == sf.FAULT_1 | sf.SAFE and out[0] == 0.0


# ---------------------------------------------------------------------------------- the controllers


@pytest.mark.parametrize("bad", ["0.1 0.2 0.3", b"abc", {"a": 1}, [1j, 0.0, 0.0], np.array([None, 0.1, 0.2]),
                                 [0.1, None, 0.3], [[0.1], [0.2, 0.3]], [True, False, True]])
def test_step_refuses_what_is_not_three_real_numbers(paper_ws, bad):
    ctrl = paper_ws.controller("adrc_paper")
    with pytest.raises(InputTypeError, match="angles") as err:
        ctrl.step(bad)
    assert isinstance(err.value, TypeError) and "\n" not in str(err.value)
    with pytest.raises(ConfigError, match=r"angles = \(2,\)"):
        ctrl.step([0.1, 0.2])


def _split_form_commands(ctrl, readings, first):
    """Second implementation: the split form on the readings the guard lets through, with the
    policy's safe command and restart; ``(u, words)``."""
    from flexarm.controllers.base import start_map

    Ry, Ru = start_map(ctrl)
    m = ctrl.discrete_matrices()
    p = ctrl.fault_parameters
    g = sf.new_guard()
    clean = np.empty(3)
    sf.guard_reset(first, ctrl.theta_ref, p, g, clean)
    x = Ry @ (clean - ctrl.theta_ref)
    lim = math.inf if ctrl.u_limit is None else ctrl.u_limit
    us, words = [], []
    Cp = ctrl.prediction_rows()
    for a in readings:
        w = sf.guard_step(a, p, g, clean)
        if Cp is not None and w & 7 and not w & sf.SAFE:
            for i in range(3):
                if w & (1 << i):
                    clean[i] = ctrl.theta_ref[i] + Cp[i] @ x   # the observer's predicted reading
        y = clean - ctrl.theta_ref
        if w & sf.RECOVERED:
            x = Ry @ y
        if w & sf.SAFE:
            u = 0.0
        else:
            u = float(np.clip(m.Cc @ x + m.Dy @ y, -lim, lim))
            x = m.Ac @ x + m.By @ y + m.Bu * u
        us.append(u)
        words.append(w)
    return np.array(us), np.array(words)


@pytest.mark.parametrize("case", CONTROLLED)
def test_faulty_readings_never_poison_a_controller(paper_ws, case):
    ctrl = paper_ws.controller(case)
    a = faulty_stream(ctrl, 4000, seed=CONTROLLED.index(case))
    ctrl.reset(a[0])
    out = np.array([ctrl.step_checked(r) for r in a])
    u, words = out[:, 0], out[:, 1].astype(int)
    assert np.all(np.isfinite(u)) and np.max(np.abs(u)) <= ctrl.u_limit
    assert np.all(np.isfinite(ctrl.state))
    assert np.any(words & sf.SAFE) and np.any(words & sf.RECOVERED) and np.any(words & sf.STUCK)
    assert not np.any(words[-100:]), "valid readings at the end: the controller is back in normal operation"
    u2, w2 = _split_form_commands(ctrl, a, a[0])
    np.testing.assert_array_equal(w2, words)
    np.testing.assert_allclose(u, u2, rtol=1e-9, atol=1e-9)


def test_recovery_without_reset_gives_the_healthy_command(paper_ws):
    """After a dropout and safe mode, once recovered the controller commands what a freshly reset
    one does on the same readings."""
    ctrl = paper_ws.controller("adrc_paper")
    fresh = copy.deepcopy(ctrl)
    a = _ref_stream(ctrl, 600)
    ctrl.reset(a[0])
    faulty = a.copy()
    faulty[100:300, :] = np.nan
    k = 0
    while not ctrl.step_checked(faulty[k])[1] & sf.RECOVERED:
        k += 1
    assert 300 < k <= 300 + 20
    fresh.reset(a[k], 0.0)
    assert fresh.step(a[k]) == pytest.approx(0.0, abs=1e-12)  # bumpless from the safe command
    tail = a[k + 1:]
    np.testing.assert_allclose([ctrl.step(r) for r in tail], [fresh.step(r) for r in tail], rtol=1e-9, atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("case", CONTROLLED)
def test_1e5_faulty_steps_per_controller_python(paper_ws, case):
    ctrl = paper_ws.controller(case)
    a = faulty_stream(ctrl, 100_000, seed=7 + CONTROLLED.index(case))
    ctrl.reset(a[0])
    u = np.array([ctrl.step(r) for r in a])
    assert np.all(np.isfinite(u)) and np.max(np.abs(u)) <= ctrl.u_limit
    assert np.all(np.isfinite(ctrl.state))


# ---------------------------------------------------------------------------------- the exported C

C_MAIN = """
#include <stdio.h>
#include <stdlib.h>
%(includes)s
/* argv: case index, steps compared; stdin: n, then n x 3 doubles; stdout: per step command, status (doubles),
 * then the count of non-finite or out-of-limit commands and of samples in safe mode */
int main(int argc, char **argv) {
    int which = argc > 1 ? atoi(argv[1]) : -1;
    long n; double a[3]; unsigned w; long bad = 0, safe = 0;
    if (fread(&n, sizeof n, 1, stdin) != 1) return 3;
    for (long k = 0; k < n; ++k) {
        double tau = 0.0, lim = 0.0, hold = 0.0;
        if (fread(a, sizeof(double), 3, stdin) != 3) return 4;
        switch (which) {
%(cases)s
        default: return 5;
        }
        double u = tau - hold, out[2] = {tau, (double)w};
        if (!(u == u) || u > lim || u < -lim) ++bad;
        if (w & 16u) ++safe;
        fwrite(out, sizeof(double), 2, stdout);
    }
    double tail[2] = {(double)bad, (double)safe};
    fwrite(tail, sizeof(double), 2, stdout);
    return 0;
}
"""

C_CASE = """        case %(i)d: {
            static %(p)s_state s; static int first = 1;
            if (first) { %(p)s_reset(&s, a, NULL, 0.0, &w); first = 0; }
            hold = %(P)s_HOLDING_TORQUE; lim = %(p)s_u_limit;
            tau = %(p)s_step(&s, a, NULL, hold, &w);
            break; }"""


@pytest.fixture(scope="module")
def c_programs(paper_ws, tmp_path_factory):
    """One program holding every case's header, built -O2 and -O3 -ffast-math."""
    import shutil
    import subprocess

    from flexarm.controllers.export import export_controller, to_c

    if shutil.which("gcc") is None:
        pytest.skip("needs a C compiler")
    d = tmp_path_factory.mktemp("c")
    hold = paper_ws.test_arm("torque").holding_torque
    for i, case in enumerate(CONTROLLED):
        ex = export_controller(paper_ws.controller(case), case, holding_torque=hold, provenance=("arm: paper",))
        (d / f"c{i}.h").write_text(to_c(ex, f"c{i}"))
    (d / "main.c").write_text(C_MAIN % {
        "includes": "\n".join(f'#include "c{i}.h"' for i in range(len(CONTROLLED))),
        "cases": "\n".join(C_CASE % {"i": i, "p": f"c{i}", "P": f"C{i}"} for i in range(len(CONTROLLED)))})
    exes = {}
    for tag, flags in (("O2", ["-O2"]), ("fast", ["-O3", "-ffast-math"])):
        exe = d / f"run_{tag}"
        subprocess.run(["gcc", "-std=c99", *flags, "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(d / "main.c")],
                       check=True, capture_output=True)
        exes[tag] = exe
    return exes, hold


def _run_c(exe, which, readings):
    import subprocess

    feed = np.array([len(readings)], dtype=np.int64).tobytes() + np.ascontiguousarray(readings, dtype=float).tobytes()
    out = subprocess.run([str(exe), str(which)], input=feed, capture_output=True, check=True).stdout
    v = np.frombuffer(out, dtype=float)
    steps, tail = v[:-2].reshape(-1, 2), v[-2:]
    return steps[:, 0], steps[:, 1].astype(int), int(tail[0]), int(tail[1])


def test_c_header_needs_only_stddef_and_names_its_conventions(paper_ws):
    from flexarm.controllers.export import export_controller, to_c

    text = to_c(export_controller(paper_ws.controller("adrc_paper"), "adrc_paper", holding_torque=12.5,
                                  provenance=("arm: the paper's",)), "ctl")
    includes = [line for line in text.splitlines() if line.startswith("#include")]
    assert includes == ["#include <stddef.h>"]
    assert "isnan" not in text and "INFINITY" not in text
    for needle in ("Sample period: 0.001 s", "rod 1, at A2 and at the tip", "up (counter-clockwise) positive",
                   "CTL_HOLDING_TORQUE 12.5", "arm: the paper's", "-ffast-math", "#define CTL_SAFE 16u"):
        assert needle in text


@pytest.mark.parametrize("tag", ["O2", "fast"])
def test_c_matches_python_on_faulty_streams_and_is_never_poisoned(paper_ws, c_programs, tag):
    """Every case, 1e5 faulty samples in C (-O2 and -O3 -ffast-math): no command non-finite or beyond
    its limit; the first 4000 equal Python's step() to 1e-9, status words identical."""
    exes, hold = c_programs
    for i, case in enumerate(CONTROLLED):
        ctrl = paper_ws.controller(case)
        a = faulty_stream(ctrl, 100_000, seed=100 + i)
        tau, words, bad, safe = _run_c(exes[tag], i, a)
        assert bad == 0 and safe > 0, case
        assert np.all(np.isfinite(tau)) and np.max(np.abs(tau - hold)) <= ctrl.u_limit
        n = 4000
        ctrl.reset(a[0])
        ref = np.array([ctrl.step_checked(r) for r in a[:n]])
        np.testing.assert_array_equal(words[:n], ref[:, 1].astype(int), err_msg=case)
        np.testing.assert_allclose(tau[:n] - hold, ref[:, 0], rtol=1e-9, atol=1e-9, err_msg=case)
        assert words[0] == 0 and not np.any(words[-1000:]), case


def test_c_target_and_holding_torque_are_inputs(paper_ws, c_programs, tmp_path):
    """step(target, holding_torque): the same controller aimed elsewhere; a NaN target or holding
    torque falls back to the export's and says so."""
    import subprocess

    from flexarm.controllers.export import export_controller, to_c

    ctrl = paper_ws.controller("adrc_paper")
    (tmp_path / "c.h").write_text(to_c(export_controller(ctrl, "adrc_paper", holding_torque=7.0), "c"))
    (tmp_path / "main.c").write_text("""
#include <stdio.h>
#include "c.h"
int main(void) {
    c_state s; unsigned w; double a[3], t[3], nan_t[3];
    volatile double zero = 0.0;
    for (int j = 0; j < 3; ++j) { t[j] = c_theta_ref[j] + 0.01; a[j] = t[j] + 0.002; nan_t[j] = zero / zero; }
    double tau;
    c_reset(&s, a, t, 0.0, &w);
    tau = c_step(&s, a, t, 3.0, &w); printf("%.17g %u\\n", tau, w);
    tau = c_step(&s, a, t, zero / zero, &w); printf("%.17g %u\\n", tau, w);
    tau = c_step(&s, a, nan_t, 3.0, &w); printf("%.17g %u\\n", tau, w);
    return 0;
}
""")
    exe = tmp_path / "t"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-o", str(exe), str(tmp_path / "main.c")],
                   check=True, capture_output=True)
    lines = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split("\n")
    c = [(float(x.split()[0]), int(x.split()[1])) for x in lines if x]
    # Python: the same law with theta_ref moved to the target (y = a - t)
    shifted = copy.deepcopy(ctrl)
    shifted.theta_ref = ctrl.theta_ref + 0.01
    a = shifted.theta_ref + 0.002
    shifted.reset(a, 0.0)
    u1, u2 = shifted.step(a), shifted.step(a)
    assert c[0][0] == pytest.approx(3.0 + u1, abs=1e-9) and c[0][1] == 0
    assert c[1][0] == pytest.approx(7.0 + u2, abs=1e-9) and c[1][1] == sf.COMMAND_FAULT
    assert math.isfinite(c[2][0]) and c[2][1] == sf.COMMAND_FAULT


# ---------------------------------------------------------------------------------- injected in simulations

FAULTS = dict(dropout_rate=4.0, dropout_burst=0.015, nan_frame_rate=10.0, stuck_sensor=2, stuck_at=0.6,
              stuck_for=0.4, faults_until=2.0)


def _with_faults(arm, **changes):
    import dataclasses

    return dataclasses.replace(arm, sensors=dataclasses.replace(arm.sensors,
                                                                faults=SensorFaultSpec(**{**FAULTS, **changes})))


def test_arm_file_fault_options_parse_and_are_checked():
    from flexarm.arm import default_arm_text, parse_arm
    from flexarm.plant.sensor_faults import faults_from_arm

    text = default_arm_text().replace("seed = 0", "seed = 0\ndropout_rate = 2.5\ndropout_burst = 0.01\n"
                                      "nan_frame_rate = 1.0\nstuck_sensor = 3\nstuck_at = 1.5\nfaults_until = 4.0", 1)
    f = faults_from_arm(parse_arm(text)).spec
    assert (f.dropout_rate, f.dropout_burst, f.nan_frame_rate, f.stuck_sensor, f.stuck_at, f.faults_until) == (
        2.5, 0.01, 1.0, 3, 1.5, 4.0)
    for bad, field in (("stuck_sensor = 4", "sensors.stuck_sensor"), ("dropout_rate = -1.0", "sensors.dropout_rate"),
                       ('nan_frame_rate = "often"', "sensors.nan_frame_rate"), ("stuck_sensor = 1.5", "sensors.stuck_sensor")):
        with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
            parse_arm(default_arm_text().replace("seed = 0", "seed = 0\n" + bad, 1))


def test_fault_plan_is_seeded_and_follows_its_options():
    from flexarm.plant.sensor_faults import DROP, STUCK, SensorFaults

    spec = SensorFaultSpec(dropout_rate=5.0, dropout_burst=0.01, nan_frame_rate=20.0, stuck_sensor=3, stuck_at=1.0,
                           stuck_for=0.5, faults_from=0.5, faults_until=3.0)
    f = SensorFaults(spec, seed=4)
    p = f.plan(5001, 1e-3)
    np.testing.assert_array_equal(p, f.plan(5001, 1e-3))
    assert not np.array_equal(p, SensorFaults(spec, seed=5).plan(5001, 1e-3))
    assert np.all(p[:500] == 0) and np.all(p[3010:, :2] == 0)          # the window (bursts end by 3.0 s)
    assert np.all(p[1000:1500, 2] == STUCK) and not np.any(p[1500:, 2] == STUCK)
    frames = np.all(p == DROP, axis=1).sum()
    assert 20 <= frames <= 90                                           # 20/s over 2.5 s: 50 expected
    drops = (np.diff(np.concatenate([np.zeros((1, 2)), (p[:, :2] == DROP)]), axis=0) == 1).sum()
    assert 60 <= drops <= 200    # 2 sensors x (5/s dropouts + 20/s frames) x 2.5 s: 125 expected


@pytest.mark.parametrize("case", CONTROLLED)
def test_injected_faults_are_the_same_in_the_compiled_and_the_reference_loop(paper_arm, case):
    from flexarm.experiments import Workspace, run_case

    ws = Workspace(_with_faults(paper_arm))
    ref = run_case(ws, case, 2.5, options=SimOptions(method="reference"))
    com = run_case(ws, case, 2.5, options=SimOptions(method="compiled"))
    assert com.info["sensor_faults"]["faulty_samples"] > 50
    np.testing.assert_array_equal(np.isnan(com["meas2"]), np.isnan(ref["meas2"]))
    assert np.isnan(com["meas1"]).sum() > 10 and np.all(np.isfinite(com["u"][~np.isnan(com["dtheta1"])]))
    np.testing.assert_array_equal(com["sensor_status"], ref["sensor_status"])
    # modal against dense plant: rounding grows with the open-loop instability (as in test_sim)
    np.testing.assert_allclose(com["u"], ref["u"], rtol=0, atol=1e-6 * np.nanmax(np.abs(ref["u"])))
    assert com.info["sensor_faults"] == ref.info["sensor_faults"]


def _settling_cases(ws, duration):
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments import run_case

    return [c for c in CONTROLLED if math.isfinite(run_metrics(run_case(ws, c, duration)).settle_1deg_s)]


@pytest.mark.parametrize("arm_name", ["paper_arm", "other_arm"])
def test_runs_settle_after_the_faults_end(request, arm_name):
    """Every case that settles without faults settles with them once they end (2 s), its command
    finite and within the limit throughout, and the metrics report the faults and the safe time."""
    from flexarm.analysis.metrics import run_metrics
    from flexarm.experiments import Workspace, run_case

    arm = request.getfixturevalue(arm_name)
    healthy = _settling_cases(Workspace(arm), 8.0)
    assert len(healthy) >= 5
    ws = Workspace(_with_faults(arm))
    for case in healthy:
        r = run_case(ws, case, 8.0)
        m = run_metrics(r)
        u = r["u"]
        assert not r.diverged and np.all(np.isfinite(u)) and np.max(np.abs(u)) <= r.u_limit, case
        assert math.isfinite(m.settle_1deg_s), case
        assert m.sensor_faults > 20 and m.safe_mode_s > 0.1, case
        assert not np.any(r["sensor_status"][int(3.0 / r.dt):]), case  # normal operation after the faults


def test_stuck_sensor_under_noise_on_a_non_paper_arm(other_arm):
    """With sensor noise a frozen sensor is found even though it holds a plausible value; the run
    reports it and recovers.  Compiled and reference agree."""
    import dataclasses

    from flexarm.experiments import Workspace, run_case

    arm = dataclasses.replace(other_arm, sensors=dataclasses.replace(
        other_arm.sensors, noise=math.radians(0.01), quantisation=math.radians(0.001), seed=3,
        faults=SensorFaultSpec(stuck_sensor=1, stuck_at=0.8, stuck_for=0.6)))
    ws = Workspace(arm)
    com = run_case(ws, "lqr", 3.0)
    ref = run_case(ws, "lqr", 3.0, options=SimOptions(method="reference"))
    w = com["sensor_status"].astype(int)
    k_stuck = int(0.8 / com.dt)
    first = int(np.argmax((w & sf.STUCK) != 0))
    assert k_stuck < first <= k_stuck + int(0.2 / com.dt) + 2   # within the policy's stuck time
    assert np.any(w & sf.RECOVERED) and not np.any(w[int(1.6 / com.dt):])
    np.testing.assert_array_equal(w, ref["sensor_status"].astype(int))
    np.testing.assert_allclose(com["u"], ref["u"], rtol=0, atol=1e-6 * np.nanmax(np.abs(ref["u"])))


# ---------------------------------------------------------------------------------- no writable numba cache


@pytest.mark.slow
def test_simulate_runs_without_a_writable_numba_cache(tmp_path):
    """A user with no writable cache folder (NUMBA_CACHE_DIR unwritable, the install tree read-only:
    only the user-provided locator, under /proc where not even root can write): the command runs,
    compiled without a cache, and says so once."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": "/proc/flexarm-no-cache", "NUMBA_CACHE_LOCATOR_CLASSES":
           "UserProvidedCacheLocator", "OPENBLAS_NUM_THREADS": "1"}
    code = ("import sys; from flexarm.cli import main; from flexarm.sim import _kernel\n"
            "rc = main(['simulate', '--controller', 'lqr', '--duration', '0.5'])\n"
            "rc2 = main(['simulate', '--controller', 'adrc_paper', '--duration', '0.5'])\n"
            "print('cached', _kernel.cache_in_use(), rc, rc2)\n")
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=tmp_path,
                       timeout=900)
    assert p.returncode == 0, p.stderr
    assert "cached False 0 0" in p.stdout
    assert p.stderr.count("no writable numba cache") == 1, p.stderr
    assert "Traceback" not in p.stderr


def test_a_failing_cache_write_falls_back_to_an_uncached_compile(monkeypatch):
    from flexarm.sim import _kernel

    def cached_loop(*args):
        raise OSError(30, "Read-only file system")

    features = _kernel.Features(5, False, 0, False, False, False, True, False)
    other = features._replace(signals=14, faults=True)
    monkeypatch.setattr(_kernel, "_compiled", {("signals", 5): cached_loop, ("signals", 14): cached_loop,
                                               "cached": True})
    monkeypatch.setattr(_kernel, "_build", lambda cache, feats: (lambda *args: ("uncached", cache, feats, args[-2:])))
    with pytest.warns(RuntimeWarning, match="no writable numba cache"):
        assert _kernel.run_loop(features, 1, 2) == ("uncached", False, features, (1, 2))
    assert _kernel.cache_in_use() is False
    # the other loop compiled for the cache is built again without one, with no second warning
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _kernel.run_loop(other, 3, 4) == ("uncached", False, other, (3, 4))


def test_cli_simulate_reports_the_injected_faults(tmp_path, capsys):
    import json

    from flexarm.arm import default_arm_text
    from flexarm.cli import main

    arm = tmp_path / "arm.toml"
    arm.write_text(default_arm_text().replace("seed = 0", "seed = 0\nnan_frame_rate = 20.0\nstuck_sensor = 2\n"
                                              "stuck_at = 0.5\nstuck_for = 0.3\nfaults_until = 1.0", 1))
    assert main(["simulate", str(arm), "--controller", "lqr", "--duration", "3"]) == 0
    out = capsys.readouterr().out
    assert "sensor faults injected: NaN frames 20/s" in out and "sensor 2 stuck at 0.5 s for 0.3 s" in out
    assert main(["simulate", str(arm), "--controller", "lqr", "--duration", "3", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)["metrics"]
    assert m["sensor_faults"] > 80 and 0.1 < m["safe_mode_s"] < 0.4 and m["stable"]


def test_c_on_a_non_paper_arm_under_fast_math(other_ws, tmp_path):
    """The other arm (3.6 m, 0.3 kg at the tip, 40 deg, 2 ms loop): its LQG reference exported and
    built -O3 -ffast-math follows Python on a faulty stream, status words identical."""
    import shutil
    import subprocess

    from flexarm.controllers.export import export_controller, to_c

    if shutil.which("gcc") is None:
        pytest.skip("needs a C compiler")
    ctrl = other_ws.controller("lqr")
    hold = other_ws.test_arm("torque").holding_torque
    ex = export_controller(ctrl, "lqr", holding_torque=hold)
    assert ex.dt == pytest.approx(2e-3) and ex.fault_parameters[sf.P_JUMP] == pytest.approx(
        ctrl.fault_policy.max_rate * 2e-3)
    (tmp_path / "c0.h").write_text(to_c(ex, "c0"))
    (tmp_path / "main.c").write_text(C_MAIN % {"includes": '#include "c0.h"',
                                               "cases": C_CASE % {"i": 0, "p": "c0", "P": "C0"}})
    exe = tmp_path / "run"
    subprocess.run(["gcc", "-std=c99", "-O3", "-ffast-math", "-Wall", "-Werror", "-o", str(exe),
                    str(tmp_path / "main.c")], check=True, capture_output=True)
    a = faulty_stream(ctrl, 6000, seed=11)
    tau, words, bad, safe = _run_c(exe, 0, a)
    ctrl.reset(a[0])
    ref = np.array([ctrl.step_checked(r) for r in a])
    assert bad == 0 and safe > 0
    np.testing.assert_array_equal(words, ref[:, 1].astype(int))
    np.testing.assert_allclose(tau - hold, ref[:, 0], rtol=1e-9, atol=1e-9)
