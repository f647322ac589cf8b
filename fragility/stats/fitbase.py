"""What every fitted fragility curve holds, whatever estimated it.

A fitted curve is P(exceed | IM = x) = Phi(ln(x / theta) / beta) (Baker 2015, Earthquake Spectra
31(1), Eq. 1) with standard errors (``cov_`` of ln theta and beta, Wald intervals) and bootstrap
replicates of (theta, beta) from the shared group resamples (:mod:`fragility.stats.bootstrap`),
which give percentile intervals and pointwise bands. Estimators subclass :class:`FitBase`, set
the estimate through ``_set_estimate`` and ``_set_bootstrap``, and add their own diagnostics in
``extra_summary``; a curve that is not lognormal (a cloud fit with collapse) overrides
``predict_proba`` and ``replicate_proba``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import special, stats

from fragility.stats.bootstrap import percentile_interval


class FitBase:
    """Common state of a fitted curve; see the module docstring.

    Fitted attributes: ``identifiable_``, ``reason_``, ``theta_``, ``beta_``, ``theta_se_``,
    ``beta_se_``, ``cov_``, ``ci_``, ``bootstrap_`` (B x 2, NaN where a replicate has no
    fit), ``n_bootstrap_ok_``, ``stripes_`` (im, n, k), ``n_cases_``, ``n_exceed_``, ``loglik_``,
    ``converged_``, ``n_iter_``, ``design_``, ``method_``.
    """

    #: the method's name in tables and JSON
    method_name = ""

    def __init__(self, n_bootstrap=0, ci_level=0.90, random_state=None):
        self.n_bootstrap = n_bootstrap
        self.ci_level = ci_level
        self.random_state = random_state

    def _reset(self, stripes=None) -> None:
        nan = float("nan")
        if not 0.0 < float(self.ci_level) < 1.0:
            raise ValueError("ci_level must lie in (0, 1)")
        self.stripes_ = (pd.DataFrame({"im": [], "n": [], "k": []}) if stripes is None
                         else pd.DataFrame(stripes)[["im", "n", "k"]].reset_index(drop=True))
        self.n_cases_ = int(self.stripes_["n"].sum())
        self.n_exceed_ = int(self.stripes_["k"].sum())
        self.design_ = "multiple-stripe" if len(self.stripes_) and self.n_cases_ >= 2 * len(self.stripes_) else "cloud"
        self.method_ = self.method_name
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

    def _set_estimate(self, theta: float, beta: float, cov: np.ndarray, converged: bool = True) -> None:
        """The point estimate and the covariance of (ln theta, beta); Wald intervals from it."""
        self.identifiable_, self.reason_ = True, None
        self.theta_, self.beta_, self.cov_ = float(theta), float(beta), np.asarray(cov, float)
        self.intercept_, self.slope_ = -np.log(self.theta_) / self.beta_, 1.0 / self.beta_
        self.converged_ = bool(converged)
        se_ln_theta = float(np.sqrt(self.cov_[0, 0]))
        self.theta_se_ = self.theta_ * se_ln_theta  # delta method
        self.beta_se_ = float(np.sqrt(self.cov_[1, 1]))
        z = stats.norm.ppf(0.5 + 0.5 * self.ci_level)
        rel = z * self.beta_se_ / self.beta_
        with np.errstate(over="ignore"):  # a barely determined fit may have an unbounded interval
            self.ci_["theta_wald"] = [self.theta_ * np.exp(-z * se_ln_theta), self.theta_ * np.exp(z * se_ln_theta)]
            self.ci_["beta_wald"] = [self.beta_ * np.exp(-rel), self.beta_ * np.exp(rel)]
        self._set_gof()

    def _set_gof(self) -> None:
        """Pearson chi-square of the stripe counts against the fitted curve (multiple-stripe data)."""
        s = self.stripes_
        if self.design_ != "multiple-stripe" or len(s) <= 2:
            return
        n, k = s["n"].to_numpy(float), s["k"].to_numpy(float)
        mu = np.clip(self.predict_proba(s["im"].to_numpy(float)), 1e-12, 1 - 1e-12)
        self.gof_chi2_ = float(np.sum((k - n * mu) ** 2 / (n * mu * (1.0 - mu))))
        self.gof_dof_ = len(s) - 2
        self.gof_p_ = float(stats.chi2.sf(self.gof_chi2_, self.gof_dof_))

    def _set_bootstrap(self, theta_b: np.ndarray, beta_b: np.ndarray) -> None:
        self.bootstrap_ = np.column_stack([theta_b, beta_b]).astype(float)
        self.n_bootstrap_ok_ = int(np.isfinite(self.bootstrap_[:, 0]).sum())
        self.ci_["n_bootstrap_ok"] = self.n_bootstrap_ok_
        self.ci_["theta_bootstrap"] = percentile_interval(self.bootstrap_[:, 0], self.ci_level)
        self.ci_["beta_bootstrap"] = percentile_interval(self.bootstrap_[:, 1], self.ci_level)

    # -- using the fit -------------------------------------------------------------------------
    def predict_proba(self, im):
        """P(exceed | im) of the fitted curve (NaN when not identifiable)."""
        im = np.asarray(im, float)
        if not self.identifiable_:
            return np.full(im.shape, np.nan)
        return special.ndtr(np.log(im / self.theta_) / self.beta_)

    def replicate_proba(self, im: np.ndarray) -> np.ndarray:
        """(R, len(im)) curves of the finite bootstrap replicates."""
        ok = np.isfinite(self.bootstrap_[:, 0]) if len(self.bootstrap_) else np.zeros(0, bool)
        theta_b, beta_b = self.bootstrap_[ok, 0], self.bootstrap_[ok, 1]
        return special.ndtr(np.log(im[None, :] / theta_b[:, None]) / beta_b[:, None])

    def band(self, im, level=None):
        """Pointwise bootstrap percentile band (lo, hi) of P(exceed | im) at ``level`` (default ci_level)."""
        im = np.asarray(im, float)
        level = self.ci_level if level is None else level
        p = self.replicate_proba(im.reshape(-1)) if self.identifiable_ else np.zeros((0, im.size))
        if not len(p):
            nan = np.full(im.shape, np.nan)
            return nan, nan.copy()
        lo, hi = np.percentile(p, [50.0 * (1.0 - level), 50.0 * (1.0 + level)], axis=0)
        return lo.reshape(im.shape), hi.reshape(im.shape)

    def extra_summary(self) -> dict:
        """Method-specific columns of the fragility table."""
        return {}

    def summary(self) -> dict:
        """The fit as one flat dict (a row of the fragility table)."""
        s = self.stripes_
        row = {
            "identifiable": bool(self.identifiable_), "reason": self.reason_,
            "theta": self.theta_, "beta": self.beta_, "theta_se": self.theta_se_, "beta_se": self.beta_se_,
            "cov_lntheta_beta": float(self.cov_[0, 1]), "ci_level": float(self.ci_level),
            "theta_wald_lo": self.ci_["theta_wald"][0], "theta_wald_hi": self.ci_["theta_wald"][1],
            "beta_wald_lo": self.ci_["beta_wald"][0], "beta_wald_hi": self.ci_["beta_wald"][1],
            "theta_boot_lo": self.ci_["theta_bootstrap"][0], "theta_boot_hi": self.ci_["theta_bootstrap"][1],
            "beta_boot_lo": self.ci_["beta_bootstrap"][0], "beta_boot_hi": self.ci_["beta_bootstrap"][1],
            "n_bootstrap": int(self.n_bootstrap), "n_bootstrap_ok": int(self.n_bootstrap_ok_),
            "n_cases": self.n_cases_, "n_exceed": self.n_exceed_, "n_stripes": int(len(s)),
            "im_levels": ";".join(f"{v:.6g}" for v in s["im"]),
            "n_per_stripe": ";".join(str(int(v)) for v in s["n"]),
            "k_per_stripe": ";".join(str(int(v)) for v in s["k"]),
            "im_min": float(s["im"].min()) if len(s) else float("nan"),
            "im_max": float(s["im"].max()) if len(s) else float("nan"),
            "design": self.design_, "method": self.method_, "loglik": self.loglik_,
            "n_iter": int(self.n_iter_), "converged": bool(self.converged_),
            "gof_chi2": self.gof_chi2_, "gof_dof": int(self.gof_dof_), "gof_p": self.gof_p_,
            "p_per_stripe": ";".join(f"{v:.6g}" for v in self.predict_proba(s["im"].to_numpy(float))),
            "max_stripe_gap": self.max_stripe_gap(),
        }
        row.update(self.extra_summary())
        return row

    def max_stripe_gap(self) -> float:
        """Largest |P_fit(IM_j) - k_j / n_j| over the stripes (NaN when not identifiable)."""
        s = self.stripes_[self.stripes_["n"] > 0]
        if not self.identifiable_ or not len(s):
            return float("nan")
        frac = s["k"].to_numpy(float) / s["n"].to_numpy(float)
        return float(np.max(np.abs(self.predict_proba(s["im"].to_numpy(float)) - frac)))
