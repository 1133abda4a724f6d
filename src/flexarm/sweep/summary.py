"""What a sweep's rows say: pass rates with confidence intervals, the worst samples, what explains
the failures.

- **Pass rate** per case with a 95 % **Clopper-Pearson** (exact) interval, from
  :meth:`scipy.stats.binomtest(...).proportion_ci <scipy.stats.binomtest>` (``method="exact"``): its
  coverage is at least the nominal one for every true rate and sample size, which is the side to err
  on when a machine is accepted on it (the Wilson interval is shorter but can cover less than 95 %
  near 0 or 1, where an accepted design's rate sits).  With no failure in ``n`` the upper bound is 1
  and the lower ``(alpha / 2)^(1/n)``.
- **The worst samples** per case: failed before passed, then by the time below 1 deg (never settled
  first), then by the peak tip swing; each with the ``flexarm simulate`` command that re-runs it
  (:mod:`.rerun`).
- **Sensitivity**: per case and dimension, Spearman's rank correlation (:func:`scipy.stats.spearmanr`)
  of the dimension's values with pass/fail and with the time below 1 deg (a run that never settles
  ranks last).  Rank correlation because it needs no particular sampling design (any grid, random or
  mixed sweep can be ranked, where Sobol indices need Saltelli's sample of ``N (2 D + 2)`` runs), it
  reads a monotone effect of any shape, and it takes "never settles" as the worst rank rather than a
  number; it does not see an effect that rises and falls again, nor interactions.  Dimensions are
  ranked by ``|rho|`` with pass/fail (with the settling time where every run passed or every run
  failed).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pyarrow as pa

from .rerun import simulate_command
from .sampling import input_columns
from .spec import SweepSpec

__all__ = ["pass_rate_ci", "summarise", "case_columns", "CI_METHOD", "SENSITIVITY_METHOD", "WORST"]

CI_METHOD = "Clopper-Pearson (exact), 95 %"
SENSITIVITY_METHOD = "Spearman rank correlation with pass/fail and with settle_1deg_s"
#: Worst samples listed per case.
WORST = 5
CONFIDENCE = 0.95


def pass_rate_ci(passed: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Clopper-Pearson interval of a pass rate, ``passed`` of ``n`` (``(nan, nan)`` for n = 0)."""
    from scipy.stats import binomtest

    if n == 0:
        return math.nan, math.nan
    ci = binomtest(int(passed), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return float(ci.low), float(ci.high)


def case_columns(table: pa.Table, case: str) -> dict[str, np.ndarray]:
    """The rows of one case as ``{column: numpy array}``."""
    mask = np.asarray(table.column("case").to_pylist()) == case
    return {name: np.asarray(table.column(name).to_pylist(), dtype=object if name in ("case", "error") else None)[mask]
            for name in table.column_names}


def _finite_or_none(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _quantiles(values: np.ndarray) -> dict:
    if len(values) == 0:
        return {"median": None, "p90": None, "max": None}
    v = np.where(np.isnan(values), np.inf, values)
    return {"median": _finite_or_none(np.quantile(v, 0.5, method="inverted_cdf")),
            "p90": _finite_or_none(np.quantile(v, 0.9, method="inverted_cdf")),
            "max": _finite_or_none(np.max(v))}


def _spearman(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    from scipy.stats import spearmanr

    if len(x) < 3 or np.all(x == x[0]) or np.all(y == y[0]):
        return math.nan, math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = spearmanr(x, y)
    return float(res.statistic), float(res.pvalue)


def _sensitivity(spec: SweepSpec, cols: dict) -> list[dict]:
    settle = np.where(np.isnan(cols["settle_1deg_s"]), np.inf, cols["settle_1deg_s"])
    passed = cols["passed"].astype(float)
    out = []
    for name in spec.dimensions:
        x = cols[name].astype(float)
        rp, pp = _spearman(x, passed)
        rs, ps = _spearman(x, settle)
        out.append({"dimension": name, "rho_passed": rp, "p_passed": pp, "rho_settle": rs, "p_settle": ps})

    def key(e):
        main = e["rho_passed"] if math.isfinite(e["rho_passed"]) else 0.0
        second = e["rho_settle"] if math.isfinite(e["rho_settle"]) else 0.0
        return (-abs(main), -abs(second))

    return sorted(out, key=key)


def _worst(spec: SweepSpec, case, cols: dict) -> list[dict]:
    settle = np.where(np.isnan(cols["settle_1deg_s"]), np.inf, cols["settle_1deg_s"])
    peak = np.nan_to_num(cols["peak_tip_deg"], nan=np.inf)
    order = np.lexsort((-peak, -settle, cols["passed"]))[:WORST]
    inputs = input_columns(spec)
    rows = []
    for k in order:
        row = {name: cols[name][k].item() if hasattr(cols[name][k], "item") else cols[name][k]
               for name in ("sample", *inputs, "impact_peak_force", "stable", "settle_1deg_s", "peak_tip_deg",
                            "peak_command", "passed", "error")}
        row["command"] = simulate_command(spec, case, {n: row[n] for n in inputs})
        rows.append(row)
    return rows


def summarise(spec: SweepSpec, table: pa.Table) -> dict:
    """The summary of a sweep's rows (module text), as plain JSON types (non-finite numbers: None)."""
    cases, worst, sensitivity = {}, {}, {}
    for case in spec.cases:
        cols = case_columns(table, case.name)
        n = len(cols["sample"])
        k = int(np.sum(cols["passed"]))
        lo, hi = pass_rate_ci(k, n)
        cases[case.name] = {
            "case": case.case, "gains": case.gains, "n": n, "passed": k,
            "pass_rate": k / n if n else None, "pass_rate_ci": [lo, hi] if n else [None, None],
            "stable_rate": float(np.mean(cols["stable"])) if n else None,
            "errors": int(sum(e is not None for e in cols["error"])),
            "settle_1deg_s": _quantiles(cols["settle_1deg_s"]),
            "peak_tip_deg": _quantiles(cols["peak_tip_deg"]),
        }
        worst[case.name] = _worst(spec, case, cols)
        sensitivity[case.name] = _sensitivity(spec, cols)
    summary = {
        "source": spec.source, "fingerprint": spec.fingerprint(), "samples": spec.samples, "seed": spec.seed,
        "duration": spec.duration, "rows": table.num_rows, "criteria": spec.criteria.as_dict(),
        "ci_method": CI_METHOD, "cases": cases, "worst": worst,
        "sensitivity_method": SENSITIVITY_METHOD, "sensitivity": sensitivity,
    }
    return _plain(summary)


def _plain(value):
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _finite_or_none(value)
    return value
