r"""Nonlinear least squares with honest confidence intervals.

:func:`least_squares_ci` wraps :func:`scipy.optimize.least_squares` and returns, for each
parameter, the estimate and a two-sided confidence interval from the Jacobian at the
optimum,

.. math::

    \mathrm{cov} = s^2 (J^\mathsf{T} J)^{-1}\,\frac{1+\rho_1}{1-\rho_1},
    \qquad s^2 = \frac{\sum r_i^2}{N-k},\qquad
    x \pm t_{0.975,\,N-k}\sqrt{\mathrm{cov}_{jj}}

where ρ₁ is the lag-1 autocorrelation of the residuals (the AR(1) variance inflation:
sensor lag, filtering or small model errors make neighbouring residuals alike, and the
plain Jacobian interval would then be too narrow).  Parameters fitted in log space get
the interval of the log transformed back (asymmetric, always positive).  A parameter
whose Jacobian column is (numerically) absent from the data is reported as not
identified: interval = its search bounds and a warning.  ``bootstrap=N`` replaces the
Jacobian interval with the 2.5/97.5 % percentiles of N moving-block residual bootstrap
refits.

>>> rng = np.random.default_rng(0)
>>> t = np.linspace(0, 10, 200)
>>> y = 3.0 * np.exp(-t / 4.0) + rng.normal(0, 0.01, t.size)
>>> fit = least_squares_ci(lambda x: x[0] * np.exp(-t / x[1]) - y, [1.0, 1.0],
...                        names=["A", "tau"], lower=[0, 0.01], upper=[10, 100], log=[False, True])
>>> lo, hi = fit.ci["tau"]
>>> bool(lo < 4.0 < hi), bool(hi - lo < 0.1)
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConvergenceError

__all__ = ["LSQResult", "least_squares_ci", "reporting"]

#: the progress callback of the fits run in this context (see :func:`reporting`)
_PROGRESS: ContextVar[Callable[[float], None] | None] = ContextVar("airtank_fit_progress", default=None)


@contextmanager
def reporting(progress: Callable[[float], None] | None) -> Iterator[None]:
    """Within the block, the bootstrap of every :func:`least_squares_ci` that is not given a
    ``progress`` of its own reports its completed fraction (0..1) to ``progress``: how the
    CLI shows a progress bar for a fit reached through the case layer.

    >>> seen = []
    >>> with reporting(seen.append):
    ...     _ = least_squares_ci(lambda x: x - np.arange(30.0) % 3, [0.5], names=["a"], lower=[-9],
    ...                          upper=[9], bootstrap=10)
    >>> len(seen), seen[-1]
    (10, 1.0)
    """
    token = _PROGRESS.set(progress)
    try:
        yield
    finally:
        _PROGRESS.reset(token)


@dataclass
class LSQResult:
    x: dict[str, float]
    ci: dict[str, tuple[float, float]]
    se: dict[str, float]
    residuals: np.ndarray
    rmse: float
    dof: int
    rho1: float
    identified: dict[str, bool]
    method: str
    warnings: list[str] = field(default_factory=list)
    cov: np.ndarray | None = None


def _rho1(r: np.ndarray) -> float:
    if r.size < 4:
        return 0.0
    rc = r - r.mean()
    den = float(rc @ rc)
    if den <= 0:
        return 0.0
    return float(np.clip((rc[1:] @ rc[:-1]) / den, 0.0, 0.95))


def least_squares_ci(
    fun: Callable[[np.ndarray], np.ndarray],
    x0: Sequence[float],
    *,
    names: Sequence[str],
    lower: Sequence[float],
    upper: Sequence[float],
    log: Sequence[bool] | None = None,
    level: float = 0.95,
    bootstrap: int = 0,
    seed: int = 0,
    rel_ident: float = 1.0,
    progress: Callable[[float], None] | None = None,
) -> LSQResult:
    """Fit ``fun(x) -> residuals`` and give each parameter a ``level`` confidence interval.

    Parameters
    ----------
    fun : residual function of the parameter vector (natural units)
    x0, lower, upper : start and bounds (natural units)
    names : parameter names
    log : fit these parameters as log(x) (positive scale parameters)
    level : confidence level
    bootstrap : number of moving-block bootstrap refits (0 = Jacobian interval)
    rel_ident : a parameter whose half-interval exceeds ``rel_ident`` × |value| (or its
        bound range) is flagged as not identified
    progress : called with the completed fraction of the bootstrap (0..1) after each refit
        (default: the callback of an enclosing :func:`reporting`, else none)
    """
    from scipy import optimize, stats

    k = len(x0)
    lg = np.array(log if log is not None else [False] * k, dtype=bool)
    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)

    def to_z(x: np.ndarray) -> np.ndarray:
        return np.where(lg, np.log(np.maximum(x, 1e-300)), x)

    def to_x(z: np.ndarray) -> np.ndarray:
        out = np.array(z, dtype=float)
        out[lg] = np.exp(np.minimum(out[lg], 700.0))
        return out

    zlo, zhi = to_z(lo), to_z(hi)
    z0 = np.clip(to_z(np.asarray(x0, dtype=float)), zlo + 1e-9 * (zhi - zlo), zhi - 1e-9 * (zhi - zlo))

    def fz(z: np.ndarray) -> np.ndarray:
        return np.asarray(fun(to_x(z)), dtype=float)

    try:
        sol = optimize.least_squares(fz, z0, bounds=(zlo, zhi), x_scale="jac", method="trf",
                                     xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=400 * (k + 1))
    except ValueError as exc:
        raise ConvergenceError(f"the fit failed: {exc}") from None
    if not np.all(np.isfinite(sol.fun)):
        raise ConvergenceError("the fit produced non-finite residuals")
    r = sol.fun
    n = r.size
    dof = max(n - k, 1)
    s2 = float(r @ r) / dof
    J = sol.jac
    rho = _rho1(r)
    infl = (1 + rho) / (1 - rho)
    tq = float(stats.t.ppf(0.5 + level / 2, dof))
    warnings: list[str] = []
    # identifiability from the scaled Jacobian
    colnorm = np.linalg.norm(J, axis=0)
    jn = J / np.where(colnorm > 0, colnorm, 1.0)
    sv = np.linalg.svd(jn, compute_uv=False)
    cov = s2 * infl * np.linalg.pinv(J.T @ J)
    se_z = np.sqrt(np.maximum(np.diag(cov), 0.0))
    z = sol.x
    x = to_x(z)
    ci: dict[str, tuple[float, float]] = {}
    se: dict[str, float] = {}
    ident: dict[str, bool] = {}
    method = (f"Jacobian at the optimum, t-distribution ({dof} dof), {level:.0%} two-sided, "
              f"inflated ×{np.sqrt(infl):.2f} for residual autocorrelation (lag-1 ρ = {rho:.2f})")
    for j, nm in enumerate(names):
        zl, zh = z[j] - tq * se_z[j], z[j] + tq * se_z[j]
        a = float(np.exp(min(zl, 700.0)) if lg[j] else zl)
        b = float(np.exp(min(zh, 700.0)) if lg[j] else zh)
        half = 0.5 * (b - a)
        scale = abs(x[j]) if not lg[j] else x[j]
        bad = colnorm[j] == 0 or not np.isfinite(half) or half > rel_ident * max(scale, 1e-300) \
            or (not lg[j] and half > 0.5 * (hi[j] - lo[j]))
        if bad:
            ident[nm] = False
            warnings.append(f"the data cannot identify {nm}: its interval is the search range "
                            f"[{lo[j]:g}, {hi[j]:g}] (the record does not exercise it)")
            a, b = float(lo[j]), float(hi[j])
        else:
            ident[nm] = True
        ci[nm] = (max(a, float(lo[j])), min(b, float(hi[j])))
        se[nm] = float(se_z[j] * (x[j] if lg[j] else 1.0))
    if sv.size and sv[-1] < 1e-8 * sv[0]:
        warnings.append("the fitted parameters are (nearly) collinear on this record")
    if bootstrap > 0:
        rng = np.random.default_rng(seed)
        f0 = r.copy()  # model - data at the optimum
        L = max(int(np.ceil(n ** (1 / 3))), 1)
        L = max(L, int(np.ceil(1 / (1 - rho))) if rho > 0 else L)
        samples = []
        report = progress if progress is not None else _PROGRESS.get()
        for i_boot in range(bootstrap):
            if report is not None and i_boot:
                report(i_boot / bootstrap)
            starts = rng.integers(0, max(n - L, 1), size=int(np.ceil(n / L)))
            eb = -np.concatenate([f0[s:s + L] for s in starts])[:n]  # resampled data - model
            eb = eb - eb.mean()

            # data* = model(x̂) + e*  ⇒  model(z) − data* = fz(z) − f0 − e*
            def fb(zz: np.ndarray, eb: np.ndarray = eb) -> np.ndarray:
                return fz(zz) - f0 - eb

            try:
                sb = optimize.least_squares(fb, z, bounds=(zlo, zhi), x_scale="jac", method="trf",
                                            max_nfev=100 * (k + 1))
                samples.append(to_x(sb.x))
            except ValueError:
                continue
        if report is not None:
            report(1.0)
        if len(samples) >= 10:
            S = np.array(samples)
            q = 100 * (0.5 - level / 2), 100 * (0.5 + level / 2)
            for j, nm in enumerate(names):
                ci[nm] = (float(np.percentile(S[:, j], q[0])), float(np.percentile(S[:, j], q[1])))
                se[nm] = float(np.std(S[:, j], ddof=1))
            method = f"moving-block residual bootstrap ({len(samples)} refits, block {L}), {level:.0%} percentile"
    return LSQResult({nm: float(x[j]) for j, nm in enumerate(names)}, ci, se, r, float(np.sqrt(float(r @ r) / n)),
                     dof, rho, ident, method, warnings, cov)


def linear_ci(x: np.ndarray, y: np.ndarray, level: float = 0.95) -> dict[str, Any]:
    """Straight-line fit y = a + b x with t-intervals (AR(1)-inflated as above).

    >>> d = linear_ci(np.arange(10.0), 2 + 0.5 * np.arange(10.0))
    >>> round(d["slope"], 12), round(d["intercept"], 12)
    (0.5, 2.0)
    """
    from scipy import stats

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    X = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ coef
    dof = max(x.size - 2, 1)
    rho = _rho1(r)
    s2 = float(r @ r) / dof * (1 + rho) / (1 - rho)
    cov = s2 * np.linalg.inv(X.T @ X)
    tq = float(stats.t.ppf(0.5 + level / 2, dof))
    se = np.sqrt(np.diag(cov))
    return {"intercept": float(coef[0]), "slope": float(coef[1]),
            "intercept_ci": (float(coef[0] - tq * se[0]), float(coef[0] + tq * se[0])),
            "slope_ci": (float(coef[1] - tq * se[1]), float(coef[1] + tq * se[1])),
            "slope_se": float(se[1]), "residuals": r, "rho1": rho, "dof": dof, "cov": cov}

