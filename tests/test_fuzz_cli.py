"""Fuzzed arm files and options: never a traceback, every error one line naming its field or option;
a user whose home is not writable runs every command.

The mutations are the kinds a new user's files and fingers make: values scaled by a unit factor,
zero, negative, 1e300, denormals, integers beyond the float range, NaN and inf, strings, booleans,
arrays and tables where a number belongs, missing keys, misspelt keys.
"""

import contextlib
import copy
import io
import os
import random
import signal
import subprocess
import sys
import tomllib

import pytest

from flexarm.arm import SCHEMA, default_arm_text, parse_arm
from flexarm.cli import EXIT_CODES, build_parser, main
from flexarm.errors import ConfigError

BASE = tomllib.loads(default_arm_text())
POOL = [0, 0.0, -1.0, 1e300, -1e300, 1e-300, 5e-324, 2**70, 10**400, -(10**30), float("nan"), float("inf"), "x", "",
        True, [1.0], {"a": 1}, 1e9, 1e-9, "mm", 3, 400, 10**20]
FACTORS = [1e3, 1e-3, 1e9, 1e-9, 1e6, 0.01, 100.0, 57.3, 1 / 57.3]
FIELDS = {f"[{t}]" for t in SCHEMA} | {f"{t}.{k}" for t, rules in SCHEMA.items() for k in rules} | {"beam"}


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v == float("inf") else "-inf" if v == float("-inf") else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"


