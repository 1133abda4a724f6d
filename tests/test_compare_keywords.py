"""compare(**run): a wrong keyword names where it belongs; the Exudyn runs refuse sensors they would ignore."""

import pytest

import flexarm
from flexarm.errors import ConfigError
from flexarm.experiments import CompareOptions, compare
from flexarm.plant.sensors import preset

SHORT = CompareOptions(duration=0.3, bound=False, offsets=False)


@pytest.fixture(scope="module")
def arm():
    return flexarm.default_arm().with_tip_mass(0.2)


def test_compare_options_keyword_is_refused_with_its_place(arm):
    with pytest.raises(ConfigError, match=r"^duration = 3\.0: expected a field of CompareOptions"):
        flexarm.compare(arm, duration=3.0)
    with pytest.raises(ConfigError, match=r"^dt = 0\.002: expected a field of CompareOptions"):
        compare(arm, ["free"], SHORT, dt=0.002)


def test_unknown_keyword_lists_the_sim_options(arm):
    with pytest.raises(ConfigError, match=r"^sensor = 'dynamic': expected a keyword of compare: a field of SimOptions "
                                          r"\(actuator, .*sensors\)"):
        compare(arm, ["free"], SHORT, sensor="dynamic")


def test_exudyn_runs_refuse_the_sensors_they_would_not_see(arm):
    # refused before any run (and before Exudyn is needed): the linear and the Exudyn runs would see
    # different sensors while the verdicts assume the given ones
    for plant in ({"plant": "exudyn"}, {"cross_plant": True}):
        opts = CompareOptions(duration=0.3, bound=False, offsets=False, **plant)
        with pytest.raises(ConfigError, match=r"^sensors = .*: expected no SimOptions field on the Exudyn plant"):
            compare(arm, ["free"], opts, sensors=preset("dynamic"))


def test_linear_runs_still_take_the_sensors(arm):
    res = compare(arm, ["free"], SHORT, sensors=preset("dynamic"))
    assert res.results["free"].info["sensors"]["kind"] == "dynamic"
