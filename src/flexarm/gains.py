"""The gains file: the tuned controllers' parameters as TOML (``data/tuned_gains.toml``).

Layout: a comment header (the command that produced it, and when), then one table per case::

    [adrc_tuned]          # structure = "model": sigma_d [N m/sqrt(s)], r, q_rate, sigma_w, dt (controllers.model_adrc);
                          # else (structure "flat"): omega_o, omega_c [rad/s], dt [s]; optional order, known,
                          # flex_zeta, observer_flex_zeta, damper_gain/phase/zeta
    [adrc4_tuned]         # a flat-output ADRC (order 4 with the mode-2 damper)
    [adrc2_tuned]         # the same, the paper's structure (order 2)
    [pid_tuned]           # kp [N m/rad], ki [N m/(rad s)], kd [N m s/rad], tf [s], dt [s]
    [lqg_tuned]           # LQG on the equivalent model: r [1/(N m)^2], q_rate [1/(rad/s)^2], sigma_w [N m], dt [s]
    [lqi_tuned]           # the same with integral action on F: q_int [1/(rad s)^2]; optional design_tip_mass [kg]
    [lqr]                 # r [1/(N m)^2], q_rate [1/(rad/s)^2], modes, dt [s]

and optional ``[<case>.result]`` sub-tables with the worst-case metrics the search found.  This
module imports nothing downstream (the simulation's scenarios read the file through it).
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path

from .errors import ConfigError

__all__ = ["default_gains_path", "load_gains", "write_gains", "case_params", "REQUIRED"]

#: Keys each case needs.
REQUIRED = {"adrc_tuned": ("omega_o", "omega_c"), "adrc2_tuned": ("omega_o", "omega_c"),
            "adrc4_tuned": ("omega_o", "omega_c"), "pid_tuned": ("kp", "ki", "kd", "tf"),
            "lqg_tuned": ("r",), "lqi_tuned": ("r", "q_int"), "lqr": ("r",)}


#: Keys an ADRC table with ``structure = "model"`` needs (the extended state's intensity).
MODEL_REQUIRED = ("sigma_d",)


def default_gains_path() -> Path:
    """The committed gains file of the package."""
    return Path(str(resources.files("flexarm") / "data" / "tuned_gains.toml"))


def load_gains(path: str | Path | None = None) -> dict:
    """``{case: {key: value}}`` from a gains file (default :func:`default_gains_path`; ``{}`` if absent)."""
    p = default_gains_path() if path is None else Path(path)
    if not p.exists():
        if path is None:
            return {}
        raise ConfigError("--gains", str(p), "an existing gains file (TOML)")
    try:
        doc = tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError("--gains", str(p), f"a valid TOML gains file ({exc})") from None
    for case, keys in REQUIRED.items():
        if case in doc and isinstance(doc[case], dict) and doc[case].get("structure") == "model":
            keys = MODEL_REQUIRED  # the model-based ADRC (controllers.model_adrc) has weights, not bandwidths
        if case in doc:
            missing = [k for k in keys if k not in doc[case]]
            if missing:
                raise ConfigError(f"{p}:[{case}]", sorted(doc[case]), f"the keys {', '.join(keys)}")
    return doc


def case_params(case: str, path: str | Path | None = None) -> dict | None:
    """The parameters of ``case`` (without its ``result`` table), or None when the file has none."""
    doc = load_gains(path)
    if case not in doc:
        return None
    return {k: v for k, v in doc[case].items() if not isinstance(v, dict)}


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise ConfigError("gains value", v, "a number, string, bool or list")


def write_gains(path: str | Path, doc: dict, header: str) -> Path:
    """Write ``{case: {key: value, "result": {...}}}`` to ``path`` with a ``#`` header."""
    lines = ["# " + h for h in header.strip().splitlines()] + [""]
    for case, table in doc.items():
        lines.append(f"[{case}]")
        subs = {}
        for k, v in table.items():
            if isinstance(v, dict):
                subs[k] = v
            elif v is not None:
                lines.append(f"{k} = {_value(v)}")
        for name, sub in subs.items():
            lines.append(f"\n[{case}.{name}]")
            lines.extend(f"{k} = {_value(v)}" for k, v in sub.items() if v is not None)
        lines.append("")
    p = Path(path)
    p.write_text("\n".join(lines))
    return p
