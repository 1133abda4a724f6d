"""The LP bound with a speed constraint and a rate limit: known minimum times, and the drive's."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from flexarm.analysis.bounds import BoundOptions, drive_speed_limit, settling_lower_bound

BAND = math.radians(1.0)


class Pulse:
    """A short force pulse of impulse ``P`` over the first ``T`` seconds (``sample_means`` as the impact's)."""

    def __init__(self, P, T=0.02):
        self.P, self.T = P, T

    def sample_means(self, dt, n):
        t = np.arange(n) * dt
        return np.where(t < self.T - 1e-12, self.P / self.T, 0.0)


class Plant:
    """A test arm of given ``x' = A x + B [u, f]``, ``y = C x`` (row 2 the 'tip')."""

    def __init__(self, A, B, C, dt):
        self.A, self.B, self.C = np.asarray(A, float), np.asarray(B, float), np.asarray(C, float)
        self.arm = SimpleNamespace(sensors=SimpleNamespace(dt=dt))

    def state_space(self):
        return self.A, self.B, self.C


def _offset_plus(actuator_A, actuator_B, actuator_C, D=0.2, m=1e-3, c=1.0):
    """The impact shifts the 'tip' by ``D`` through a fast damper ``m e'' + c e' = f`` (``P = c D``);
    the tip is ``e`` plus the actuator's output.  States ``[e, e', actuator...]``."""
    na = len(actuator_A)
    A = np.zeros((2 + na, 2 + na))
    A[0, 1] = 1.0
    A[1, 1] = -c / m
    A[2:, 2:] = actuator_A
    B = np.zeros((2 + na, 2))
    B[1, 1] = 1.0 / m
    B[2:, 0] = actuator_B
    C = np.zeros((3, 2 + na))
    C[2, 0] = 1.0
    C[2, 2:] = actuator_C
    return A, B, C, Pulse(c * D)


def test_a_pure_speed_limit_gives_distance_over_speed():
    """A fast actuator (``m s'' + c s' = u``, 1 ms) whose speed is held within ``v``: the tip, moved
    by ``D`` by the impact, needs ``(D - band) / v`` to come back; the force limit alone gives ~0."""
    D, v, dt = 0.2, 0.1, 0.02
    A, B, C, pulse = _offset_plus([[0.0, 1.0], [0.0, -1000.0]], [0.0, 1000.0], [1.0, 0.0], D=D)
    plant = Plant(A, B, C, dt)
    row = np.array([0.0, 0.0, 0.0, 1.0])
    exact = (D - BAND) / v
    opts = BoundOptions(input_dt=dt, check_dt=dt, horizon=3.0)
    b = settling_lower_bound(plant, pulse, 100.0, opts, speed_row=row, speed_limit=v, speed_check_dt=dt)
    assert exact - 2 * dt - 1e-9 <= b.lower_bound_s <= exact + 1e-9
    free = settling_lower_bound(plant, pulse, 100.0, opts)
    assert free.lower_bound_s <= 2 * dt
    full = settling_lower_bound(plant, pulse, 100.0, BoundOptions(input_dt=dt, check_dt=dt, horizon=3.0, lp="full"),
                                speed_row=row, speed_limit=v, speed_check_dt=dt)
    assert full.lower_bound_s == b.lower_bound_s
    assert b.summary()["speed_limit"] == v


def test_a_rate_limit_gives_the_bang_bang_time():
    """A pure integrator ``s' = u`` with ``|u'| <= a`` (an acceleration limit): from rest at distance
    ``D``, the tip enters the band with the speed it can still stop inside it,
    ``T = 2 (sqrt(D + b) - sqrt(b)) / sqrt(a)``."""
    D, a, dt = 0.2, 0.5, 0.005
    A, B, C, pulse = _offset_plus([[0.0]], [1.0], [1.0], D=D)
    plant = Plant(A, B, C, dt)
    exact = 2.0 * (math.sqrt(D + BAND) - math.sqrt(BAND)) / math.sqrt(a)
    opts = BoundOptions(input_dt=dt, check_dt=0.02, horizon=1.5)
    b = settling_lower_bound(plant, pulse, 10.0, opts, rate_limit=a)
    assert exact - 0.05 <= b.lower_bound_s <= exact + 0.005
    assert b.u.size and np.all(np.abs(np.diff(np.concatenate([[0.0], b.u]))) <= a * dt * (1 + 1e-6))
    no_rate = settling_lower_bound(plant, pulse, 10.0, opts)
    assert no_rate.lower_bound_s < 0.1


@pytest.mark.slow
def test_the_drive_bound_with_its_speed_limit():
    """On the cylinder example with a non-paper tip mass: the speed constraint never lowers the
    bound, its input keeps the nut within the no-load speed, and the packaged design stays above it."""
    from flexarm.analysis.metrics import run_metrics
    from flexarm.arm import example_arm
    from flexarm.experiments import Workspace
    from flexarm.experiments.impact import run_case

    for arm in (example_arm("cylinder").with_tip_mass(0.4),):
        ws = Workspace(arm)
        ta = ws.test_arm("torque")
        row, v = drive_speed_limit(ta)
        assert v == arm.drive.no_load_speed
        plain = settling_lower_bound(ta, ws.impact, 1.0)
        b = settling_lower_bound(ta, ws.impact, 1.0, speed_row=row, speed_limit=v)
        assert b.lower_bound_s >= plain.lower_bound_s
        # its input, run on the linear drive, keeps the nut within the limit at the checks
        from flexarm.linear import zoh

        A, B, _ = ta.state_space()
        Phi, G = zoh(A, B, b.input_dt)
        f = ws.impact.sample_means(b.input_dt, b.u.size)
        x, speeds = np.zeros(A.shape[0]), []
        for k in range(b.u.size):
            x = Phi @ x + G[:, 0] * b.u[k] + G[:, 1] * f[k]
            speeds.append(row @ x)
        step = int(round(b.check_dt / b.input_dt))
        assert np.max(np.abs(np.asarray(speeds)[step - 1::step])) <= v * (1 + 1e-6)
        m = run_metrics(run_case(ws, "lqg_tuned", 6.0))
        assert m.settle_1deg_s > b.lower_bound_s
    assert drive_speed_limit(Workspace(example_arm("hydraulic")).test_arm("torque"))[1] == pytest.approx(
        math.sqrt(2.0) * example_arm("hydraulic").drive.speed)
