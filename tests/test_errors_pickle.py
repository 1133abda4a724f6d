"""Every flexarm error survives a pickle round trip (a ``tune`` worker process sends it back)."""

import pickle

import pytest

from flexarm import errors

CLASSES = [getattr(errors, name) for name in errors.__all__]


def _make(cls):
    if cls in (errors.ConfigError, errors.InputTypeError):
        return cls("--duration", 0.005, "a duration of at least two samples")
    return cls("the arm has no material in section 2")


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_error_pickles(cls):
    exc = _make(cls)
    back = pickle.loads(pickle.dumps(exc))
    assert type(back) is cls
    assert str(back) == str(exc)
    for name in ("field", "value", "expected"):
        if hasattr(exc, name):
            assert getattr(back, name) == getattr(exc, name)


def test_unpicklable_value_is_sent_as_shown():
    exc = errors.ConfigError("controller", lambda x: x, "a controller name")
    back = pickle.loads(pickle.dumps(exc))
    assert str(back) == str(exc)
    assert back.field == "controller" and back.expected == "a controller name"


def test_every_error_class_is_tested():
    found = {c for c in vars(errors).values() if isinstance(c, type) and issubclass(c, errors.FlexArmError)}
    assert found <= set(CLASSES)


def test_tune_with_worker_processes_reports_bad_input_in_one_line(capsys):
    """A run's own check raised in a worker process reaches the CLI (exit 2, one line), not
    ``internal error: BrokenProcessPool`` (exit 70); on the guide's 6 m boom."""
    from flexarm.cli import main

    argv = ["tune", "docs/my_boom.toml", "--controller", "pid", "--duration", "0.005", "--maxiter", "1", "--starts", "1", "--quiet",
            "--workers", "2"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("flexarm tune: error: --duration = 0.005: expected at least 10 sample periods")