def _dump(doc: dict) -> str:
    lines = []
    for table, body in doc.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in body.items() if not (table == "beam" and k == "section")]
        if table == "beam" and isinstance(body.get("section"), dict):
            lines.append("[beam.section]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in body["section"].items()]
    return "\n".join(lines) + "\n"


def mutated_arm(rng: random.Random) -> tuple[str, set]:
    """An arm file with 1-3 mutations, and the keys it misspelt (an error may name those)."""
    doc, extra = copy.deepcopy(BASE), set()
    for _ in range(rng.randint(1, 3)):
        path = rng.choice(list(SCHEMA))
        node = doc
        for part in path.split("."):
            node = node.setdefault(part, {})
        key = rng.choice(list(SCHEMA[path]))
        r = rng.random()
        if r < 0.35 and isinstance(node.get(key), float):
            node[key] = node[key] * rng.choice(FACTORS)
        elif r < 0.85:
            node[key] = rng.choice(POOL)
        elif r < 0.92:
            node.pop(key, None)
        else:
            wrong = key + rng.choice(["x", "_rad", "s"])
            node[wrong] = 1.0
            extra.add(f"{path}.{wrong}")
    return _dump(doc), extra


def _field(message: str) -> str:
    return message.split(" = ")[0]


def test_the_mutator_round_trips_the_paper_arm():
    assert parse_arm(_dump(BASE)) == parse_arm(default_arm_text())


def test_1500_fuzzed_arm_files_parse_or_name_their_field():
    rng = random.Random(19)
    outcomes = {"ok": 0, "error": 0}
    for _ in range(1500):
        text, extra = mutated_arm(rng)
        try:
            parse_arm(text)
            outcomes["ok"] += 1
        except ConfigError as exc:  # anything else fails the test with its traceback
            outcomes["error"] += 1
            message = str(exc)
            assert "\n" not in message and len(message) < 500, message
            assert _field(message) in FIELDS | extra, message
    assert outcomes["ok"] > 100 and outcomes["error"] > 1000  # both kinds exercised


def _quiet_main(argv, timeout=30):
    """``main(argv)`` with its output captured and an alarm (a run past ``timeout`` s is interrupted)."""
    err, out = io.StringIO(), io.StringIO()

    def alarm(*_):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(timeout)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            code = main(argv)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    lines = [ln for ln in err.getvalue().splitlines() if not ln.startswith(("flexarm: assumed", "WARNING"))]
    return code, out.getvalue(), lines


def _check_outcome(code, lines, argv):
    assert code in EXIT_CODES, (code, argv, lines)
    assert code != 70, (argv, lines)  # an internal error: a bug
    assert not any("Traceback" in ln for ln in lines), (argv, lines)
    if code == 2:
        assert len(lines) == 1 and "error:" in lines[0] and len(lines[0]) < 600, (argv, lines)


@pytest.mark.slow
def test_fuzzed_arm_files_through_the_commands(tmp_path):
    """The mutated files that parse, through modes, equivalent and a short simulate: exit 0, 2 or 3."""
    rng = random.Random(5)
    path = tmp_path / "arm.toml"
    ran = 0
    while ran < 10:
        text, _ = mutated_arm(rng)
        try:
            parse_arm(text)
        except ConfigError:
            continue
        path.write_text(text)
        for argv in (["modes", str(path), "--json"], ["equivalent", str(path), "--json"],
                     ["simulate", str(path), "--duration", "1", "--json"]):
            code, _, lines = _quiet_main(argv)
            _check_outcome(code, lines, argv)
        ran += 1


VALUES = ["", "0", "-1", "1", "2", "1e308", "-1e308", "nan", "inf", "-inf", "1e-320", "abc", "99999999999999999999",
          "0.5", "1e-5", "3", "x" * 5000, "-", "1,2", "a=b", "beam.length=1e300"]
#: Options that make a valid run short.
FAST = {"simulate": ["--duration", "0.5"], "compare": ["--duration", "0.5", "--no-bound", "--quiet"],
        "report": ["--duration", "1", "--cases", "adrc_paper"], "design": ["--controller", "adrc"],
        "export": ["--controller", "adrc"]}
#: Options that stop a valid run before its work (given last, so that they win).
LAST = {"tune": ["--out", "{missing}"], "sweep": ["--out", "{missing}"]}
SKIP = {"--cross-check", "--help", "--debug", "--workers", "--scheduler"}


def _subcommands():
    parser = build_parser()
    return next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction").choices


def fuzzed_options(rng, subs, folder):
    paths = [str(folder / "a"), str(folder / "missing" / "x"), str(folder), "/dev/zero", "/dev/null"]
    cmd = rng.choice(sorted(subs))
    actions = [a for a in subs[cmd]._actions if not set(a.option_strings) & SKIP and a.dest != "help"]
    argv = [cmd] + FAST.get(cmd, [])
    for action in rng.sample(actions, min(len(actions), rng.randint(1, 3))):
        pool = VALUES + paths
        if action.choices and rng.random() < 0.5:
            pool = [str(c) for c in action.choices]
        if action.option_strings:
            argv.append(rng.choice(action.option_strings))
            if action.nargs != 0:
                argv.append(rng.choice(pool))
        else:
            argv.append(rng.choice(pool))
    return argv + [a.format(missing=folder / "missing" / "folder") for a in LAST.get(cmd, [])]


@pytest.mark.slow
def test_200_fuzzed_option_sets_in_process(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # whatever a fuzzed path writes lands here
    subs, rng = _subcommands(), random.Random(23)
    interrupted = 0
    for _ in range(200):
        argv = fuzzed_options(rng, subs, tmp_path)
        code, _, lines = _quiet_main(argv)
        interrupted += code == 130
        _check_outcome(code, lines, argv)
    assert interrupted <= 10


@pytest.mark.parametrize("argv,option", [
    (["simulate", "--duration", "1e308"], "--duration"),
    (["compare", "--out", ""], "--out"),
    (["simulate", "--omega-o", "-3", "--duration", "1"], "--omega-o"),
    (["simulate", "--kp", "nan", "--controller", "pid", "--duration", "1"], "--kp"),
    (["simulate", "--duration", "fast"], "--duration"),
    (["modes", "--bogus"], "--bogus"),
    (["export", "--prefix", "1bad"], "--prefix"),
    (["simulate", "/dev/zero"], "/dev/zero"),
])
def test_options_named_as_the_user_typed_them(argv, option):
    code, out, lines = _quiet_main(argv)
    assert code == 2 and out == "" and len(lines) == 1 and option in lines[0], lines


def test_an_internal_error_is_one_line_and_debug_shows_the_traceback(monkeypatch, capsys):
    import flexarm.cli.modes as modes

    def broken(args):
        raise ZeroDivisionError("deep in the numerics")

    monkeypatch.setattr(modes, "run", broken)
    assert main(["modes"]) == 70
    err = capsys.readouterr().err
    assert err.strip() == ("flexarm modes: internal error: ZeroDivisionError: deep in the numerics "
                           "(run with --debug for the traceback)")
    assert main(["--debug", "modes"]) == 70
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "ZeroDivisionError" in err.splitlines()[-1]


def test_help_lists_the_exit_codes(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "exit status:" in out
    for code in (0, 2, 3, 70, 130):
        assert f"\n  {code} " in out


def _env_without_home(folder):
    """HOME under a regular file: nothing can be made there, not even by root (the suite may run as root)."""
    blocker = folder / "blocker"
    blocker.write_text("")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("XDG_", "MPLCONFIG", "NUMBA_CACHE"))}
    env.update(HOME=str(blocker / "home"), OPENBLAS_NUM_THREADS="1")
    return env


@pytest.mark.slow
def test_a_user_without_a_writable_home_runs_every_command(tmp_path):
    """HOME not writable: no matplotlib or numba cache there; every command still runs."""
    from flexarm.identify import synthetic_log

    log = tmp_path / "decay.csv"
    synthetic_log(parse_arm(default_arm_text()), 40.0, 20.0, noise_deg=0.05, seed=2).to_csv(log)
    (tmp_path / "arm.toml").write_text(default_arm_text())
    (tmp_path / "spec.toml").write_text('arm = "arm.toml"\ncases = ["free"]\nsamples = 2\nseed = 1\nduration = 1.0\n'
                                        '[vary]\ntip_mass = { uniform = [0.0, 0.2] }\n')
    script = "; ".join([
        "import sys", "from flexarm.cli import main", "codes = []",
        *[f"codes.append(main({argv!r}))" for argv in [
            ["init", str(tmp_path / "new.toml")],
            ["modes", "--json"], ["equivalent", "--json"], ["design", "--controller", "adrc", "--out", str(tmp_path / "d")],
            ["simulate", "--duration", "1", "--out", str(tmp_path / "s")],
            ["compare", "--duration", "1", "--no-bound", "--quiet", "--out", str(tmp_path / "c")],
            ["export", "--controller", "adrc", "--format", "c", "--out", str(tmp_path / "ctrl.h")],
            ["identify", str(log), "--json"],
            ["tune", "--controller", "pid", "--elevations", "30", "--tip-masses", "0", "--duration", "3",
             "--maxiter", "0", "--quiet", "--json"],
            ["sweep", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "sw"), "--workers", "1"],
            ["report", "--cases", "adrc_paper", "--duration", "1", "--out", str(tmp_path / "r.html")],
        ]],
        "print(codes)",
    ])
    done = subprocess.run([sys.executable, "-c", script], env=_env_without_home(tmp_path), cwd=tmp_path,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    codes = eval(done.stdout.strip().splitlines()[-1])
    tune = 8  # exits 4 when its (one-point, no-refinement) search finds nothing feasible: a verdict, not a failure
    assert [c for i, c in enumerate(codes) if i != tune] == [0] * 10 and codes[tune] in (0, 4), \
        (codes, done.stderr[-3000:])
    assert "Traceback" not in done.stderr


PID = "kp = 8.0\nki = 1.0\nkd = 1.0\ntf = 0.01\n"


@pytest.mark.parametrize("text,field", [
    ('[pid_tuned]\nkp = "8"\nki = 1.0\nkd = 1.0\ntf = 0.01\n', "[pid_tuned].kp = '8'"),
    ("pid_tuned = 5\n", "[pid_tuned] = 5"),
    (f'[pid_tuned]\n{PID}dt = "fast"\n', "[pid_tuned].dt = 'fast'"),
    ("[lqr]\nr = [1.0]\n", "[lqr].r = [1.0]"),
    (f"[pid_tuned]\n{PID}kpp = 8.0\n", "[pid_tuned].kpp = 8.0"),
    (f"[pid_tuned]\n{PID}dt = 0.5\n", "[pid_tuned].dt = 0.5"),
    ("[pid_tuned]\na = " + "[" * 3000 + "]" * 3000 + "\n", "nested at most"),
    ('[pid_tuned]\nnote = "' + "z" * 10_000 + '"\n', "a string of at most"),
], ids=["string-gain", "not-a-table", "string-dt", "list-r", "misspelt", "slow-dt", "deep", "long-string"])
def test_bad_gains_files_one_line_naming_the_key(text, field, tmp_path):
    path = tmp_path / "gains.toml"
    path.write_text(text)
    code, out, lines = _quiet_main(["simulate", "--controller", "pid_tuned", "--duration", "1", "--gains", str(path)])
    assert code == 2 and out == "" and len(lines) == 1 and field in lines[0] and len(lines[0]) < 600, lines


def test_a_folder_or_a_device_as_gains_file(tmp_path):
    for path, message in [(tmp_path, "not a folder"), ("/dev/zero", "a regular file")]:
        code, _, lines = _quiet_main(["simulate", "--duration", "1", "--gains", str(path)])
        assert code == 2 and len(lines) == 1 and message in lines[0], lines
