"""The Jeffreys-prior (Firth) penalised stripe likelihood, and the bracket that separation leaves.

When every safe case of a multiple-stripe set lies below every unsafe one, the binomial stripe
likelihood (Baker 2015, Eq. 11) rises without bound as beta -> 0: the maximum-likelihood
estimate does not exist (Albert & Anderson 1984, Biometrika 71:1–10). Firth's penalty

    l*(a, b) = l(a, b) + 1/2 ln det I(a, b),   I = sum_j n_j w_j [[1, x_j], [x_j, x_j^2]],
    w_j = phi(eta_j)^2 / (Phi(eta_j) Phi(-eta_j)),   eta_j = a + b x_j,   x_j = ln IM_j,

(Firth 1993, Biometrika 80:27–38, Eq. 2; the expected information of the probit GLM, McCullagh
& Nelder 1989 §4.4) is the log of the Jeffreys prior, so its maximiser is the posterior mode
under that prior; for binomial probit models it exists and is finite under separation
(Kosmidis & Firth 2021, Biometrika 108:71–82, Theorem 1). The prior is the one documented
choice here: no other prior on beta enters. theta = exp(-a/b), beta = 1/b.

:func:`separation_bracket` gives what the data alone say about theta: under separation the
curve's median lies between the highest stripe with a safe case and the lowest stripe with an
unsafe one; with no exceedance it lies above the top stripe, with no safe case below the lowest.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from fragility.stats.newton2 import maximise

_LOG_SQRT_2PI = 0.5 * np.log(2.0 * np.pi)


def penalised_loglik(params: np.ndarray, x: np.ndarray, n: np.ndarray, k: np.ndarray) -> np.ndarray:
    """l + 1/2 ln det I for parameters (B, 2) = (a, b), stripes ``x`` (S,), counts ``n``/``k`` (B, S)."""
    a, b = params[:, :1], params[:, 1:]
    eta = a + b * x
    log_p, log_q = special.log_ndtr(eta), special.log_ndtr(-eta)
    loglik = np.sum(k * log_p + (n - k) * log_q, axis=-1)
    w = n * np.exp(2.0 * (-0.5 * eta * eta - _LOG_SQRT_2PI) - log_p - log_q)
    s0, s1, s2 = w.sum(-1), (w * x).sum(-1), (w * x * x).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_det = np.log(np.maximum(s0 * s2 - s1 * s1, 0.0))
    return loglik + 0.5 * log_det


def fit_firth(x, n, k, start) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Maximise :func:`penalised_loglik` for B problems at once. Returns (a, b, converged, hessian)."""
    x = np.asarray(x, float)
    n, k = np.atleast_2d(n).astype(float), np.atleast_2d(k).astype(float)
    params, _, hess, conv = maximise(lambda p: penalised_loglik(p, x, n, k), np.atleast_2d(start))
    return params[:, 0], params[:, 1], conv & (params[:, 1] > 0), hess


def separation_bracket(im, n, k) -> tuple[float, float]:
    """(lo, hi) bounds of theta that the stripe counts leave when no finite MLE exists.

    Separation: the highest stripe with a safe case and the lowest with an unsafe one; no
    exceedance: (IM_max, inf); every case exceeding: (0, IM_min). (nan, nan) when safe and unsafe
    cases overlap (the MLE then exists and the bracket says nothing more).
    """
    im, n, k = (np.asarray(v, float) for v in (im, n, k))
    present = n > 0
    if not present.any():
        return float("nan"), float("nan")
    safe, unsafe = present & (k < n), present & (k > 0)
    if not unsafe.any():
        return float(im[present].max()), float("inf")
    if not safe.any():
        return 0.0, float(im[present].min())
    top_safe, low_unsafe = im[safe].max(), im[unsafe].min()
    if top_safe <= low_unsafe:
        return float(top_safe), float(low_unsafe)
    return float("nan"), float("nan")
