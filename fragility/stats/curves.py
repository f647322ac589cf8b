"""Lognormal fragility curves: fit / predict, standard errors, group bootstrap (docs/design.md §4).

The model (docs/physics.md §9, Baker 2015 Eq. 1)::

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
from scipy import optimize, special

from fragility.errors import UserInputError
from fragility.stats.bootstrap import group_codes, group_weights
from fragility.stats.firth import fit_firth, separation_bracket
from fragility.stats.fitbase import FitBase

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


class LognormalFragility(FitBase):
    """Fit P(exceed | IM) = Phi(ln(IM/theta)/beta) to exceedance counts per stripe.

    Parameters
    ----------
    method : "auto" | "mle" | "probit" | "firth"
        estimator (see the module docstring); "auto" picks "mle" for multiple-stripe data;
        "firth" maximises the Jeffreys-penalised likelihood (:mod:`fragility.stats.firth`),
        which stays finite when safe and unsafe cases separate.
    n_bootstrap : int
        number of bootstrap resamples for confidence intervals and bands (0: none).
    ci_level : float
        two-sided level of every interval (0.90 gives 5 % and 95 % bounds).
    random_state : int | None
        seed of the bootstrap. Estimators with the same seed and ``group_levels`` draw the same
        group resamples (paired bootstrap across models).
    tol, max_iter : convergence tolerance and iteration limit of the optimiser.

    Fitted attributes: those of :class:`fragility.stats.fitbase.FitBase`, plus ``method_``
    (the estimator used), ``theta_bracket_`` (what the stripes alone say about theta where no
    MLE exists: :func:`fragility.stats.firth.separation_bracket`).
    """

    def __init__(self, method="auto", n_bootstrap=0, ci_level=0.90, random_state=None, tol=1e-10, max_iter=200):
        super().__init__(n_bootstrap=n_bootstrap, ci_level=ci_level, random_state=random_state)
        self.method = method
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
        if self.method not in ("auto", "mle", "probit", "firth"):
            raise ValueError(f"method must be 'auto', 'mle', 'probit' or 'firth', not {self.method!r}")
        im = np.asarray(im, float).reshape(-1)
        y = np.asarray(y, float).reshape(-1)
        n = np.ones_like(y) if n is None else np.asarray(n, float).reshape(-1)
        if len(im):
            validate_counts(im, n, y, source="fragility data")
        x = np.log(im) if len(im) else im
        xu, level = np.unique(x, return_inverse=True)
        nu = np.bincount(level, weights=n, minlength=len(xu))
        ku = np.bincount(level, weights=y, minlength=len(xu))
        self._reset(pd.DataFrame({"im": np.exp(xu), "n": nu.astype(int), "k": ku.astype(int)}))
        self.method_ = self.method if self.method != "auto" else ("mle" if self.design_ == "multiple-stripe" else "probit")
        self.theta_bracket_ = separation_bracket(np.exp(xu), nu, ku) if len(xu) else (float("nan"), float("nan"))
        reason = str(check_identifiable(xu, nu, ku)) if len(xu) else "no cases"
        if self.method_ == "firth" and reason.startswith(("perfect separation", "exceedance decreases")):
            reason = ""  # the penalised estimate exists under separation
        if reason:
            self.reason_ = reason
            return self
        a0, b0 = start_values(xu, nu, ku)
        if self.method_ == "mle":
            a, b, it, conv = mle_direct(xu, nu, ku, a0, b0, tol=self.tol, max_iter=self.max_iter)
        elif self.method_ == "firth":
            a, b, conv, _ = (v[0] for v in fit_firth(xu, nu[None], ku[None], [a0, min(b0, 1.0 / 0.05)]))
            it = 0
        else:
            a, b, it, conv = (v[0] for v in irls_probit(xu, nu[None], ku[None], a0, b0, self.tol, self.max_iter))
        self.n_iter_ = int(it)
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
        # delta method: (ln theta, beta) = (-a/b, 1/b)
        jac = np.array([[-1.0 / b, a / b**2], [0.0, -1.0 / b**2]])
        self._set_estimate(np.exp(-a / b), 1.0 / b, jac @ cov_ab @ jac.T, converged=conv)
        self.intercept_, self.slope_ = float(a), float(b)
        self.loglik_ = float(_loglik(a + b * xu, nu, ku))
        if self.n_bootstrap:
            self._bootstrap(x, level, n, y, xu, nu, ku, groups, group_levels)
        return self

    def _bootstrap(self, x, level, n, y, xu, nu, ku, groups, group_levels):
        n_boot = int(self.n_bootstrap)
        if groups is None and np.any(n != 1):
            # count data: resample the cases within each IM level
            rng = np.random.default_rng(self.random_state)
            nb = np.broadcast_to(nu, (n_boot, len(xu))).astype(float)
            kb = rng.binomial(nu.astype(int), ku / nu, size=(n_boot, len(xu))).astype(float)
        else:
            if groups is None:
                codes, n_groups = np.arange(len(x)), len(x)
            else:
                codes, n_groups = group_codes(groups, group_levels)
            n_gu = np.zeros((n_groups, len(xu)))
            k_gu = np.zeros((n_groups, len(xu)))
            np.add.at(n_gu, (codes, level), n)
            np.add.at(k_gu, (codes, level), y)
            weights = group_weights(n_groups, n_boot, self.random_state)
            nb, kb = weights @ n_gu, weights @ k_gu
        theta_b = np.full(n_boot, np.nan)
        beta_b = np.full(n_boot, np.nan)
        if self.method_ == "firth":
            ok = (kb.sum(1) > 0) & (kb.sum(1) < nb.sum(1)) & ((nb > 0).sum(1) >= 2)
            if ok.any():
                a, b, conv, _ = fit_firth(xu, nb[ok], kb[ok], np.tile([self.intercept_, self.slope_], (ok.sum(), 1)))
        else:
            ok = check_identifiable(xu, nb, kb) == ""
            if ok.any():
                a, b, _, conv = irls_probit(xu, nb[ok], kb[ok], self.intercept_, self.slope_, self.tol, self.max_iter)
        if ok.any():
            good = conv & (b > 0) & np.isfinite(a)
            idx = np.flatnonzero(ok)[good]
            theta_b[idx] = np.exp(-a[good] / b[good])
            beta_b[idx] = 1.0 / b[good]
        self._set_bootstrap(theta_b, beta_b)

    def extra_summary(self) -> dict:
        lo, hi = self.theta_bracket_
        return {"method": "msa-firth" if self.method_ == "firth" else "msa", "estimator": self.method_,
                "theta_bracket_lo": lo, "theta_bracket_hi": hi}


# ---------------------------------------------------------------------------------------------
# curves per profile pair x model x limit state x speed from a results table
# ---------------------------------------------------------------------------------------------

#: what identifies one curve: the keys of ``CurveSet.fits`` and the key columns of its table, in this order
CURVE_KEYS = ("im_name", "speed_kmh", "wheel_profile", "rail_profile", "limit_state", "model")


def profile_pairs(results: pd.DataFrame) -> list[tuple[str, str]]:
    """The (wheel_profile, rail_profile) pairs of a results table in campaign order.

    Campaign order is the order of each pair's lowest ``case_id`` (the campaign numbers its
    first pair first), so the first pair is the reference of the cross-pair comparison
    (:func:`fragility.stats.compare.profile_pair_differences`). A table without the profile
    columns ran the default pair (:func:`fragility.campaign.schema.with_default_profiles`).
    """
    from fragility.campaign.schema import PROFILE_COLUMNS, with_default_profiles

    table = with_default_profiles(results)
    cols = list(PROFILE_COLUMNS)
    if "case_id" in table.columns and len(table):
        first = table.groupby(cols, sort=False)["case_id"].min().sort_values(kind="stable")
        return [(str(w), str(r)) for w, r in first.index]
    return [(str(w), str(r)) for w, r in table[cols].drop_duplicates().itertuples(index=False)]


@dataclass
class CurveSet:
    """Fitted curves of a results table: ``table`` (one tidy row per curve) and the estimators.

    ``fits`` maps :data:`CURVE_KEYS` (im_name, speed_kmh, wheel_profile, rail_profile,
    limit_state, model) to the fitted estimator; the bootstrap replicates of curves with equal
    (im_name, speed_kmh) come from the same group resamples, row for row (paired across models,
    profile pairs and limit states; Efron & Tibshirani 1993 ch. 6, docs/design.md §4).
    """

    table: pd.DataFrame
    fits: dict = field(default_factory=dict)
    exceedance: object = None
    notes: list = field(default_factory=list)
    #: the (wheel_profile, rail_profile) pairs fitted, in campaign order (the first is the reference)
    profile_pairs: list = field(default_factory=list)

    def labelled_table(self) -> tuple[pd.DataFrame, bool]:
        """(the curve table, whether it holds several profile pairs); with several, a
        ``profile_pair`` column names each row's pair as tables and figures do (``wheel/rail``)."""
        from fragility.campaign.schema import profile_pair_label

        if len(self.profile_pairs) < 2:
            return self.table, False
        labels = [profile_pair_label(w, r) for w, r in zip(self.table["wheel_profile"], self.table["rail_profile"])]
        return self.table.assign(profile_pair=labels), True

    def records(self) -> list[dict]:
        """The curves as JSON-ready dicts (the ``curves`` list of ``fragility curves --json``)."""
        return [curve_record(row) for row in self.table.to_dict("records")]


