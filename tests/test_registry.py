"""The controller registry: one table of cases, one checked spec per design, one gains-file format.

What is checked: every reader of the table sees the same cases (the command line's choices, the
gains-file loader, the tuner, the experiment); a gains file is checked against the specs with the
same limits as the command-line options, and every bad file gives one ConfigError naming the file,
the table, the key, the value and what was expected (never another exception); the experiment
runs on an arm that is not the paper's.
"""

import math
import string

import numpy as np
import pytest

from flexarm.cli import main
from flexarm.controllers.gains_file import gains_text, load_gains, parse_gains
from flexarm.controllers.registry import CASES, SEARCHES, SHORT_NAMES, case_names, resolve_case, table_spec
from flexarm.controllers.specs import SPEC_TYPES, ControllerSpec, FlatADRCSpec, FreeSpec, LQGSpec, PIDSpec
from flexarm.errors import ConfigError

PACKAGED = load_gains()


def test_every_case_has_a_spec_with_the_packaged_gains(paper_ws):
    assert paper_ws.cases() == case_names() == tuple(CASES)
    for name in CASES:
        spec = paper_ws.spec(name)
        assert isinstance(spec, ControllerSpec)
        assert type(spec) in CASES[name].tables or CASES[name].builtin is not None
        assert (paper_ws.controller(spec) is None) == isinstance(spec, FreeSpec)
    assert resolve_case("adrc").name == "adrc_paper" and set(SHORT_NAMES.values()) <= set(CASES)


def test_the_command_line_reads_the_registry():
    """Every --controller choice list is the registry's, the tuner's searches its SEARCHES."""
    import argparse

    from flexarm.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    choices = {cmd: next(a for a in p._actions if a.dest == "controller").choices
               for cmd, p in sub.choices.items() if any(a.dest == "controller" for a in p._actions)}
    assert set(choices["simulate"]) == set(CASES) | set(SHORT_NAMES)
    assert set(choices["design"]) == set(choices["export"]) == (set(CASES) - {"free"}) | {"pid", "adrc"}
    assert list(choices["tune"]) == list(SEARCHES)
    assert {c.search for c in CASES.values() if c.search} == set(SEARCHES)


def test_the_gains_file_holds_a_table_for_each_case_that_takes_one():
    assert set(PACKAGED.specs) == {n for n, c in CASES.items() if c.tables and c.builtin is None}
    for name, spec in PACKAGED.specs.items():
        assert table_spec(name, spec.to_table()) == spec
    with pytest.raises(ConfigError, match="case lqr takes|no table"):
        table_spec("free", {})


def test_a_spec_checks_every_field_when_it_is_built():
    assert FlatADRCSpec(omega_o=1, omega_c=2).omega_o == 1.0  # whole numbers are numbers
    assert LQGSpec(modes=4.0).modes == 4
    for kwargs, match in (({"omega_o": 0.0, "omega_c": 1.0}, "omega_o = 0.0: expected a finite gain > 0 rad/s"),
                          ({"omega_o": 1.0, "omega_c": "2"}, "omega_c = '2': expected a finite gain"),
                          ({"omega_o": 1.0, "omega_c": 1.0, "order": 3}, "order = 3: expected one of 2, 4, 6"),
                          ({"omega_o": 1.0, "omega_c": 1.0, "order": True}, "order = True"),
                          ({"omega_o": 1.0, "omega_c": 1.0, "dt": 0.5}, r"dt = 0.5: expected a finite sample period "
                                                                         r"in \[1e-05, 0.1\] s"),
                          ({"omega_o": 1.0, "omega_c": 1.0, "flex_zeta": 0.3}, "flex_zeta = 0.3: expected no value "
                                                                                "with order 2"),
                          ({"omega_o": math.nan, "omega_c": 1.0}, "omega_o = nan"),
                          ({"omega_o": 1.0, "omega_c": 1.0, "design_fit": "nope"}, "design_fit = 'nope': expected one "
                                                                                   'of "static-w1"')):
        with pytest.raises(ConfigError, match=match):
            FlatADRCSpec(**kwargs)
    with pytest.raises(TypeError):
        PIDSpec(kp=1.0, ki=1.0, kd=1.0)  # tf is required


GOOD = "[pid_tuned]\nkp = 60.0\nki = 1.0\nkd = 20.0\ntf = 2.0\n"

