"""Capacity (IDA-style) fragility: the IM at which each input group first reaches the limit.

Every input group (a record, an irregularity sample, a speed and a model: the cases that common
random numbers pair across models) is run at every stripe IM_1 < ... < IM_m, as in an
incremental dynamic analysis (Vamvatsikos & Cornell 2002, Earthquake Eng. Struct. Dyn. 31:491–514).
Its demand-to-capacity ratio r_j = index / limit (the largest over the members of a composite
limit state; Jalayer, Franchin & Pinto 2007) first exceeds 1 at some stripe j. The capacity

    ln C = ln IM_{j-1} + (0 - ln r_{j-1}) / (ln r_j - ln r_{j-1}) * (ln IM_j - ln IM_{j-1})

interpolates between the two stripes in log IM and log index (Baker 2015, Earthquake Spectra
31(1) §2, "IDA" fragility). It is left-censored (C <= IM_1) where the lowest stripe already
exceeds, right-censored (C > IM_m) where no stripe does, and interval-censored in
(IM_{j-1}, IM_j] where r_j is not a number to interpolate (a derailed case, or r_{j-1} = 0).
Capacities are lognormal, ln C ~ N(ln theta, beta^2); theta and beta maximise the censored
likelihood (Klein & Moeschberger 2003, Survival Analysis, §3.5, Eq. 3.5.1)

    L = prod_exact phi(z_g) / beta * prod_censored [Phi(z_hi) - Phi(z_lo)],   z = (ln c - ln theta) / beta,

with standard errors from the observed information and the same group bootstrap as the stripe
fit (:mod:`fragility.stats.bootstrap`). Without censoring the MLE is the mean and the
(1/n) standard deviation of ln C, which a test holds it to.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import special

from fragility.stats.bootstrap import group_codes, group_weights
from fragility.stats.fitbase import FitBase
from fragility.stats.newton2 import maximise

_LOG_SQRT_2PI = 0.5 * np.log(2.0 * np.pi)
#: dispersions outside this range mean the likelihood has no interior maximum
BETA_RANGE = (1e-3, 20.0)


def group_capacity(x: np.ndarray, ratio: np.ndarray) -> tuple[float, float]:
    """(lo, hi) bounds of ln C of one group from its stripes ``x`` = ln IM (ascending) and ratios.

    lo == hi: interpolated; lo = -inf: left-censored; hi = +inf: right-censored; else an interval.
    A ratio of +inf (a derailed case) exceeds without a value to interpolate.
    """
    over = ratio > 1.0
    if not over.any():
        return float(x[-1]), float("inf")
    j = int(np.argmax(over))
    if j == 0:
        return float("-inf"), float(x[0])
    r0, r1 = ratio[j - 1], ratio[j]
    if not (r0 > 0.0 and np.isfinite(r1)):
        return float(x[j - 1]), float(x[j])
    frac = -np.log(r0) / (np.log(r1) - np.log(r0))
    value = float(x[j - 1] + frac * (x[j] - x[j - 1]))
    return value, value


def capacities(im, ratio, groups) -> pd.DataFrame:
    """One row per group: ``group``, ``lo``, ``hi`` (bounds of ln C) and ``n_stripes``.

    ``im``, ``ratio`` and ``groups`` are per case (one model, one limit state, one speed); a
    group's cases are sorted by IM. Rows with a NaN ratio must be dropped beforehand.
    """
    frame = pd.DataFrame({"group": np.asarray(groups), "x": np.log(np.asarray(im, float)),
                          "ratio": np.asarray(ratio, float)})
    rows = []
    for group, sub in frame.sort_values("x", kind="stable").groupby("group", sort=False):
        lo, hi = group_capacity(sub["x"].to_numpy(), sub["ratio"].to_numpy())
        rows.append({"group": group, "lo": lo, "hi": hi, "n_stripes": len(sub)})
    return pd.DataFrame(rows, columns=["group", "lo", "hi", "n_stripes"])


def censored_loglik(params: np.ndarray, lo: np.ndarray, hi: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted censored normal log-likelihood of ln C for parameters (B, 2) = (ln theta, ln beta).

    ``lo``/``hi`` (G,) bound each group's ln C; ``weights`` (B, G) are the group multiplicities.
    """
    mu, beta = params[:, :1], np.exp(params[:, 1:])
    exact = lo == hi
    with np.errstate(invalid="ignore"):
        z = np.where(exact, (lo - mu) / beta, 0.0)
        z_lo = np.where(exact, -np.inf, (lo - mu) / beta)
        z_hi = np.where(exact, np.inf, (hi - mu) / beta)
    ll_exact = -0.5 * z * z - _LOG_SQRT_2PI - np.log(beta)
    # ln(Phi(z_hi) - Phi(z_lo)) from the tail that keeps precision
    upper = z_lo > 0
    a = np.where(upper, -z_hi, z_lo)
    b = np.where(upper, -z_lo, z_hi)
    log_pb = special.log_ndtr(b)
    with np.errstate(divide="ignore"):
        ll_interval = log_pb + np.log1p(-np.exp(np.minimum(special.log_ndtr(a) - log_pb, 0.0)))
    ll = np.where(exact, ll_exact, ll_interval)
    return np.sum(weights * ll, axis=-1)


