"""The figures (flexarm.plots): each returns a Figure with the artists an engineer looks for, on the paper
arm and on another; the Nyquist count agrees with python-control's; the commands write valid PNGs;
no library module imports pyplot."""

import json
import math
import subprocess
import sys
import types
import warnings

import numpy as np
import pytest
from matplotlib.figure import Figure

from flexarm.analysis import loop_analysis, nyquist_response
from flexarm.analysis.metrics import run_metrics
from flexarm.analysis.verdict import Verdict, run_verdict
from flexarm.beam import beam_modes, sensor_placement
from flexarm.cli import main
from flexarm.controllers.design import sample_plant
from flexarm.errors import ConfigError
from flexarm.experiments import run_case
from flexarm.plots import (action_window, arm_label, bode_plot, mode_shapes_plot, nyquist_plot, outcome, run_plot,
                           tip_overlay_plot)

PNG = b"\x89PNG\r\n\x1a\n"


def _valid_png(path):
    from matplotlib.image import imread

    assert path.read_bytes()[:8] == PNG
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 200
    # not a blank page: some pixels are dark (lines, text)
    assert np.mean(image[..., :3] < 0.5) > 0.005


def _title(fig) -> str:
    return fig._suptitle.get_text() if fig._suptitle is not None else ""


def _labels(ax) -> list[str]:
    return [h.get_label() for h in ax.get_legend_handles_labels()[0]] if ax.get_legend() is None else \
        [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.fixture(scope="module")
def runs(paper_ws, other_ws):
    return {("paper", "adrc_tuned"): run_case(paper_ws, "adrc_tuned", 12.0),
            ("paper", "pid_paper"): run_case(paper_ws, "pid_paper", 12.0),
            ("other", "adrc_tuned"): run_case(other_ws, "adrc_tuned", 12.0)}


# ----------------------------------------------------------------------------- runs


def test_a_settled_run_is_zoomed_to_its_settling_with_the_times_marked(runs, paper_arm):
    result = runs[("paper", "adrc_tuned")]
    m = run_metrics(result)
    assert math.isfinite(m.settle_1deg_s) and m.settle_1deg_s < 6.0
    fig = run_plot(result, arm=paper_arm, case="adrc_tuned")
    assert isinstance(fig, Figure) and fig.get_layout_engine() is not None  # constrained: no clipped labels
    axes = fig.axes
    assert len(axes) == 5
    tip, command, full = axes[2], axes[3], axes[4]
    lo, hi = command.get_xlim()
    assert lo == 0.0 and m.settle_1deg_s < hi <= m.settle_1deg_s + max(0.5 * m.settle_1deg_s, 1.0) + 1e-9
    assert hi < 0.7 * result.t[-1]
    assert full.get_xlim()[1] == pytest.approx(result.t[-1])
    labels = _labels(tip)
    assert f"below 1 deg after {m.settle_1deg_s:.3g} s" in labels
    assert f"below 3 deg after {m.settle_3deg_s:.3g} s" in labels
    # the settling lines sit at the settling times
    xs = sorted({line.get_xdata()[0] for line in tip.lines if line.get_linestyle() == "-."})
    assert xs == pytest.approx(sorted([m.settle_3deg_s, m.settle_1deg_s]))
    title = _title(fig)
    assert "paper arm" in title and "adrc_tuned" in title and "settled" in title
    assert any("settled: below 1 deg" in t.get_text() for t in tip.texts)
    # the limits of the command are drawn at +-u_limit
    assert {round(abs(line.get_ydata()[0]), 9) for line in command.lines[1:3]} == {round(result.u_limit, 9)}
    assert "[deg]" in axes[0].get_ylabel() and "[N m]" in command.get_ylabel()


def test_a_diverged_run_is_labelled_and_ends_at_its_divergence(runs, paper_arm):
    result = runs[("paper", "pid_paper")]
    assert result.diverged
    fig = run_plot(result, arm=paper_arm)
    title = _title(fig)
    assert "diverged at" in title and "pid_paper" in title and result.diverged_signal in title
    tip = fig.axes[2]
    assert any(t.get_text().startswith("diverged at") for t in tip.texts)
    assert any(line.get_xdata()[0] == pytest.approx(result.diverged_time) for line in tip.lines[1:])
    assert fig.axes[3].get_xlim()[1] < 1.3 * result.diverged_time + 1.0
    assert outcome(result).verdict == "diverged"


def test_a_run_on_another_arm_names_that_arm(runs, other_arm):
    result = runs[("other", "adrc_tuned")]
    fig = run_plot(result, arm=other_arm, case="adrc_tuned")
    title = _title(fig)
    assert "test arm: 3.6 m, 0.3 kg" in title and "3.6 m beam" in title and "tip 0.3 kg" in title and "40 deg" in title
    assert "paper" not in title
    assert fig.axes[3].get_xlim()[1] == pytest.approx(action_window(result))


def test_the_verdict_given_is_the_one_drawn(runs):
    result = runs[("paper", "adrc_tuned")]
    m = run_metrics(result)
    cycle = Verdict("limit cycle", "the command at the limit 80 % of the tail", 0.8)
    o = outcome(result, m, cycle)
    assert o.verdict == "limit cycle" and o.text() == "limit cycle (at the limit 80 % of the last tenth)"
    fig = run_plot(result, metrics=m, verdict=cycle, case="x")
    assert "limit cycle" in _title(fig)
    assert any("the command at the limit 80 % of the tail" in t.get_text() for t in fig.axes[2].texts)
    assert fig.axes[3].get_xlim()[1] == pytest.approx(result.t[-1])  # not settled: the whole run
    assert outcome(result, m).verdict == run_verdict(result, None, m).outcome == "settled"


def test_an_electric_cylinders_command_is_its_duty(runs):
    import dataclasses

    result = runs[("paper", "adrc_tuned")]
    duty = np.clip(result["u"] / result.u_limit, -1.0, 1.0)
    driven = dataclasses.replace(result, root="drive", signals={**result.signals, "duty": duty})
    command = run_plot(driven).axes[3]
    assert command.get_ylabel() == "motor duty\n[-]"
    assert np.array_equal(command.lines[0].get_ydata(), duty[: len(command.lines[0].get_ydata())])
    assert {abs(line.get_ydata()[0]) for line in command.lines[1:3]} == {1.0}


def test_run_plot_draws_on_the_callers_axes(runs):
    fig = Figure()
    axes = fig.subplots(4, 1)
    assert run_plot(runs[("paper", "adrc_tuned")], axes) is fig
    assert all(a.lines for a in axes)
    with pytest.raises(ConfigError, match="ax"):
        run_plot(runs[("paper", "adrc_tuned")], fig.subplots(2, 1))


def test_tip_overlay_labels_every_run_with_its_verdict(runs, paper_arm):
    results = {"adrc_tuned": runs[("paper", "adrc_tuned")], "pid_paper": runs[("paper", "pid_paper")]}
    fig = tip_overlay_plot(results, arm=paper_arm)
    zoom, full = fig.axes
    labels = _labels(zoom)
    assert labels[0].startswith("adrc_tuned: settled") and labels[1].startswith("pid_paper: diverged at")
    s1 = run_metrics(results["adrc_tuned"]).settle_1deg_s
    assert any(line.get_marker() == "v" and line.get_xdata()[0] == pytest.approx(s1) for line in zoom.lines)
    assert zoom.get_xlim()[1] == pytest.approx(action_window(results["adrc_tuned"]))
    assert full.get_xlim()[1] == pytest.approx(12.0)
    assert "paper arm" in _title(fig)
    # no controlled run settles: the window ends shortly after the divergences, not at the runs' end
    only = tip_overlay_plot({"pid_paper": results["pid_paper"]})
    end = only.axes[0].get_xlim()[1]
    assert end == pytest.approx(action_window(results["pid_paper"])) and end < 0.5 * 12.0


def test_tip_overlay_on_another_arm(runs, other_arm):
    result = runs[("other", "adrc_tuned")]
    fig = tip_overlay_plot({"adrc_tuned": result}, arm=other_arm)
    assert "test arm: 3.6 m, 0.3 kg" in _title(fig) and "paper" not in _title(fig)
    assert _labels(fig.axes[0])[0].startswith(f"adrc_tuned: {outcome(result).verdict}")


# ----------------------------------------------------------------------------- loops


@pytest.mark.parametrize("which", ["paper", "other"])
def test_bode_is_in_rad_per_s_with_margins_marked_and_the_phase_in_one_turn(which, paper_ws, other_ws):
    ws = paper_ws if which == "paper" else other_ws
    an = loop_analysis(ws.fit.linear, ws.controller("adrc_tuned"), points=2000)
    fig = bode_plot(an, arm=ws.arm, case="adrc_tuned")
    mag, phase = fig.axes
    assert "rad/s" in phase.get_xlabel() and "Hz" not in phase.get_xlabel()
    assert phase.get_xlim()[1] == pytest.approx(math.pi / an.dt)
    y = phase.lines[0].get_ydata()
    assert np.nanmin(y) >= -360.0 and np.nanmax(y) < 0.0 and phase.get_ylim() == (-360.0, 0.0)
    labels = _labels(mag) + _labels(phase)
    assert f"gain crossover {an.gain_crossover:.4g} rad/s" in labels
    assert f"phase crossover {an.phase_crossover:.4g} rad/s" in labels
    assert f"phase margin {an.phase_margin_deg:.3g} deg" in labels and f"gain margin {an.gain_margin_db:.3g} dB" in labels
    # the phase-margin marker sits at -180 + PM at the gain crossover, and that is the loop's phase there
    (marker,) = [line for line in phase.lines if line.get_marker() == "o"]
    assert marker.get_xdata()[0] == pytest.approx(an.gain_crossover)
    _, L = (an.omega, an.loop)
    ph = np.remainder(np.degrees(np.angle(np.interp(an.gain_crossover, an.omega, L.real)
                                          + 1j * np.interp(an.gain_crossover, an.omega, L.imag))), 360.0) - 360.0
    assert marker.get_ydata()[0] == pytest.approx(ph, abs=1.0)
    title = _title(fig)
    assert "adrc_tuned" in title and arm_label(ws.arm).split(" (")[0] in title


def _python_control_count(model, controller):
    import control as ct

    plant = sample_plant(model, controller.dt)
    G = ct.ss(plant.Phi, plant.Gam[:, None], plant.Cy, np.zeros((3, 1)), plant.dt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # python-control's default grid (1000 points) miscounts the paper PID's loop (two closed-loop
        # poles within 1e-4 of z = 1): 20000 points
        return int(ct.nyquist_response(-(controller.linear_system() * G), omega_num=20000).count)


@pytest.mark.parametrize("which,cases", [
    ("paper", ("pid_paper", "adrc_paper", "pid_tuned", "adrc_tuned", "lqg_tuned", "lqr")),
    ("other", ("pid_paper", "adrc_paper", "adrc_tuned", "lqr")),
])
def test_nyquist_count_agrees_with_python_control_and_the_closed_loop_poles(which, cases, paper_ws, other_ws):
    ws = paper_ws if which == "paper" else other_ws
    for case in cases:
        c = ws.controller(case)
        ny = nyquist_response(ws.fit.linear, c)
        an = loop_analysis(ws.fit.linear, c, points=500)
        assert ny.open_loop_unstable >= 1, case  # the torque-driven arm falls over without control
        assert ny.encirclements == _python_control_count(ws.fit.linear, c), case
        assert ny.consistent, case
        assert (ny.closed_loop_unstable == 0) == an.stable, case


def test_nyquist_plot_states_the_count_in_its_title(paper_ws, other_ws):
    for ws, case in ((paper_ws, "adrc_tuned"), (paper_ws, "pid_paper"), (other_ws, "adrc_tuned")):
        ny = nyquist_response(ws.fit.linear, ws.controller(case))
        fig = nyquist_plot(ny, arm=ws.arm, case=case)
        title = _title(fig).replace("\n", " ")
        assert f"N = {ny.encirclements} clockwise" in title and f"P = {ny.open_loop_unstable} open-loop" in title
        assert ("closed loop stable" in title) == (ny.closed_loop_unstable == 0)
        assert case in title
        (ax,) = fig.axes
        assert "-1" in _labels(ax)
        minus_one = [line for line in ax.lines if line.get_label() == "-1"][0]
        assert (minus_one.get_xdata()[0], minus_one.get_ydata()[0]) == (-1.0, 0.0)


def test_nyquist_marks_the_gain_window_where_the_curve_crosses_the_negative_real_axis(paper_ws):
    """The actuator-gain window (found from the closed-loop poles) is where the curve, scaled by the
    gain, passes -1: its edges are the crossings' labels."""
    c = paper_ws.controller("adrc_paper")
    lo, hi = loop_analysis(paper_ws.fit.linear, c, points=500).gain_window
    assert 0.1 < lo < 1.0 < hi < 10.0
    fig = nyquist_plot(nyquist_response(paper_ws.fit.linear, c))
    texts = {t.get_text() for t in fig.axes[0].texts}
    assert {f"x{lo:.3g}", f"x{hi:.3g}"} <= texts


def test_nyquist_count_on_a_loop_known_by_hand():
    """An unstable plant q'' + 3 q' - a q = u (three equal outputs q) held by a proportional gain
    u = -k q: stable for k > a with one counter-clockwise encirclement (N = -1, P = 1), unstable for
    k < a with none (Z = 1)."""
    from flexarm.linear import LinearModel

    a = 2.0
    model = LinearModel(np.eye(1), np.array([[3.0]]), np.array([[-a]]), np.ones(1), np.ones((3, 1)))

    class Static:
        def __init__(self, k):
            self.dt, self.k = 0.01, k

        def discrete_matrices(self):
            return types.SimpleNamespace(Ac=np.zeros((1, 1)), Bu=np.zeros(1), Cc=np.zeros(1), By=np.zeros((1, 3)),
                                         Dy=np.array([-self.k / 3, -self.k / 3, -self.k / 3]))

    ny = nyquist_response(model, Static(10.0))
    assert (ny.encirclements, ny.open_loop_unstable, ny.closed_loop_unstable) == (-1, 1, 0)
    ny = nyquist_response(model, Static(1.0))
    assert (ny.encirclements, ny.open_loop_unstable, ny.closed_loop_unstable) == (0, 1, 1)


# ----------------------------------------------------------------------------- modes


@pytest.mark.parametrize("which", ["paper", "other"])
def test_mode_shapes_mark_the_sensor_places(which, paper_arm, other_arm):
    arm = paper_arm if which == "paper" else other_arm
    modes = beam_modes(arm, 3)
    place = sensor_placement(modes)
    fig = mode_shapes_plot(modes, place, arm=arm)
    shapes, slopes = fig.axes
    drawn = [line for line in shapes.lines if len(line.get_xdata()) > 2]
    assert len(drawn) == 3
    assert [line.get_label() for line in drawn] == [f"mode {n}: {modes.omega[n - 1]:.4g} rad/s "
                                                    f"({modes.freq_hz[n - 1]:.3g} Hz)" for n in (1, 2, 3)]
    for line in drawn:
        assert line.get_ydata()[-1] == pytest.approx(1.0)  # phi_n(L) = 1
    vertical = sorted({line.get_xdata()[0] for line in shapes.lines if len(line.get_xdata()) == 2
                       and line.get_xdata()[0] == line.get_xdata()[1]})
    assert vertical == pytest.approx(sorted([place.A1, place.A2, place.tip]))
    names = [t.get_text() for t in shapes.texts]
    assert names == ["A1 (hinge)", "A2 (sensor 2)", "tip (sensor 3)"]
    # the sensors' markers on the slope panel are the mode slopes at A2 and the tip
    markers = [line for line in slopes.lines if line.get_marker() == "o"]
    assert markers[1].get_ydata() == pytest.approx(modes.slope(2, np.array([place.A2, place.tip])) * modes.length)
    assert abs(modes.slope(2, np.array([place.A1]))[0]) < 1e-6  # A1 where mode 2 is flat
    title = _title(fig)
    assert arm_label(arm) in title
    one = Figure().subplots()
    assert mode_shapes_plot(modes, place, one) is one.figure


# ----------------------------------------------------------------------------- the commands


@pytest.mark.slow
def test_the_commands_write_valid_pngs(tmp_path, capsys):
    out = tmp_path / "modes"
    assert main(["modes", "--out", str(out)]) == 0
    _valid_png(out / "modes.png")
    out = tmp_path / "sim"
    assert main(["simulate", "--controller", "pid_paper", "--duration", "4", "--out", str(out)]) == 3  # diverged
    _valid_png(out / "run.png")
    out = tmp_path / "cmp"
    capsys.readouterr()
    assert main(["compare", "--duration", "4", "--no-bound", "--quiet", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for name in data["cases"]:
        _valid_png(out / f"case_{name}.png")
    _valid_png(out / "tip_overlay.png")
    out = tmp_path / "design"
    assert main(["design", "--controller", "adrc_tuned", "--out", str(out)]) == 0
    _valid_png(out / "bode_adrc_tuned.png")
    _valid_png(out / "nyquist_adrc_tuned.png")


def test_modes_out_on_another_arm_file(tmp_path, capsys):
    from flexarm.arm import default_arm_text

    text = default_arm_text().replace("length = 4.2", "length = 3.1")
    assert "length = 3.1" in text
    path = tmp_path / "short_boom.toml"
    path.write_text(text)
    out = tmp_path / "m"
    assert main(["modes", str(path), "--out", str(out)]) == 0
    _valid_png(out / "modes.png")
    assert main(["modes", "--out", str(path)]) == 2  # a file, not a folder: before any work
    assert "--out" in capsys.readouterr().err


def test_no_library_module_imports_pyplot_or_picks_a_backend():
    """Importing every module of flexarm loads no matplotlib, and drawing every figure loads no pyplot."""
    code = (
        "import pkgutil, importlib, sys, flexarm\n"
        "for m in pkgutil.walk_packages(flexarm.__path__, 'flexarm.'):\n"
        "    if m.name.endswith('__main__'):\n"
        "        continue\n"
        "    try:\n"
        "        importlib.import_module(m.name)\n"
        "    except ImportError:\n"
        "        pass\n"
        "print(sorted(k for k in sys.modules if k.split('.')[0] == 'matplotlib'))\n"
        "from flexarm.arm import default_arm\n"
        "from flexarm.beam import beam_modes, sensor_placement\n"
        "from flexarm.plots import mode_shapes_plot\n"
        "modes = beam_modes(default_arm(), 3)\n"
        "mode_shapes_plot(modes, sensor_placement(modes)).savefig(sys.argv[1])\n"
        "print('matplotlib.pyplot' in sys.modules)\n"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        done = subprocess.run([sys.executable, "-c", code, f"{tmp}/m.png"], capture_output=True, text=True,
                              check=True, env={"PATH": "", "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": ""})
    loaded, pyplot = done.stdout.strip().splitlines()[-2:]
    assert loaded == "[]" and pyplot == "False"


def test_only_the_cli_picks_a_matplotlib_backend():
    import re
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "src" / "flexarm"
    pattern = re.compile(r"^\s*(import matplotlib\.pyplot|from matplotlib import pyplot|matplotlib\.use\()", re.M)
    offenders = [str(p.relative_to(src)) for p in src.rglob("*.py") if pattern.search(p.read_text())]
    assert offenders == ["cli/_figures.py"]


def test_the_stabilisation_diagram_marks_the_picked_modes(tmp_path, other_arm):
    from flexarm.identify import identify, read_log, synthetic_log
    from flexarm.identify.plots import stabilisation_plot

    path = tmp_path / "decay.csv"
    synthetic_log(other_arm, 30.0, 20.0, noise_deg=0.05, seed=3).to_csv(path)
    result = identify(read_log(path), other_arm)
    fig = stabilisation_plot(result.identification, arm=other_arm)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    picked = sorted(line.get_xdata()[0] for line in ax.lines if line.get_color() == "C3")
    assert picked == pytest.approx(sorted(m.frequency for m in result.identification.modes))
    assert "test arm: 3.6 m, 0.3 kg" in ax.get_title() and "decay.csv" in ax.get_title()
