"""Cloud / probabilistic-seismic-demand-model (PSDM) fragility with a separate collapse term.

On the cases that did not derail, the demand-to-capacity ratio r = index / limit (the largest
over the members of a composite limit state; Jalayer, Franchin & Pinto 2007) is regressed on IM
in logs (Cornell, Jalayer, Hamburger & Foutch 2002, J. Struct. Eng. 128(4):526–533, Eq. 5):

    ln r = c + b ln IM + eps,   eps ~ N(0, sigma^2),   sigma^2 = SSE / (n - 2),

so P(r > 1 | IM, no collapse) = Phi((c + b ln IM) / sigma): a lognormal curve with
theta = exp(-c / b) and beta = sigma / b (with a = e^c this is theta = (limit / a)^(1/b) of the
demand itself). Derailed cases carry no meaningful index; they enter as "collapse" with its own
probability P_C(IM), a probit in ln IM fitted by the Jeffreys-penalised likelihood
(:mod:`fragility.stats.firth`, finite also when collapse separates), and the total is
(Jalayer & Cornell 2009, Earthquake Eng. Struct. Dyn. 38:951–972, Eq. 6; Baker 2015 §4)

    P(LS | IM) = P_C(IM) + (1 - P_C(IM)) Phi((c + b ln IM) / sigma).

Without collapse the curve is exactly lognormal. With collapse it is not; theta is then the IM
at which P = 0.5 and beta = (ln IM_84 - ln IM_16) / 2 (the lognormal with the same median and
16/84 % points), and the exact curve is what is plotted and compared. Diverged cases are left out,
as by every estimator (:mod:`fragility.stats.limit_states`). Diagnostics: R^2 of the regression and the
Shapiro–Wilk p-value of its residuals (Shapiro & Wilk 1965), so a user sees when ln r is not
linear in ln IM or not normal about the line. Standard errors: OLS and the delta method without
collapse (Var(sigma) ~ sigma^2 / (2 (n - 2))), the group bootstrap with it.
"""

from __future__ import annotations

import numpy as np
from scipy import special, stats

from fragility.stats.curves import start_values
from fragility.stats.bootstrap import group_codes, group_weights
from fragility.stats.firth import fit_firth
from fragility.stats.fitbase import FitBase

#: the fewest non-collapsed cases a regression with a residual variance needs
MIN_CASES = 3


def weighted_line(x: np.ndarray, y: np.ndarray, w: np.ndarray):
    """(c, b, sigma, sxx, n_eff) of the weighted least-squares line y = c + b x, w (B, N) case weights."""
    sw = w.sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):  # a replicate without cases gives NaN, dropped later
        xm = (w * x).sum(-1) / sw
        ym = (w * y).sum(-1) / sw
        sxx = (w * (x - xm[:, None]) ** 2).sum(-1)
        b = (w * (x - xm[:, None]) * (y - ym[:, None])).sum(-1) / sxx
        c = ym - b * xm
        sse = (w * (y - c[:, None] - b[:, None] * x) ** 2).sum(-1)
        sigma = np.sqrt(sse / (sw - 2.0))
    return c, b, sigma, sxx, sw


def combined_proba(log_im: np.ndarray, params: np.ndarray) -> np.ndarray:
    """P(LS | IM) of parameter rows (R, 5) = (c, b, sigma, a_collapse, b_collapse) at ln IM (M,) -> (R, M)."""
    c, b, sigma, ac, bc = (params[:, i:i + 1] for i in range(5))
    p_nc = special.ndtr((c + b * log_im) / sigma)
    with np.errstate(invalid="ignore"):
        p_c = np.where(np.isneginf(ac), 0.0, special.ndtr(ac + bc * log_im))
    return p_c + (1.0 - p_c) * p_nc