def _start(lo: np.ndarray, hi: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(B, 2) start values: mean and spread of point guesses of ln C (censored ones nudged outward)."""
    guess = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), np.where(np.isfinite(lo), lo + 0.3, hi - 0.3))
    w = weights / np.maximum(weights.sum(-1, keepdims=True), 1e-300)
    mean = np.sum(w * guess, -1)
    sd = np.sqrt(np.sum(w * (guess - mean[:, None]) ** 2, -1))
    return np.column_stack([mean, np.log(np.clip(sd, 0.1, 2.0))])


class CapacityFragility(FitBase):
    """Lognormal fit to censored group capacities (the module docstring's likelihood).

    ``fit(lo, hi, groups, group_levels, stripes)`` takes the bounds of ln C per group (from
    :func:`capacities`), the groups' labels and the bootstrap's ordered group list, and the
    stripe counts (im, n, k) that the curve is drawn against. Fitted attributes as in
    :class:`fragility.stats.fitbase.FitBase`, plus ``capacities_`` (the table fitted) and
    ``n_exact_``, ``n_left_``, ``n_right_``, ``n_interval_``.
    """

    method_name = "capacity"

    def fit(self, lo, hi, groups, group_levels=None, stripes=None):
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        self._reset(stripes)
        self.capacities_ = pd.DataFrame({"group": np.asarray(groups), "lo": lo, "hi": hi})
        exact = lo == hi
        self.n_exact_ = int(exact.sum())
        self.n_left_ = int(np.isneginf(lo).sum())
        self.n_right_ = int(np.isposinf(hi).sum())
        self.n_interval_ = len(lo) - self.n_exact_ - self.n_left_ - self.n_right_
        reason = self._unidentifiable(lo, hi)
        if reason:
            self.reason_ = reason
            return self
        one = np.ones((1, len(lo)))
        params, f, hess, conv = maximise(lambda p: censored_loglik(p, lo, hi, one), _start(lo, hi, one))
        if not self._accept(params[0], hess[0], bool(conv[0])):
            return self
        self.loglik_ = float(f[0])
        if self.n_bootstrap:
            codes, n_groups = group_codes(groups, group_levels)
            per_group = group_weights(n_groups, int(self.n_bootstrap), self.random_state)
            weights = per_group[:, codes]
            bp, _, _, bconv = maximise(lambda p: censored_loglik(p, lo, hi, weights), _start(lo, hi, weights))
            beta_b = np.exp(bp[:, 1])
            good = bconv & (beta_b > BETA_RANGE[0]) & (beta_b < BETA_RANGE[1])
            self._set_bootstrap(np.where(good, np.exp(bp[:, 0]), np.nan), np.where(good, beta_b, np.nan))
        return self

    def _unidentifiable(self, lo, hi) -> str:
        if len(lo) == 0:
            return "no cases"
        if self.n_right_ == len(lo):
            return f"no group reaches the limit up to the top stripe: capacity > {np.exp(lo.max()):.3g}"
        if self.n_left_ == len(lo):
            return f"every group exceeds at the lowest stripe: capacity <= {np.exp(hi.max()):.3g}"
        if self.n_exact_ + self.n_interval_ == 0:
            return "every capacity is censored at the lowest or the top stripe: theta and beta cannot be separated"
        return ""

    def _accept(self, params, hess, converged) -> bool:
        """Store the estimate and its Wald errors if it is an interior maximum; else a reason."""
        beta = float(np.exp(params[1]))
        info = -hess
        if not converged or not (BETA_RANGE[0] < beta < BETA_RANGE[1]) or np.linalg.eigvalsh(info).min() <= 0:
            self.reason_ = ("the censored likelihood has no interior maximum (beta -> 0 or unbounded): "
                            "the capacities do not separate theta from beta")
            return False
        cov = np.linalg.inv(info)  # of (ln theta, ln beta)
        jac = np.diag([1.0, beta])  # -> (ln theta, beta)
        self._set_estimate(float(np.exp(params[0])), beta, jac @ cov @ jac.T, converged=True)
        return True

    def extra_summary(self) -> dict:
        return {"n_capacity_exact": self.n_exact_, "n_capacity_interval": self.n_interval_,
                "n_censored_left": self.n_left_, "n_censored_right": self.n_right_}


def fit_capacity(im, ratio, groups, group_levels=None, stripes=None, **options) -> CapacityFragility:
    """Capacities of the cases (:func:`capacities`) and their lognormal fit, in one call.

    A NaN ratio (a limit <= 0 has no index ratio) leaves the fit without an estimate, with the reason.
    """
    if np.isnan(np.asarray(ratio, float)).any():
        est = CapacityFragility(**options).fit(np.zeros(0), np.zeros(0), np.zeros(0), stripes=stripes)
        est.reason_ = "the limit state has no index ratio (limit <= 0): capacities cannot be interpolated"
        return est
    table = capacities(im, ratio, groups)
    return CapacityFragility(**options).fit(table["lo"].to_numpy(), table["hi"].to_numpy(), table["group"].to_numpy(),
                                            group_levels=group_levels, stripes=stripes)

