"""Lognormal fragility curves: fit / predict, standard errors, group bootstrap (DESIGN.md §4).

The model (physics_facts.md §9, Baker 2015 Eq. 1)::

    P(exceed | IM = x) = Phi( ln(x / theta) / beta )

is a probit regression on ln IM, ``Phi(a + b ln x)`` with ``b = 1 / beta`` and
``a = -ln(theta) / beta``. Two estimators of the same likelihood are implemented:

* ``"mle"`` — Baker (2015), Earthquake Spectra 31(1) 579–599, Eq. 11: maximise the binomial
  likelihood of the exceedance counts ``k_j`` of ``n_j`` cases at each IM level ``x_j``
  directly over (ln theta, ln beta) with BFGS (multiple-stripe data);
* ``"probit"`` — the probit GLM on ln IM fitted by iteratively reweighted least squares
  (Fisher scoring; McCullagh & Nelder 1989 §4.4) on case-level or count data (cloud data).

``method="auto"`` takes ``"mle"`` when the IM levels repeat (on average two or more cases per
level) and ``"probit"`` otherwise; both give the same estimate, and a test holds them to it.
Start values come from the data: a weighted least-squares probit line through the empirical
fractions ``Phi^-1((k + 1/2) / (n + 1))`` (Baker 2015 §3, method of moments on the probit
scale). Standard errors come from the observed information at the estimate and the delta
method. Confidence bands come from a bootstrap that resamples whole groups (a record and an
irregularity sample) so that a group's cases at every IM level move together; estimators given
the same ``random_state`` and ``group_levels`` draw the same resamples, which keeps Models 1–4
paired. Data with no finite maximum-likelihood estimate (nothing exceeds, everything exceeds,
one IM level, or a clean split of safe and unsafe cases) are reported as not identifiable with
the reason, never as a number.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import optimize, special, stats

from fragility.errors import UserInputError

_LOG_2PI_HALF = 0.5 * np.log(2.0 * np.pi)


# ---------------------------------------------------------------------------------------------
# the probit likelihood on ln IM, vectorised over a leading batch axis
# ---------------------------------------------------------------------------------------------

def _log_phi(eta):
    return -0.5 * eta * eta - _LOG_2PI_HALF


def _loglik(eta, n, k):
    """sum_j k_j ln Phi(eta_j) + (n_j - k_j) ln Phi(-eta_j)   (Baker 2015 Eq. 11, log form)."""
    return np.sum(k * special.log_ndtr(eta) + (n - k) * special.log_ndtr(-eta), axis=-1)


def _mills(eta):
    """(phi/Phi(eta), phi/Phi(-eta)), computed in logs so the tails stay finite."""
    lp = _log_phi(eta)
    return np.exp(lp - special.log_ndtr(eta)), np.exp(lp - special.log_ndtr(-eta))


def _score_eta(eta, n, k):
    """d loglik / d eta per level: k phi/Phi - (n - k) phi/(1 - Phi)."""
    lam1, lam2 = _mills(eta)
    return k * lam1 - (n - k) * lam2


def _observed_information(a, b, x, n, k):
    """-d2 loglik / d(a, b)^2 at (a, b) for eta = a + b x (the observed, not expected, information).

    d2 loglik / d eta2 = -k lam1 (eta + lam1) - (n - k) lam2 (lam2 - eta), lam1 = phi/Phi(eta),
    lam2 = phi/Phi(-eta).
    """
    eta = a + b * x
    lam1, lam2 = _mills(eta)
    h = k * lam1 * (eta + lam1) + (n - k) * lam2 * (lam2 - eta)
    return np.array([[np.sum(h), np.sum(h * x)], [np.sum(h * x), np.sum(h * x * x)]])


def start_values(x, n, k):
    """(a, b) of a weighted least-squares line through Phi^-1((k + 1/2)/(n + 1)) against x = ln IM."""
    x, n, k = (np.asarray(v, float) for v in (x, n, k))
    p = (k + 0.5) / (n + 1.0)
    z = special.ndtri(p)
    w = n
    xm = np.sum(w * x) / np.sum(w)
    sxx = np.sum(w * (x - xm) ** 2)
    b = np.sum(w * (x - xm) * (z - np.sum(w * z) / np.sum(w))) / sxx if sxx > 0 else np.nan
    if not np.isfinite(b) or b <= 0:  # flat or falling fractions: a gentle slope through the middle
        b = 1.0 / max(np.sqrt(sxx / np.sum(w)), 0.1) if sxx > 0 else 1.0
    a = np.sum(w * z) / np.sum(w) - b * xm
    return float(a), float(b)


def check_identifiable(x, n, k):
    """Reasons why (x, n, k) has no finite MLE, per problem of a batch; '' where the fit exists.

    ``x`` has shape (S,), ``n`` and ``k`` shape (..., S). The MLE of a probit on one regressor is
    finite exactly when the safe and unsafe cases overlap in x (Albert & Anderson 1984): some
    level with a safe case lies above some level with an unsafe case.
    """
    n = np.asarray(n, float)
    k = np.asarray(k, float)
    x = np.broadcast_to(np.asarray(x, float), n.shape)
    present = n > 0
    has_exc = present & (k > 0)
    has_safe = present & (k < n)
    tot_n, tot_k = n.sum(-1), k.sum(-1)
    n_levels = present.sum(-1)
    max_safe = np.where(has_safe, x, -np.inf).max(-1)
    min_exc = np.where(has_exc, x, np.inf).min(-1)
    max_exc = np.where(has_exc, x, -np.inf).max(-1)
    min_safe = np.where(has_safe, x, np.inf).min(-1)
    reasons = np.full(tot_n.shape, "", dtype=object)
    conditions = [
        (tot_n == 0, "no cases"),
        (tot_k == 0, "no case exceeds the limit state"),
        (tot_k == tot_n, "every case exceeds the limit state"),
        (n_levels < 2, "a single IM level: theta and beta cannot be separated"),
        (max_safe <= min_exc, "perfect separation: every safe case has a lower IM than every unsafe case (beta -> 0)"),
        (max_exc <= min_safe, "exceedance decreases with IM: every unsafe case has a lower IM than every safe case"),
    ]
    for cond, reason in reversed(conditions):  # the first matching condition wins
        reasons = np.where(cond, reason, reasons)
    return reasons


def irls_probit(x, n, k, a0, b0, tol=1e-10, max_iter=100):
    """Probit GLM of k ~ Binomial(n, Phi(a + b x)) by IRLS, for a batch of problems at once.

    ``x`` (S,), ``n``/``k`` (B, S), ``a0``/``b0`` (B,). Each step solves the weighted normal
    equations of the working response z = eta + (y - mu)/phi with weights
    w = n phi^2 / (mu (1 - mu)) (McCullagh & Nelder 1989 Eq. 4.22); written as the equivalent
    Fisher-scoring update, with step halving when the log-likelihood falls.
    Returns (a, b, n_iter, converged), arrays of shape (B,).
    """
    x = np.asarray(x, float)
    n = np.atleast_2d(np.asarray(n, float))
    k = np.atleast_2d(np.asarray(k, float))
    a = np.array(a0, float).reshape(-1).copy() * np.ones(n.shape[0])
    b = np.array(b0, float).reshape(-1).copy() * np.ones(n.shape[0])
    converged = np.zeros(n.shape[0], bool)
    failed = np.zeros(n.shape[0], bool)
    n_iter = np.zeros(n.shape[0], int)
    ll = _loglik(a[:, None] + b[:, None] * x, n, k)
    for _ in range(max_iter):
        active = ~converged & ~failed
        if not active.any():
            break
        n_iter[active] += 1
        eta = a[:, None] + b[:, None] * x
        lp = _log_phi(eta)
        # IRLS weights w = n phi^2 / (Phi(eta) Phi(-eta)) and score u = w (z - eta)
        w = n * np.exp(2.0 * lp - special.log_ndtr(eta) - special.log_ndtr(-eta))
        u = _score_eta(eta, n, k)
        s0, s1, s2 = w.sum(1), (w * x).sum(1), (w * x * x).sum(1)
        u0, u1 = u.sum(1), (u * x).sum(1)
        det = s0 * s2 - s1 * s1
        with np.errstate(divide="ignore", invalid="ignore"):
            da = (s2 * u0 - s1 * u1) / det
            db = (s0 * u1 - s1 * u0) / det
        bad = active & (~np.isfinite(da) | ~np.isfinite(db))
        failed |= bad
        da[bad] = 0.0
        db[bad] = 0.0
        step = np.ones_like(a)
        for _halving in range(30):
            a_new, b_new = a + step * da, b + step * db
            ll_new = _loglik(a_new[:, None] + b_new[:, None] * x, n, k)
            worse = active & (ll_new < ll - 1e-12 * np.abs(ll)) & ~bad
            if not worse.any():
                break
            step = np.where(worse, 0.5 * step, step)
        upd = active & ~bad
        change = np.abs(step * da) + np.abs(step * db)
        a = np.where(upd, a_new, a)
        b = np.where(upd, b_new, b)
        ll = np.where(upd, ll_new, ll)
        converged |= upd & (change < tol * (1.0 + np.abs(a) + np.abs(b)))
    return a, b, n_iter, converged


def mle_direct(x, n, k, a0, b0, tol=1e-10, max_iter=500):
    """Baker (2015) Eq. 11: maximise the binomial stripe likelihood over u = (ln theta, ln beta).

    Independent of :func:`irls_probit`: another parameterisation and a quasi-Newton optimiser
    (scipy BFGS) on the analytic gradient. Returns (a, b, n_iter, converged).
    """
    x, n, k = (np.asarray(v, float) for v in (x, n, k))
    scale = 1.0 / np.sum(n)

    def fun(u):
        ln_theta, ln_beta = u
        beta = np.exp(ln_beta)
        eta = (x - ln_theta) / beta
        g = _score_eta(eta, n, k)
        grad = np.array([np.sum(g) / beta, np.sum(g * eta)])  # -(d loglik/d u)
        return -_loglik(eta, n, k) * scale, grad * scale

    u0 = np.array([-a0 / b0, -np.log(b0)])
    res = optimize.minimize(fun, u0, jac=True, method="BFGS", options={"gtol": tol, "maxiter": max_iter})
    ln_theta, ln_beta = res.x
    b = np.exp(-ln_beta)
    grad_norm = np.max(np.abs(fun(res.x)[1]))
    converged = bool(np.all(np.isfinite(res.x)) and (res.success or grad_norm < 1e-7))
    return float(-ln_theta * b), float(b), int(res.nit), converged


def lognormal_mean_std(theta, beta):
    """Mean and standard deviation of IM for a lognormal with median theta and log-std beta.

    mean = theta exp(beta^2 / 2), std = mean sqrt(exp(beta^2) - 1) (the moments OpenQuake's
    continuous ``logncdf`` fragility functions take, NRML 0.5).
    """
    theta = np.asarray(theta, float)
    beta = np.asarray(beta, float)
    mean = theta * np.exp(0.5 * beta * beta)
    return mean, mean * np.sqrt(np.expm1(beta * beta))


# ---------------------------------------------------------------------------------------------
# the estimator
# ---------------------------------------------------------------------------------------------

def validate_counts(im, n, k, source="counts"):
    """Check count data (IM level, cases, exceedances); UserInputError on the first problem."""
    im, n, k = (np.asarray(v, float).reshape(-1) for v in (im, n, k))
    if not (len(im) == len(n) == len(k)):
        raise UserInputError(f"{source}: im, n and k must have the same length")
    if len(im) == 0:
        raise UserInputError(f"{source}: no rows")
    if not np.all(np.isfinite(im)) or np.any(im <= 0):
        raise UserInputError(f"{source}: im must be finite and > 0 (intensity in g)")
    if not np.all(np.isfinite(n)) or np.any(n < 0) or np.any(n != np.round(n)):
        raise UserInputError(f"{source}: n must be a non-negative integer")
    if not np.all(np.isfinite(k)) or np.any(k < 0) or np.any(k != np.round(k)):
        raise UserInputError(f"{source}: k must be a non-negative integer")
    if np.any(k > n):
        i = int(np.argmax(k > n))
        raise UserInputError(f"{source}: k > n at im = {im[i]:g} (k = {k[i]:g}, n = {n[i]:g})")
    return im, n, k


class LognormalFragility:
    """Fit P(exceed | IM) = Phi(ln(IM/theta)/beta) to exceedance data.

    Parameters
    ----------
    method : "auto" | "mle" | "probit"
        estimator (see the module docstring); "auto" picks "mle" for multiple-stripe data.
    n_bootstrap : int
        number of bootstrap resamples for confidence intervals and bands (0: none).
    ci_level : float
        two-sided level of every interval (0.90 gives 5 % and 95 % bounds).
    random_state : int | None
        seed of the bootstrap. Estimators with the same seed and ``group_levels`` draw the same
        group resamples (paired bootstrap across models).
    tol, max_iter : convergence tolerance and iteration limit of the optimiser.

    Fitted attributes: ``identifiable_``, ``reason_``, ``theta_``, ``beta_``, ``theta_se_``,
    ``beta_se_``, ``cov_`` (of ln theta and beta), ``intercept_``, ``slope_``, ``loglik_``,
    ``n_iter_``, ``converged_``, ``method_``, ``design_``, ``stripes_`` (im, n, k per level),
    ``gof_chi2_``, ``gof_dof_``, ``gof_p_``, ``ci_``, ``bootstrap_`` (B x 2: theta*, beta*;
    NaN where a resample had no finite fit), ``n_bootstrap_ok_``.
    """

    def __init__(self, method="auto", n_bootstrap=0, ci_level=0.90, random_state=None, tol=1e-10, max_iter=200):
        self.method = method
        self.n_bootstrap = n_bootstrap
        self.ci_level = ci_level
        self.random_state = random_state
        self.tol = tol
        self.max_iter = max_iter

    # -- fitting -------------------------------------------------------------------------------
    def fit(self, im, y, n=None, groups=None, group_levels=None):
        """Fit to exceedances ``y`` out of ``n`` cases at intensities ``im`` (``n`` = 1: one case a row).

        ``groups`` labels each row's bootstrap group (e.g. record and irregularity sample);
        ``group_levels`` fixes the list (and order) of groups resampled, so that estimators of
        paired models resample alike. Without groups, single cases are resampled (rows with
        n = 1) or cases within each row (count data).
        """
        if self.method not in ("auto", "mle", "probit"):
            raise ValueError(f"method must be 'auto', 'mle' or 'probit', not {self.method!r}")
        if not 0.0 < float(self.ci_level) < 1.0:
            raise ValueError("ci_level must lie in (0, 1)")
        im = np.asarray(im, float).reshape(-1)
        y = np.asarray(y, float).reshape(-1)
        n = np.ones_like(y) if n is None else np.asarray(n, float).reshape(-1)
        if len(im):
            validate_counts(im, n, y, source="fragility data")
        x = np.log(im) if len(im) else im
        xu, level = np.unique(x, return_inverse=True)
        nu = np.bincount(level, weights=n, minlength=len(xu))
        ku = np.bincount(level, weights=y, minlength=len(xu))
        self.stripes_ = pd.DataFrame({"im": np.exp(xu), "n": nu.astype(int), "k": ku.astype(int)})
        self.n_cases_ = int(nu.sum())
        self.n_exceed_ = int(ku.sum())
        self.design_ = "multiple-stripe" if len(xu) and self.n_cases_ >= 2 * len(xu) else "cloud"
        self.method_ = self.method if self.method != "auto" else ("mle" if self.design_ == "multiple-stripe" else "probit")
        self._reset()
        reason = str(check_identifiable(xu, nu, ku)) if len(xu) else "no cases"
        if reason:
            self.reason_ = reason
            return self
        a0, b0 = start_values(xu, nu, ku)
        if self.method_ == "mle":
            a, b, it, conv = mle_direct(xu, nu, ku, a0, b0, tol=self.tol, max_iter=self.max_iter)
        else:
            a, b, it, conv = (v[0] for v in irls_probit(xu, nu[None], ku[None], a0, b0, self.tol, self.max_iter))
        self.n_iter_, self.converged_ = int(it), bool(conv)
        if not conv or not np.isfinite(a) or not np.isfinite(b) or b <= 0:
            self.reason_ = "the likelihood maximisation did not converge to a finite estimate"
            return self
        info = _observed_information(a, b, xu, nu, ku)
        try:
            cov_ab = np.linalg.inv(info)
        except np.linalg.LinAlgError:
            cov_ab = np.full((2, 2), np.nan)
        if not np.all(np.isfinite(cov_ab)) or np.linalg.eigvalsh(info).min() <= 0:
            self.reason_ = "the observed information is singular at the estimate"
            return self
        self.identifiable_, self.reason_ = True, None
        self.intercept_, self.slope_ = float(a), float(b)
        self.theta_, self.beta_ = float(np.exp(-a / b)), float(1.0 / b)
        # delta method: (ln theta, beta) = (-a/b, 1/b)
        jac = np.array([[-1.0 / b, a / b**2], [0.0, -1.0 / b**2]])
        self.cov_ = jac @ cov_ab @ jac.T
        self.theta_se_ = self.theta_ * float(np.sqrt(self.cov_[0, 0]))
        self.beta_se_ = float(np.sqrt(self.cov_[1, 1]))
        eta = a + b * xu
        self.loglik_ = float(_loglik(eta, nu, ku))
        mu = special.ndtr(eta)
        if self.design_ == "multiple-stripe" and len(xu) > 2:
            self.gof_chi2_ = float(np.sum((ku - nu * mu) ** 2 / (nu * mu * (1.0 - mu))))
            self.gof_dof_ = len(xu) - 2
            self.gof_p_ = float(stats.chi2.sf(self.gof_chi2_, self.gof_dof_))
        z = stats.norm.ppf(0.5 + 0.5 * self.ci_level)
        se_ln_theta = np.sqrt(self.cov_[0, 0])
        self.ci_ = {
            "level": float(self.ci_level),
            "theta_wald": [float(self.theta_ * np.exp(-z * se_ln_theta)), float(self.theta_ * np.exp(z * se_ln_theta))],
            "beta_wald": [float(self.beta_ * np.exp(-z * self.beta_se_ / self.beta_)),
                          float(self.beta_ * np.exp(z * self.beta_se_ / self.beta_))],
            "theta_bootstrap": [np.nan, np.nan],
            "beta_bootstrap": [np.nan, np.nan],
            "n_bootstrap": int(self.n_bootstrap),
            "n_bootstrap_ok": 0,
        }
        if self.n_bootstrap:
            self._bootstrap(x, level, n, y, xu, nu, ku, groups, group_levels)
        return self

    def _reset(self):
        nan = float("nan")
        self.identifiable_, self.reason_ = False, None
        self.theta_ = self.beta_ = self.theta_se_ = self.beta_se_ = nan
        self.intercept_ = self.slope_ = self.loglik_ = nan
        self.cov_ = np.full((2, 2), nan)
        self.n_iter_, self.converged_ = 0, False
        self.gof_chi2_, self.gof_dof_, self.gof_p_ = nan, 0, nan
        self.ci_ = {"level": float(self.ci_level), "theta_wald": [nan, nan], "beta_wald": [nan, nan],
                    "theta_bootstrap": [nan, nan], "beta_bootstrap": [nan, nan],
                    "n_bootstrap": int(self.n_bootstrap), "n_bootstrap_ok": 0}
        self.bootstrap_ = np.full((0, 2), nan)
        self.n_bootstrap_ok_ = 0

    def _bootstrap(self, x, level, n, y, xu, nu, ku, groups, group_levels):
        rng = np.random.default_rng(self.random_state)
        n_boot = int(self.n_bootstrap)
        if groups is None and np.any(n != 1):
            # count data: resample the cases within each IM level
            nb = np.broadcast_to(nu, (n_boot, len(xu))).astype(float)
            kb = rng.binomial(nu.astype(int), ku / nu, size=(n_boot, len(xu))).astype(float)
        else:
            if groups is None:
                codes, n_groups = np.arange(len(x)), len(x)
            else:
                groups = np.asarray(groups).reshape(-1)
                levels = pd.unique(groups) if group_levels is None else np.asarray(group_levels)
                codes = pd.Index(levels).get_indexer(groups)
                if np.any(codes < 0):
                    raise ValueError("every group must be listed in group_levels")
                n_groups = len(levels)
            n_gu = np.zeros((n_groups, len(xu)))
            k_gu = np.zeros((n_groups, len(xu)))
            np.add.at(n_gu, (codes, level), n)
            np.add.at(k_gu, (codes, level), y)
            weights = rng.multinomial(n_groups, np.full(n_groups, 1.0 / n_groups), size=n_boot).astype(float)
            nb, kb = weights @ n_gu, weights @ k_gu
        ok = check_identifiable(xu, nb, kb) == ""
        theta_b = np.full(n_boot, np.nan)
        beta_b = np.full(n_boot, np.nan)
        if ok.any():
            a, b, _, conv = irls_probit(xu, nb[ok], kb[ok], self.intercept_, self.slope_, self.tol, self.max_iter)
            good = conv & (b > 0) & np.isfinite(a)
            idx = np.flatnonzero(ok)[good]
            theta_b[idx] = np.exp(-a[good] / b[good])
            beta_b[idx] = 1.0 / b[good]
        self.bootstrap_ = np.column_stack([theta_b, beta_b])
        self.n_bootstrap_ok_ = int(np.isfinite(theta_b).sum())
        self.ci_["n_bootstrap_ok"] = self.n_bootstrap_ok_
        if self.n_bootstrap_ok_:
            q = [50.0 * (1.0 - self.ci_level), 50.0 * (1.0 + self.ci_level)]
            self.ci_["theta_bootstrap"] = [float(v) for v in np.nanpercentile(theta_b, q)]
            self.ci_["beta_bootstrap"] = [float(v) for v in np.nanpercentile(beta_b, q)]

    # -- using the fit -------------------------------------------------------------------------
    def predict_proba(self, im):
        """P(exceed | im) of the fitted curve (NaN when not identifiable)."""
        im = np.asarray(im, float)
        if not self.identifiable_:
            return np.full(im.shape, np.nan)
        return special.ndtr(np.log(im / self.theta_) / self.beta_)

    def band(self, im, level=None):
        """Pointwise bootstrap percentile band (lo, hi) of P(exceed | im) at ``level`` (default ci_level)."""
        im = np.asarray(im, float)
        level = self.ci_level if level is None else level
        ok = np.isfinite(self.bootstrap_[:, 0]) if len(self.bootstrap_) else np.zeros(0, bool)
        if not ok.any():
            nan = np.full(im.shape, np.nan)
            return nan, nan.copy()
        theta_b, beta_b = self.bootstrap_[ok, 0], self.bootstrap_[ok, 1]
        p = special.ndtr(np.log(im.reshape(-1)[None, :] / theta_b[:, None]) / beta_b[:, None])
        lo, hi = np.percentile(p, [50.0 * (1.0 - level), 50.0 * (1.0 + level)], axis=0)
        return lo.reshape(im.shape), hi.reshape(im.shape)

    def summary(self) -> dict:
        """The fit as one flat dict (a row of the fragility table)."""
        s = self.stripes_
        return {
            "identifiable": bool(self.identifiable_),
            "reason": self.reason_,
            "theta": self.theta_,
            "beta": self.beta_,
            "theta_se": self.theta_se_,
            "beta_se": self.beta_se_,
            "cov_lntheta_beta": float(self.cov_[0, 1]),
            "ci_level": float(self.ci_level),
            "theta_wald_lo": self.ci_["theta_wald"][0],
            "theta_wald_hi": self.ci_["theta_wald"][1],
            "beta_wald_lo": self.ci_["beta_wald"][0],
            "beta_wald_hi": self.ci_["beta_wald"][1],
            "theta_boot_lo": self.ci_["theta_bootstrap"][0],
            "theta_boot_hi": self.ci_["theta_bootstrap"][1],
            "beta_boot_lo": self.ci_["beta_bootstrap"][0],
            "beta_boot_hi": self.ci_["beta_bootstrap"][1],
            "n_bootstrap": int(self.n_bootstrap),
            "n_bootstrap_ok": int(self.n_bootstrap_ok_),
            "n_cases": self.n_cases_,
            "n_exceed": self.n_exceed_,
            "n_stripes": int(len(s)),
            "im_levels": ";".join(f"{v:.6g}" for v in s["im"]),
            "n_per_stripe": ";".join(str(v) for v in s["n"]),
            "k_per_stripe": ";".join(str(v) for v in s["k"]),
            "im_min": float(s["im"].min()) if len(s) else float("nan"),
            "im_max": float(s["im"].max()) if len(s) else float("nan"),
            "design": self.design_,
            "method": self.method_,
            "loglik": self.loglik_,
            "n_iter": int(self.n_iter_),
            "converged": bool(self.converged_),
            "gof_chi2": self.gof_chi2_,
            "gof_dof": int(self.gof_dof_),
            "gof_p": self.gof_p_,
        }


# ---------------------------------------------------------------------------------------------
# curves per model x limit state x speed from a results table
# ---------------------------------------------------------------------------------------------

CURVE_KEYS = ("im_name", "speed_kmh", "limit_state", "model")


@dataclass
class CurveSet:
    """Fitted curves of a results table: ``table`` (one tidy row per curve) and the estimators.

    ``fits`` maps (im_name, speed_kmh, limit_state, model) to the fitted estimator; the
    bootstrap replicates of curves with equal (im_name, speed_kmh) come from the same group
    resamples, row for row (paired across models and limit states).
    """

    table: pd.DataFrame
    fits: dict = field(default_factory=dict)
    exceedance: object = None

    def records(self) -> list[dict]:
        """The curves as JSON-ready dicts (the ``curves`` list of ``fragility curves --json``)."""
        return [curve_record(row) for row in self.table.to_dict("records")]


def curve_record(row: dict, with_keys: bool = True) -> dict:
    """One curve of the fragility table in the JSON layout of ``fragility curves --json``."""
    out = {}
    if with_keys:
        out.update(model=int(row["model"]), limit_state=row["limit_state"], speed_kmh=float(row["speed_kmh"]),
                   im_name=row["im_name"])
    elif "limit_state" in row:
        out["limit_state"] = row["limit_state"]
    out.update(
        theta=row["theta"], beta=row["beta"], theta_se=row["theta_se"], beta_se=row["beta_se"],
        ci={
            "level": row["ci_level"],
            "theta_wald": [row["theta_wald_lo"], row["theta_wald_hi"]],
            "beta_wald": [row["beta_wald_lo"], row["beta_wald_hi"]],
            "theta_bootstrap": [row["theta_boot_lo"], row["theta_boot_hi"]],
            "beta_bootstrap": [row["beta_boot_lo"], row["beta_boot_hi"]],
            "n_bootstrap": row["n_bootstrap"],
            "n_bootstrap_ok": row["n_bootstrap_ok"],
        },
        n_cases=row["n_cases"], n_exceed=row["n_exceed"],
        stripes=[{"im": float(im), "n": int(n), "k": int(k)} for im, n, k in zip(
            _split(row["im_levels"], float), _split(row["n_per_stripe"], int), _split(row["k_per_stripe"], int))],
        identifiable=bool(row["identifiable"]), reason=row["reason"],
        design=row["design"], method=row["method"], loglik=row["loglik"], converged=bool(row["converged"]),
        gof={"chi2": row["gof_chi2"], "dof": row["gof_dof"], "p": row["gof_p"]},
    )
    if "n_excluded" in row:
        out["n_excluded"] = int(row["n_excluded"])
    return out


def _split(text, kind):
    return [kind(v) for v in str(text).split(";")] if text not in ("", None) and text == text else []


def _group_labels(table: pd.DataFrame) -> np.ndarray:
    return (table["record"].astype(str) + "\x1f" + table["irregularity_sample"].astype(str)).to_numpy()


def fit_curves(results: pd.DataFrame, limits=None, extra_limits=(), limit_states=None, method="auto",
               n_bootstrap=200, ci_level=0.90, random_state=0) -> CurveSet:
    """Fit one curve per (im_name, speed, limit state, model) of a results table.

    Exceedance follows :func:`fragility.exceedance.evaluate` (derailed exceed, diverged are
    excluded and counted in ``n_excluded``). Bootstrap groups are (record, irregularity_sample);
    within one (im_name, speed) every model and limit state uses the same group resamples.
    A model without cases or without a finite fit gets a row with ``identifiable`` False.
    """
    from fragility.exceedance import evaluate

    exc = evaluate(results, limits, extra_limits)
    names = list(limit_states) if limit_states else exc.limit_state_names
    unknown = [ls for ls in names if ls not in exc.limits]
    if unknown:
        raise UserInputError(f"unknown limit state(s) {unknown}; known: {exc.limit_state_names}")
    table = exc.table
    models = sorted(int(m) for m in results["model"].unique())
    blocks = sorted({(str(a), float(b)) for a, b in zip(results["im_name"], results["speed_kmh"])})
    seeds = np.random.default_rng(random_state).integers(0, 2**31 - 1, size=max(len(blocks), 1))
    rows, fits = [], {}
    for (im_name, speed), seed in zip(blocks, seeds):
        in_block = (results["im_name"] == im_name) & (results["speed_kmh"] == speed)
        levels = pd.unique(_group_labels(results.loc[in_block]))
        sub = table[(table["im_name"] == im_name) & (table["speed_kmh"] == speed)]
        for ls in names:
            for model in models:
                rows_m = sub[sub["model"] == model]
                est = LognormalFragility(method=method, n_bootstrap=n_bootstrap, ci_level=ci_level,
                                         random_state=int(seed))
                est.fit(rows_m["im"].to_numpy(float), rows_m[ls].to_numpy(float),
                        groups=_group_labels(rows_m), group_levels=levels)
                fits[(im_name, speed, ls, model)] = est
                row = {"model": model, "limit_state": ls, "speed_kmh": speed, "im_name": im_name}
                row.update(est.summary())
                row["n_excluded"] = int(((results["model"] == model) & in_block).sum()) - est.n_cases_
                lim = exc.limits[ls]
                row["limit"] = lim.limit if lim.limit is not None else float("nan")
                row["limit_column"] = lim.column if lim.column else "+".join(lim.members)
                row["limit_source"] = lim.source
                rows.append(row)
    return CurveSet(table=pd.DataFrame(rows), fits=fits, exceedance=exc)