#: (file text, what the one line must say)
BAD_FILES = [
    ('[pid_tuned]\nkp = "8"\nki = 1.0\nkd = 20.0\ntf = 2.0\n', "[pid_tuned].kp = '8': expected a finite gain >= 0"),
    ("pid_tuned = 5\n", "[pid_tuned] = 5: expected a table"),
    (GOOD + 'dt = "fast"\n', "[pid_tuned].dt = 'fast': expected a finite sample period"),
    (GOOD + "dt = 0.5\n", "[pid_tuned].dt = 0.5: expected a finite sample period in [1e-05, 0.1] s"),
    ("[lqg_tuned]\nr = [1.0]\n", "[lqg_tuned].r = [1.0]: expected a finite number > 0"),
    (GOOD.replace("kd", "kdd"), "[pid_tuned].kdd = 20.0: expected one of the keys"),
    (GOOD.replace("pid_tuned", "pid_tunned"), "[pid_tunned] = "),
    ("[adrc_tuned]\nstructure = \"chain\"\nomega_o = 1.0\nomega_c = 1.0\n", "[adrc_tuned].structure = 'chain'"),
    ("[adrc_tuned]\nomega_o = 1.0\n", "[adrc_tuned].omega_c = None: expected a value"),
    ("[adrc_tuned]\nomega_o = 1.0\nomega_c = 1.0\norder = 4.5\n", "[adrc_tuned].order = 4.5"),
    ("[adrc_tuned]\nstructure = \"model\"\nsigma_d = -1.0\n", "[adrc_tuned].sigma_d = -1.0: expected a finite"),
    ("[adrc_tuned]\nomega_o = nan\nomega_c = 1.0\n", "[adrc_tuned].omega_o = nan"),
    ("[adrc_tuned]\nomega_o = inf\nomega_c = 1.0\n", "[adrc_tuned].omega_o = inf"),
    ("[lqi_tuned]\nq_int = 5.0\ndesign_fit = \"nope\"\n", "[lqi_tuned].design_fit = 'nope'"),
    ("[lqi_tuned]\nq_int = 5.0\ndesign_tip_mass = -0.1\n", "[lqi_tuned].design_tip_mass = -0.1"),
    (GOOD + "result = 3\n", "[pid_tuned].result = 3: expected a table"),
    ("[pid_tuned\nkp = 1\n", "expected a valid TOML gains file"),
]


@pytest.mark.parametrize("text,message", BAD_FILES)
def test_a_bad_gains_file_is_one_config_error(tmp_path, text, message):
    path = tmp_path / "gains.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_gains(path, "--gains")
    line = str(err.value)
    assert message in line and "\n" not in line
    assert line.startswith(str(path)) or line.startswith("--gains")


def test_misspellings_name_the_closest_key_and_table(tmp_path):
    path = tmp_path / "gains.toml"
    path.write_text(GOOD.replace("kd", "kdd"))
    with pytest.raises(ConfigError, match="did you mean kd?"):
        load_gains(path)
    path.write_text(GOOD.replace("pid_tuned", "pid_tunned"))
    with pytest.raises(ConfigError, match="did you mean pid_tuned?"):
        load_gains(path)


def test_a_folder_a_missing_or_unreadable_file_as_gains(tmp_path):
    with pytest.raises(ConfigError, match="--gains = .*: expected a gains file \\(TOML\\), not a folder"):
        load_gains(tmp_path, "--gains")
    with pytest.raises(ConfigError, match="expected an existing gains file"):
        load_gains(tmp_path / "nope.toml", "--gains")
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ConfigError, match="expected a readable UTF-8 gains file"):
        load_gains(tmp_path / "bin.toml", "--gains")


@pytest.mark.parametrize("argv", [["simulate", "--controller", "pid_tuned"], ["compare", "--quiet"],
                                  ["design"], ["export", "--controller", "pid_tuned"]])