def curve_record(row: dict, with_keys: bool = True) -> dict:
    """One curve of the fragility table in the JSON layout of ``fragility curves --json``."""
    out = {}
    if with_keys:
        out.update(model=int(row["model"]), limit_state=row["limit_state"], speed_kmh=float(row["speed_kmh"]),
                   im_name=row["im_name"])
        out.update({key: row[key] for key in ("wheel_profile", "rail_profile") if key in row})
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
        stripes=[{"im": float(im), "n": int(n), "k": int(k), "p_fit": p} for im, n, k, p in zip(
            _split(row["im_levels"], float), _split(row["n_per_stripe"], int), _split(row["k_per_stripe"], int),
            _split(row.get("p_per_stripe", ""), float))],
        max_stripe_gap=row.get("max_stripe_gap", float("nan")),
        identifiable=bool(row["identifiable"]), reason=row["reason"],
        design=row["design"], method=row["method"], method_reason=row.get("method_reason"),
        loglik=row["loglik"], converged=bool(row["converged"]),
        gof={"chi2": row["gof_chi2"], "dof": row["gof_dof"], "p": row["gof_p"]},
        details={key: row[key] for key in METHOD_DETAILS if key in row and row[key] == row[key]},
    )
    if "n_excluded" in row:
        out["n_excluded"] = int(row["n_excluded"])
    return out


