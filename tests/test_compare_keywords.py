"""compare(sim=SimOptions): how the linear runs are made; the Exudyn runs refuse sensors they would ignore."""

import pytest

import flexarm
from flexarm.errors import ConfigError
from flexarm.experiments import CompareOptions, compare
from flexarm.plant.sensors import preset
from flexarm.sim import SimOptions

SHORT = CompareOptions(duration=0.3, bound=False, offsets=False)


@pytest.fixture(scope="module")
def arm():
    return flexarm.default_arm().with_tip_mass(0.2)


def test_a_run_option_is_a_typed_argument(arm):
    with pytest.raises(TypeError, match="duration"):
        flexarm.compare(arm, duration=3.0)
    with pytest.raises(ConfigError, match=r"^sim = 'dict': expected a flexarm\.sim\.SimOptions"):
        compare(arm, ["free"], SHORT, sim={"sensors": preset("dynamic")})


def test_the_period_belongs_to_compare_options(arm):
    with pytest.raises(ConfigError, match=r"^sim\.dt = 0\.002: expected None: the period of compare is CompareOptions\.dt"):
        compare(arm, ["free"], SHORT, sim=SimOptions(dt=0.002))


def test_exudyn_runs_refuse_the_sensors_they_would_not_see(arm):
    # refused before any run (and before Exudyn is needed): the linear and the Exudyn runs would see
    # different sensors while the verdicts assume the given ones
    for plant in ({"plant": "exudyn"}, {"cross_plant": True}):
        opts = CompareOptions(duration=0.3, bound=False, offsets=False, **plant)
        with pytest.raises(ConfigError, match=r"^sim\.sensors = .*: expected its default on the Exudyn plant"):
            compare(arm, ["free"], opts, sim=SimOptions(sensors=preset("dynamic")))


def test_linear_runs_take_the_sensors(arm):
    res = compare(arm, ["free"], SHORT, sim=SimOptions(sensors=preset("dynamic")))
    assert res.results["free"].info["sensors"]["kind"] == "dynamic"
    plain = compare(arm, ["free"], SHORT)
    assert plain.results["free"].info["sensors"]["kind"] == "ideal"