def test_the_commands_refuse_a_bad_gains_file_in_one_line(tmp_path, capsys, argv):
    path = tmp_path / "gains.toml"
    path.write_text(GOOD + "dt = 0.5\n")
    assert main(argv + ["--gains", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and "dt = 0.5" in err and "Traceback" not in err
    assert main(argv + ["--gains", str(tmp_path)]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_the_gain_options_and_the_tables_share_their_limits(capsys):
    """--dt, --order, --tf on the command line are refused where the same value in a table is."""
    for option, value, key in (("--dt", "0.5", "dt"), ("--tf", "0", "tf"), ("--kp", "-1", "kp")):
        assert main(["simulate", "--controller", "pid", option, value, "--duration", "1"]) == 2
        cli = capsys.readouterr().err
        with pytest.raises(ConfigError) as err:
            parse_gains({"pid_tuned": {**{"kp": 60.0, "ki": 1.0, "kd": 20.0, "tf": 2.0}, key: float(value)}})
        assert cli.split(": expected ")[1].strip() == err.value.expected, option


def test_random_values_in_the_packaged_file_give_a_spec_or_a_config_error():
    """Every key of every packaged table replaced by values of every type: the loader returns a
    checked spec or raises ConfigError, nothing else (a seeded fuzz of the file format)."""
    rng = np.random.default_rng(19)
    doc = {name: spec.to_table() for name, spec in PACKAGED.specs.items()}
    values = ["8", "", [1.0], [], {}, True, None, math.nan, math.inf, -math.inf, -1.0, 0.0, 0, 1e300, 2, 4, 0.5,
              1e-6, "flat", "model", "static-w1", "".join(rng.choice(list(string.ascii_letters), 12))]
    outcomes = {"spec": 0, "error": 0}
    for name, table in doc.items():
        for key in list(table) + ["kpp", "omega", "result"]:
            for value in values:
                bad = {**table, key: value}
                if value is None:
                    bad.pop(key)
                try:
                    spec = parse_gains({name: bad}).spec(name)
                except ConfigError as exc:
                    assert "\n" not in str(exc) and name in str(exc)
                    outcomes["error"] += 1
                else:
                    assert type(spec) in CASES[name].tables
                    outcomes["spec"] += 1
    assert outcomes["spec"] > 50 and outcomes["error"] > 500


def test_tables_round_trip_through_text(tmp_path):
    text = gains_text(PACKAGED, "header")
    path = tmp_path / "g.toml"
    path.write_text(text)
    assert dict(load_gains(path).specs) == dict(PACKAGED.specs)
    assert all(type(s) in SPEC_TYPES for s in PACKAGED.specs.values())


def test_the_experiment_on_an_arm_that_is_not_the_papers(other_ws):
    """Every case on a 3.6 m arm with 0.3 kg at the tip at 40 deg and 500 Hz sensors: the workspace
    builds its own fit, test arms and impact; the packaged gains run (said aloud by compare)."""
    from flexarm.experiments import CompareOptions, compare

    res = compare(other_ws, options=CompareOptions(duration=8.0, bound=False))
    assert res.cases == other_ws.cases()
    assert other_ws.impact.position == pytest.approx(0.5 * 3.6)
    assert res.results["free"].dt == pytest.approx(1 / 500.0)  # the arm's own rate where no table says
    assert res.results["pid_tuned"].dt == PACKAGED.spec("pid_tuned").dt
    assert res.metrics["free"].peak_tip_deg == pytest.approx(9.0, rel=0.02)  # the impact is sized for this arm
    for name in res.cases:
        m = res.metrics[name]
        assert m.stable or name == "pid_paper", name
        assert math.isfinite(m.peak_tip_deg) or m.diverged
    assert res.offsets["adrc_paper"].root_deg == pytest.approx(0.0, abs=1e-9)
    fit = other_ws.fit
    assert fit.model.lengths[1] + fit.model.lengths[2] == pytest.approx(3.6)


def test_the_subcommands_build_their_parsers_without_the_numerical_stack():
    """Every subcommand's module and parser (its choices read from the registry) load without scipy,
    sympy, numba, matplotlib or python-control: those are imported by ``run`` alone."""
    import subprocess
    import sys

    code = ("import sys, flexarm.cli; flexarm.cli.build_parser(); "
            "print(sorted(m for m in ('scipy', 'sympy', 'numba', 'matplotlib', 'control', 'flexarm.experiments', "
            "'flexarm.equivalent', 'flexarm.controllers.adrc') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_packaged_pid_is_a_local_optimum_of_its_criterion(paper_ws):
    """[pid_tuned] was produced by design_pid_tuned on the built-in arm at 1 ms (its result table says
    so): the slowest closed-loop pole of the design model, worst over actuator gains 0.7, 1, 1.4.
    That criterion, written out here, is no better at any +-2 % step of one gain than at the
    packaged gains (the search itself is not re-run: nothing searches at run time)."""
    from flexarm.controllers import (TUNED_PID_ZETA, PIDGains, closed_loop_poles, design_pid, sample_plant,
                                     with_modal_damping)
    from flexarm.controllers.design import TUNING_GAIN_BAND

    spec = PACKAGED.spec("pid_tuned")
    assert spec.dt == 0.001 and "design_pid_tuned" in PACKAGED.results["pid_tuned"]["produced_by"]
    model, flat = paper_ws.fit.linear, paper_ws.flat
    model = model if np.any(model.C != 0) else with_modal_damping(model, TUNED_PID_ZETA)  # its design model
    plant = sample_plant(model, spec.dt)

    def slowest(kp, ki, kd, tf):
        m = design_pid(flat, PIDGains(kp, ki, kd, tf), spec.dt).discrete_matrices()
        return max(np.max(np.log(np.abs(closed_loop_poles(plant, m, g)))) / spec.dt for g in TUNING_GAIN_BAND)

    gains = np.array([spec.kp, spec.ki, spec.kd, spec.tf])
    best = slowest(*gains)
    assert best < 0  # stable at every gain of the band
    for i in range(4):
        for f in (0.98, 1.02):
            g = gains.copy()
            g[i] *= f
            assert slowest(*g) >= best - 1e-9, (i, f)


def test_the_equivalent_help_lists_the_fit_methods():
    """``flexarm equivalent --method`` is checked by ``run`` (the parser loads no fit code); its help
    names exactly the package's methods, the default first."""
    from flexarm.cli.equivalent import METHOD_HELP
    from flexarm.equivalent import DEFAULT_METHOD, METHODS

    names = [m.split()[0] for m in METHOD_HELP.split(", ")]
    assert sorted(names) == sorted(METHODS) and names[0] == DEFAULT_METHOD and "(default)" in METHOD_HELP