#: method-specific columns of the fragility table, shown under ``details`` in the JSON
METHOD_DETAILS = ("estimator", "theta_bracket_lo", "theta_bracket_hi", "n_capacity_exact", "n_capacity_interval",
                  "n_censored_left", "n_censored_right", "psdm_a", "psdm_b", "psdm_sigma", "r2", "normality_p",
                  "n_regression", "n_collapse")


def _split(text, kind):
    return [kind(v) for v in str(text).split(";")] if text not in ("", None) and text == text else []


def _group_labels(table: pd.DataFrame) -> np.ndarray:
    return (table["record"].astype(str) + "\x1f" + table["irregularity_sample"].astype(str)).to_numpy()


def fit_curves(results: pd.DataFrame, limits=None, extra_limits=(), limit_states=None, method="auto",
               n_bootstrap=200, ci_level=0.90, random_state=0) -> CurveSet:
    """Fit one curve per (im_name, speed, profile pair, limit state, model) of a results table.

    ``method`` is one of :data:`fragility.stats.methods.METHODS` (``auto``: the first method
    the design supports for every model of a profile pair; a named method falls back, flagged,
    where it cannot fit). Exceedance follows :func:`fragility.stats.limit_states.evaluate`
    (derailed exceed, diverged are excluded and counted in ``n_excluded``). Bootstrap groups are
    (record, irregularity_sample), the same under every pair and model; within one (im_name,
    speed) every profile pair, model, limit state and method uses the same group resamples, so
    differences between models and between pairs are paired (common random numbers, Efron &
    Tibshirani 1993; docs/design.md §4). Every row names its ``method`` and ``method_reason``;
    ``notes`` holds what a reader must know about the choice (e.g. models fitted by different
    methods). Pairs come in campaign order (:func:`profile_pairs`).
    """
    from fragility.campaign.schema import with_default_profiles
    from fragility.stats.limit_states import evaluate
    from fragility.stats.methods import METHODS

    results = with_default_profiles(results)
    if method not in METHODS and method not in ("mle", "probit"):
        raise UserInputError(f"unknown fragility method {method!r}; choose one of {', '.join(METHODS)}")
    method = "msa" if method == "mle" else method
    exc = evaluate(results, limits, extra_limits)
    names = list(limit_states) if limit_states else exc.limit_state_names
    unknown = [ls for ls in names if ls not in exc.limits]
    if unknown:
        raise UserInputError(f"unknown limit state(s) {unknown}; known: {exc.limit_state_names}")
    pairs = profile_pairs(results)
    blocks = sorted({(str(a), float(b)) for a, b in zip(results["im_name"], results["speed_kmh"])})
    seeds = np.random.default_rng(random_state).integers(0, 2**31 - 1, size=max(len(blocks), 1))
    rows, fits, notes = [], {}, []
    for (im_name, speed), seed in zip(blocks, seeds):
        in_block = ((results["im_name"] == im_name) & (results["speed_kmh"] == speed)).to_numpy()
        options = {"n_bootstrap": n_bootstrap, "ci_level": ci_level, "random_state": int(seed)}
        # one ordered group list for the whole block: every pair and model resamples alike
        levels = pd.unique(_group_labels(results.loc[in_block]))
        for pair in pairs:
            block = _CurveBlock(results, exc, (im_name, speed) + pair, in_block, len(pairs) > 1)
            if not len(block.case_models):
                continue  # this pair ran no case of the block
            for ls in names:
                block_rows, block_fits, note = block.fit(ls, method, options, levels)
                rows += block_rows
                fits.update(block_fits)
                if note:
                    notes.append(note)
    return CurveSet(table=pd.DataFrame(rows), fits=fits, exceedance=exc, notes=notes, profile_pairs=pairs)


