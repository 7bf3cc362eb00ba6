r"""Smoothing, derivatives and noise of irregularly sampled records.

:func:`local_poly` fits, at each sample, a polynomial of degree ``order`` to the samples
within ``± window/2`` seconds (a Savitzky–Golay filter generalised to irregular
sampling).  At the ends and beside gaps the window simply holds fewer, one-sided real
samples: nothing is padded, mirrored or extrapolated, so no data are invented; a point
whose window holds fewer than ``order + 2`` samples gets no value (``valid`` is False).
The standard error of the smoothed value and of the derivative come from the local
residuals.

>>> t = np.array([0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.7, 0.9, 1.0])   # irregular
>>> r = local_poly(t, 3 * t**2 + 1, window=0.9)
>>> bool(r.valid.all() and np.allclose(r.dy, 6 * t))   # exact for a quadratic, ends included
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["LocalFit", "default_window", "local_poly", "noise_sigma"]


@dataclass
class LocalFit:
    """Output of :func:`local_poly` (arrays on the input times).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    y : numpy.ndarray
        Smoothed value [unit of the samples].
    dy : numpy.ndarray
        First derivative [unit/s].
    se_y : numpy.ndarray
        Standard error of ``y`` [unit].
    se_dy : numpy.ndarray
        Standard error of ``dy`` [unit/s].
    valid : numpy.ndarray
        True where the window held enough real samples [-].

    References
    ----------
    Local polynomial regression (Savitzky–Golay on an irregular time base; Fan & Gijbels,
    *Local Polynomial Modelling and Its Applications*, 1996).

    Examples
    --------
    >>> t = np.arange(0.0, 30.0, 0.5)
    >>> fit = local_poly(t, t**2, window=3.0)
    >>> isinstance(fit, LocalFit), round(float(fit.dy[20]), 6)   # d(t²)/dt at t = 10 s
    (True, 20.0)
    """

    t: np.ndarray
    y: np.ndarray  #: smoothed value
    dy: np.ndarray  #: first derivative [unit/s]
    se_y: np.ndarray  #: standard error of y
    se_dy: np.ndarray  #: standard error of dy
    valid: np.ndarray  #: enough real samples in the window


def noise_sigma(y: np.ndarray) -> float:
    """Robust white-noise level of a smooth record from its third differences
    (MAD; a smooth trend contributes nothing to first order).

    Parameters
    ----------
    y : numpy.ndarray
        Samples [any unit], evenly or unevenly spaced.

    Returns
    -------
    float
        Standard deviation of the white noise [unit of ``y``].

    References
    ----------
    The median absolute deviation, σ ≈ 1.4826·MAD (Hampel 1974), of the third differences,
    whose variance is 20 σ² for white noise.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> s = noise_sigma(np.linspace(0, 5, 4000) ** 2 + rng.normal(0, 0.01, 4000))
    >>> bool(abs(s - 0.01) < 0.001)
    True
    """
    y = np.asarray(y, dtype=float)
    if y.size < 8:
        return 0.0
    d3 = np.diff(y, 3)
    return float(1.4826 * np.median(np.abs(d3 - np.median(d3))) / np.sqrt(20.0))


def default_window(t: np.ndarray, points: int = 15) -> float:
    """A window [s] holding about ``points`` samples at the median spacing.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    points : int
        Samples in the window.

    Returns
    -------
    float
        Window width [s].

    References
    ----------
    The derivative window of the receiving-tank method, review eq. (16)
    (:func:`airtank.measure.receiving.receiving_flow`).

    Examples
    --------
    >>> round(default_window(np.arange(0.0, 10.0, 0.1)), 9)
    1.5
    """
    dt = float(np.median(np.diff(t)))
    return points * dt


def local_poly(t: np.ndarray, y: np.ndarray, window: float | None = None, order: int = 2) -> LocalFit:
    """Local polynomial smoothing and first derivative on an irregular time base.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], strictly increasing.
    y : numpy.ndarray
        Samples [any unit].
    window : float, optional
        Full width of the local window [s] (default: 15 median sample spacings).
    order : int
        Polynomial degree, 1 to 4.

    Returns
    -------
    LocalFit
        Smoothed values, first derivative [unit/s] and their standard errors.

    References
    ----------
    Local polynomial regression (Fan & Gijbels, *Local Polynomial Modelling and Its
    Applications*, 1996); a Savitzky–Golay filter on an irregular time base.

    Examples
    --------
    >>> t = np.arange(0.0, 30.0, 0.5)
    >>> round(float(local_poly(t, t**2, window=3.0).dy[20]), 6)   # 2 t at t = 10 s
    20.0
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.size
    if window is None:
        window = default_window(t)
    if not (window > 0):
        raise InputError(f"smoothing window must be positive, got {window:g} s", param="window")
    h = 0.5 * window
    lo = np.searchsorted(t, t - h, side="left")
    hi = np.searchsorted(t, t + h, side="right")
    ys = np.zeros(n)
    dys = np.zeros(n)
    se = np.zeros(n)
    sed = np.zeros(n)
    valid = np.zeros(n, dtype=bool)
    k = order + 1
    # batched over the points whose windows hold the same number of samples (normal equations
    # on x in [-1, 1], well conditioned for order <= 4); the per-point loop below is the fallback
    L = hi - lo
    todo = np.zeros(n, dtype=bool)
    powers = np.arange(k)
    for m in np.unique(L):
        if m < order + 2:
            continue
        group = np.flatnonzero(L == m)
        for c0 in range(0, group.size, max(1, 200_000 // int(m))):
            g = group[c0:c0 + max(1, 200_000 // int(m))]
            J = lo[g][:, None] + np.arange(m)
            x = (t[J] - t[g][:, None]) / h
            X = x[..., None] ** powers
            XtX = np.einsum("glk,glj->gkj", X, X)
            yy = y[J]
            Xty = np.einsum("glk,gl->gk", X, yy)
            cond = np.linalg.cond(XtX)
            ok = np.isfinite(cond) & (cond < 1e10)
            todo[g[~ok]] = True
            if not ok.any():
                continue
            g, X, XtX, Xty, yy = g[ok], X[ok], XtX[ok], Xty[ok], yy[ok]
            inv = np.linalg.inv(XtX)
            coef = np.einsum("gkj,gj->gk", inv, Xty)
            r = yy - np.einsum("glk,gk->gl", X, coef)
            dof = int(m) - k
            s2 = np.einsum("gl,gl->g", r, r) / dof if dof > 0 else np.zeros(g.size)
            ys[g], dys[g] = coef[:, 0], coef[:, 1] / h
            se[g], sed[g] = np.sqrt(s2 * inv[:, 0, 0]), np.sqrt(s2 * inv[:, 1, 1]) / h
            valid[g] = True
    for i in np.flatnonzero(todo):
        a, b = lo[i], hi[i]
        x = (t[a:b] - t[i]) / h
        X = np.vander(x, k, increasing=True)
        coef, _res, rank, _sv = np.linalg.lstsq(X, y[a:b], rcond=None)
        if rank < k:
            continue
        r = y[a:b] - X @ coef
        dof = (b - a) - k
        s2 = float(r @ r) / dof if dof > 0 else 0.0
        cov = s2 * np.linalg.inv(X.T @ X)
        ys[i], dys[i] = coef[0], coef[1] / h
        se[i], sed[i] = np.sqrt(cov[0, 0]), np.sqrt(cov[1, 1]) / h
        valid[i] = True
    return LocalFit(t, ys, dys, se, sed, valid)