def quantile_im(params: np.ndarray, p: float) -> np.ndarray:
    """ln IM at which :func:`combined_proba` equals ``p``, per parameter row (bisection on [-25, 25])."""
    lo = np.full(len(params), -25.0)
    hi = np.full(len(params), 25.0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        above = combined_proba(mid[:, None], params)[:, 0] >= p
        hi, lo = np.where(above, mid, hi), np.where(above, lo, mid)
    return 0.5 * (lo + hi)


def equivalent_lognormal(params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(theta, beta) with the median and the 16/84 % points of the combined curve."""
    ln50 = quantile_im(params, 0.5)
    z = stats.norm.cdf(1.0)
    beta = 0.5 * (quantile_im(params, z) - quantile_im(params, 1.0 - z))
    return np.exp(ln50), beta


class CloudFragility(FitBase):
    """Cloud fit; ``fit(im, ratio, collapsed, groups, group_levels, stripes)`` per case.

    Fitted attributes beyond :class:`FitBase`: ``a_``, ``b_``, ``sigma_`` (regression of the
    ratio), ``r2_``, ``normality_p_``, ``n_regression_``, ``n_collapse_``, ``collapse_``
    (intercept and slope of the collapse probit, or None), ``params_`` and ``replicates_``
    (rows of :func:`combined_proba`).
    """

    method_name = "cloud"

    def fit(self, im, ratio, collapsed, groups=None, group_levels=None, stripes=None):
        im, ratio = np.asarray(im, float), np.asarray(ratio, float)
        collapsed = np.asarray(collapsed, bool)
        self._reset(stripes)
        self.a_ = self.b_ = self.sigma_ = self.r2_ = self.normality_p_ = float("nan")
        self.collapse_, self.replicates_ = None, np.full((0, 5), np.nan)
        use = ~collapsed & np.isfinite(ratio) & (ratio > 0)
        self.n_regression_, self.n_collapse_ = int(use.sum()), int(collapsed.sum())
        x, y = np.log(im), np.log(np.where(use, ratio, 1.0))
        reason = self._unidentifiable(x, use, ratio, collapsed)
        if reason:
            self.reason_ = reason
            return self
        c, b, sigma, sxx, _ = (float(v[0]) for v in weighted_line(x[use], y[use], np.ones((1, use.sum()))))
        if not (b > 0 and sigma > 0):
            self.reason_ = (f"the index does not grow with IM (slope b = {b:.3g} of ln r on ln IM)" if not b > 0
                            else "the regression leaves no residual scatter (sigma = 0)")
            return self
        self.a_, self.b_, self.sigma_ = float(np.exp(c)), b, sigma
        resid = y[use] - c - b * x[use]
        self.r2_ = float(1.0 - np.sum(resid**2) / np.sum((y[use] - y[use].mean()) ** 2))
        self.normality_p_ = float(stats.shapiro(resid).pvalue) if 3 <= len(resid) <= 5000 else float("nan")
        ac, bc = self._collapse_fit(x, collapsed, np.ones((1, len(x))))
        self.collapse_ = None if np.isneginf(ac[0]) else (float(ac[0]), float(bc[0]))
        self.params_ = np.array([[c, b, sigma, ac[0], bc[0]]])
        if self.collapse_ is None:
            n_reg = use.sum()
            cov_cb = sigma**2 / sxx * np.array([[np.sum(x[use] ** 2) / n_reg, -x[use].mean()], [-x[use].mean(), 1.0]])
            jac = np.array([[-1.0 / b, c / b**2, 0.0], [0.0, -sigma / b**2, 1.0 / b]])  # (ln theta, beta) by (c, b, sigma)
            cov = np.zeros((3, 3))
            cov[:2, :2], cov[2, 2] = cov_cb, sigma**2 / (2.0 * (n_reg - 2))
            self._set_estimate(np.exp(-c / b), sigma / b, jac @ cov @ jac.T)
        else:
            theta, beta = equivalent_lognormal(self.params_)
            self._set_estimate(theta[0], beta[0], np.full((2, 2), np.nan))
        if self.n_bootstrap:
            self._bootstrap(x, y, use, collapsed, groups, group_levels)
        return self

    def _unidentifiable(self, x, use, ratio, collapsed) -> str:
        if len(x) == 0:
            return "no cases"
        if np.isnan(ratio[~collapsed]).any():
            return "the limit state has no index ratio (limit <= 0): no demand regression"
        if use.sum() < MIN_CASES:
            return f"fewer than {MIN_CASES} non-collapsed cases with a positive index: no regression"
        if np.ptp(x[use]) == 0:
            return "a single IM level among the non-collapsed cases: the slope b cannot be estimated"
        return ""

    def _collapse_fit(self, x, collapsed, w):
        """Firth probit of collapse on ln IM per weight row w (B, N); a = -inf where nothing collapses."""
        xu, level = np.unique(x, return_inverse=True)
        onehot = np.zeros((len(x), len(xu)))
        onehot[np.arange(len(x)), level] = 1.0
        n, k = w @ onehot, w @ (onehot * collapsed[:, None])
        ac, bc = np.full(len(w), -np.inf), np.ones(len(w))
        fit_rows = (k.sum(1) > 0) & ((n > 0).sum(1) >= 2)
        if fit_rows.any() and collapsed.any():
            a0, b0 = start_values(xu, n[fit_rows].sum(0), k[fit_rows].sum(0))
            a, b, conv, _ = fit_firth(xu, n[fit_rows], k[fit_rows], np.tile([a0, min(b0, 20.0)], (fit_rows.sum(), 1)))
            ac[fit_rows] = np.where(conv, a, np.nan)
            bc[fit_rows] = np.where(conv, b, np.nan)
        return ac, bc

    def _bootstrap(self, x, y, use, collapsed, groups, group_levels):
        if groups is None:
            codes, n_groups = np.arange(len(x)), len(x)
        else:
            codes, n_groups = group_codes(groups, group_levels)
        w = group_weights(n_groups, int(self.n_bootstrap), self.random_state)[:, codes]
        c, b, sigma, _, n_eff = weighted_line(x[use], y[use], w[:, use])
        ac, bc = self._collapse_fit(x, collapsed, w) if self.collapse_ is not None else \
            (np.full(len(w), -np.inf), np.ones(len(w)))
        params = np.column_stack([c, b, sigma, ac, bc])
        good = (n_eff > 2) & (b > 0) & (sigma > 0) & np.all(np.isfinite(params[:, :3]), 1) & ~np.isnan(ac)
        self.replicates_ = params
        theta, beta = np.full(len(w), np.nan), np.full(len(w), np.nan)
        if good.any():
            theta[good], beta[good] = equivalent_lognormal(params[good])
        self._set_bootstrap(theta, beta)
        if self.collapse_ is not None and self.n_bootstrap_ok_ > 2:
            ok = np.isfinite(theta)
            self.cov_ = np.cov(np.vstack([np.log(theta[ok]), beta[ok]]))
            self.theta_se_ = self.theta_ * float(np.sqrt(self.cov_[0, 0]))
            self.beta_se_ = float(np.sqrt(self.cov_[1, 1]))

    def predict_proba(self, im):
        im = np.asarray(im, float)
        if not self.identifiable_:
            return np.full(im.shape, np.nan)
        return combined_proba(np.log(im.reshape(-1)), self.params_)[0].reshape(im.shape)

    def replicate_proba(self, im: np.ndarray) -> np.ndarray:
        ok = np.isfinite(self.bootstrap_[:, 0]) if len(self.bootstrap_) else np.zeros(0, bool)
        return combined_proba(np.log(im), self.replicates_[ok])

    def extra_summary(self) -> dict:
        return {"psdm_a": self.a_, "psdm_b": self.b_, "psdm_sigma": self.sigma_, "r2": self.r2_,
                "normality_p": self.normality_p_, "n_regression": self.n_regression_,
                "n_collapse": self.n_collapse_}