class _CurveBlock:
    """The cases of one (im_name, speed, wheel_profile, rail_profile) block, fitted limit state by limit state."""

    def __init__(self, results, exc, key, in_block, several_pairs: bool):
        self.exc, self.key, self.several_pairs = exc, key, several_pairs
        im_name, speed, wheel, rail = key
        in_pair = ((results["wheel_profile"] == wheel) & (results["rail_profile"] == rail)).to_numpy()
        self.models = sorted(int(m) for m in results.loc[in_pair, "model"].unique())
        self.case_models = results["model"].to_numpy()[in_block & in_pair]  # every case of the block, diverged too
        table = exc.table
        self.sel = ((table["im_name"] == im_name) & (table["speed_kmh"] == speed) & (table["wheel_profile"] == wheel)
                    & (table["rail_profile"] == rail))

    def fit(self, ls, method, options, levels):
        """(rows of the fragility table, {CURVE_KEYS: estimator}, note) of limit state ``ls``."""
        from fragility.campaign.schema import profile_pair_label
        from fragility.stats.methods import CurveData, fit_limit_state

        table, ratios = self.exc.table, self.exc.ratios
        im_name, speed, wheel, rail = self.key
        data = {}
        for model in self.models:
            pick = (self.sel & (table["model"] == model)).to_numpy()
            rows_m = table[pick]
            data[model] = CurveData(im=rows_m["im"].to_numpy(float), exceeded=rows_m[ls].to_numpy(bool),
                                    ratio=ratios[ls].to_numpy(float)[pick], collapsed=rows_m["derailed"].to_numpy(bool),
                                    groups=_group_labels(rows_m))
        ls_fits, chosen, note = fit_limit_state(data, method, options, group_levels=levels)
        where = f" for {profile_pair_label(wheel, rail)}" if self.several_pairs else ""
        note = f"{ls} at {speed:g} km/h{where}: {note}" if note else ""
        rows, fits = [], {}
        lim = self.exc.limits[ls]
        for model in self.models:
            est = ls_fits[model]
            fits[(im_name, speed, wheel, rail, ls, model)] = est
            row = {"model": model, "limit_state": ls, "speed_kmh": speed, "im_name": im_name,
                   "wheel_profile": wheel, "rail_profile": rail}
            row.update(est.summary())
            row["method"], row["method_reason"] = chosen[model]
            row["n_excluded"] = int((self.case_models == model).sum()) - est.n_cases_
            row["limit"] = lim.limit if lim.limit is not None else float("nan")
            row["limit_column"] = lim.column if lim.column else "+".join(lim.members)
            row["limit_source"] = lim.source
            rows.append(row)
        return rows, fits, note
