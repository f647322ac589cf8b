"""Lognormal fragility fits: recovery, estimator agreement, identifiability, bootstrap coverage.

References: Baker (2015) Earthquake Spectra 31(1) 579-599 (binomial stripe likelihood, Eq. 11);
McCullagh & Nelder (1989) §4.4 (probit GLM by IRLS); Albert & Anderson (1984) (existence of the
MLE under separation); Efron & Tibshirani (1993) ch. 13 (percentile bootstrap intervals).
"""

import numpy as np
import pytest
from scipy import stats
from scipy.special import ndtr

from fragility.campaign import schema as rs
from fragility.stats.curves import LognormalFragility, fit_curves, irls_probit, lognormal_mean_std, start_values

THETA, BETA = 0.45, 0.4
IM = np.array([0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0])
N_UNEQUAL = np.array([20, 35, 50, 60, 50, 30, 15])


def _draw(seed, n=N_UNEQUAL, theta=THETA, beta=BETA, im=IM):
    rng = np.random.default_rng(seed)
    return rng.binomial(n, ndtr(np.log(im / theta) / beta))


def test_mle_recovers_known_theta_beta_within_standard_errors():
    """Baker 2015 Eq. 11 on stripes with unequal n (260 cases): |estimate - truth| < 3 SE for theta and beta."""
    k = _draw(11)
    fit = LognormalFragility(method="mle").fit(IM, k, n=N_UNEQUAL)
    assert fit.identifiable_ and fit.converged_ and fit.method_ == "mle" and fit.design_ == "multiple-stripe"
    assert abs(fit.theta_ - THETA) < 3 * fit.theta_se_
    assert abs(fit.beta_ - BETA) < 3 * fit.beta_se_
    assert 0.01 < fit.theta_se_ < 0.05 and 0.02 < fit.beta_se_ < 0.1


def test_stripe_mle_equals_probit_irls():
    """The binomial stripe MLE (BFGS on ln theta, ln beta) and the probit GLM (IRLS on a, b) are one model: agree to 1e-4."""
    for seed in range(5):
        k = _draw(seed)
        mle = LognormalFragility(method="mle").fit(IM, k, n=N_UNEQUAL)
        glm = LognormalFragility(method="probit").fit(IM, k, n=N_UNEQUAL)
        assert abs(mle.theta_ - glm.theta_) / glm.theta_ < 1e-4
        assert abs(mle.beta_ - glm.beta_) / glm.beta_ < 1e-4
        assert abs(mle.theta_se_ - glm.theta_se_) / glm.theta_se_ < 1e-4
        # the same data as one row per case (cloud layout) gives the same fit
        im_cases = np.repeat(IM, N_UNEQUAL)
        y_cases = np.concatenate([np.r_[np.ones(kk), np.zeros(nn - kk)] for kk, nn in zip(k, N_UNEQUAL)])
        cases = LognormalFragility(method="probit").fit(im_cases, y_cases)
        assert abs(cases.theta_ - mle.theta_) / mle.theta_ < 1e-4 and abs(cases.beta_ - mle.beta_) / mle.beta_ < 1e-4


def test_observed_information_standard_errors_are_calibrated():
    """Over 400 replicate data sets the spread of ln(theta_hat) and beta_hat matches the mean SE within 12 %."""
    n = N_UNEQUAL
    k = np.array([_draw(100 + r) for r in range(400)], float)
    a0, b0 = start_values(np.log(IM), n, k[0])
    a, b, _, conv = irls_probit(np.log(IM), np.broadcast_to(n, k.shape), k, a0, b0)
    assert conv.all()
    ln_theta, beta = -a / b, 1 / b
    ses = [LognormalFragility(method="probit").fit(IM, kk, n=n) for kk in k[:60]]
    se_ln_theta = np.mean([f.theta_se_ / f.theta_ for f in ses])
    se_beta = np.mean([f.beta_se_ for f in ses])
    assert abs(ln_theta.std() / se_ln_theta - 1) < 0.12
    assert abs(beta.std() / se_beta - 1) < 0.12
    assert abs(np.exp(np.median(ln_theta)) - THETA) < 0.01


def test_start_values_come_from_the_data():
    """Start values are a probit line through the empirical fractions, so a median of 3 g (far from 0.8) still fits."""
    im = np.array([1.0, 2.0, 3.0, 4.0, 6.0])
    n = np.full(5, 200)
    k = _draw(5, n=n, theta=3.0, beta=0.3, im=im)
    a0, b0 = start_values(np.log(im), n, k)
    assert abs(np.exp(-a0 / b0) - 3.0) < 0.3 and abs(1 / b0 - 0.3) < 0.1
    fit = LognormalFragility().fit(im, k, n=n)
    assert abs(fit.theta_ - 3.0) < 3 * fit.theta_se_ and abs(fit.beta_ - 0.3) < 3 * fit.beta_se_


@pytest.mark.parametrize("k, reason", [
    ([0, 0, 0, 0, 0, 0, 0], "no case exceeds"),
    ([20, 35, 50, 60, 50, 30, 15], "every case exceeds"),
    ([0, 0, 0, 60, 50, 30, 15], "perfect separation"),
    ([0, 0, 0, 7, 50, 30, 15], "perfect separation"),  # quasi-complete: the only mixed stripe sits on the split
    ([20, 35, 0, 0, 0, 0, 0], "decreases"),
])
def test_data_without_finite_fit_are_not_identifiable(k, reason):
    """Albert & Anderson 1984: no finite MLE without overlap; reported with a reason and NaN, never a number."""
    fit = LognormalFragility(n_bootstrap=10).fit(IM, np.array(k), n=N_UNEQUAL)
    assert not fit.identifiable_ and reason in fit.reason_
    assert np.isnan(fit.theta_) and np.isnan(fit.beta_) and np.isnan(fit.theta_se_)
    assert np.isnan(fit.predict_proba([0.3])).all()


def test_single_level_is_not_identifiable():
    """One IM level fixes Phi(ln(x/theta)/beta) only: theta and beta cannot be separated."""
    fit = LognormalFragility().fit([0.3, 0.3, 0.3], [1, 0, 1])
    assert not fit.identifiable_ and "single IM level" in fit.reason_


def test_bootstrap_band_covers_true_curve_about_ninety_percent():
    """Efron & Tibshirani ch. 13: 200 draws x 200 group resamples, 100 groups x 8 stripes (800 cases).

    Pointwise 90 % percentile bands at IM = 0.3, 0.45, 0.7 g and the theta and beta intervals each
    cover the truth in 0.90 +- 0.05 of draws (Monte-Carlo standard error 0.021 for 200 draws;
    2000 draws gave 0.88, 0.89, 0.88, 0.89, 0.87).
    """
    im_levels = np.array([0.15, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0])
    n_groups = 100
    groups = np.repeat(np.arange(n_groups), len(im_levels))
    im = np.tile(im_levels, n_groups)
    p = ndtr(np.log(im / THETA) / BETA)
    at = np.array([0.3, 0.45, 0.7])
    truth = ndtr(np.log(at / THETA) / BETA)
    hits = np.zeros(5)
    n_draws = 200
    for d in range(n_draws):
        rng = np.random.default_rng([0, d])
        y = (rng.random(len(im)) < p).astype(float)
        fit = LognormalFragility(n_bootstrap=200, random_state=[0, d, 1]).fit(im, y, groups=groups)
        lo, hi = fit.band(at)
        hits[:3] += (lo <= truth) & (truth <= hi)
        lo_t, hi_t = fit.ci_["theta_bootstrap"]
        lo_b, hi_b = fit.ci_["beta_bootstrap"]
        hits[3] += lo_t <= THETA <= hi_t
        hits[4] += lo_b <= BETA <= hi_b
    coverage = hits / n_draws
    assert np.all(np.abs(coverage - 0.90) <= 0.05), coverage


def test_wald_interval_uses_the_delta_method():
    """theta CI = theta exp(+-z SE(ln theta)) with SE(theta) = theta SE(ln theta) (delta method)."""
    fit = LognormalFragility(ci_level=0.9).fit(IM, _draw(3), n=N_UNEQUAL)
    z = stats.norm.ppf(0.95)
    lo, hi = fit.ci_["theta_wald"]
    np.testing.assert_allclose([lo, hi], fit.theta_ * np.exp(np.array([-z, z]) * fit.theta_se_ / fit.theta_), rtol=1e-12)
    assert np.isclose(np.sqrt(fit.cov_[0, 0]) * fit.theta_, fit.theta_se_)


def test_curves_per_model_with_one_model_never_exceeding():
    """Stripe MLE (cases independent across stripes, as the binomial likelihood assumes): a model with no
    exceedance is not identifiable; the other models' curves are still fitted and recovered."""
    theta = {1: 0.3, 2: 0.4, 3: 1e6}
    beta = {1: 0.4, 2: 0.4, 3: 0.4}
    results = rs.synthetic_results(theta, beta, n_records=10, n_irregularity=6,
                                   im_levels=(0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0), seed=4)
    curves = fit_curves(results, limit_states=["qp"], method="msa", n_bootstrap=50, random_state=1)
    t = curves.table.set_index("model")
    assert not t.loc[3, "identifiable"] and t.loc[3, "reason"] == "no case exceeds the limit state"
    assert np.isnan(t.loc[3, "theta"])
    for m in (1, 2):
        assert t.loc[m, "identifiable"]
        assert abs(t.loc[m, "theta"] - theta[m]) < 3 * t.loc[m, "theta_se"]
        assert abs(t.loc[m, "beta"] - beta[m]) < 3 * t.loc[m, "beta_se"]
        assert t.loc[m, "n_cases"] == 10 * 6 * 7 and t.loc[m, "n_bootstrap_ok"] == 50


def test_bootstrap_is_paired_across_models():
    """Same seed and group list -> the same group resamples: two models with identical data get identical replicates."""
    results = rs.synthetic_results({1: 0.3, 2: 0.3}, {1: 0.4, 2: 0.4}, model_corr=1.0, n_records=6,
                                   n_irregularity=4, seed=9)
    curves = fit_curves(results, limit_states=["qp"], n_bootstrap=100, random_state=3)
    b1 = curves.fits[("pga_g", 300.0, "qp", 1)].bootstrap_
    b2 = curves.fits[("pga_g", 300.0, "qp", 2)].bootstrap_
    np.testing.assert_array_equal(b1, b2)
    assert np.isfinite(b1).all(axis=1).sum() > 90


def test_count_data_bootstrap_and_diverged_cases():
    """Counts resample cases within stripes; diverged cases are excluded from the fit and counted (n_excluded)."""
    fit = LognormalFragility(n_bootstrap=300, random_state=0).fit(IM, _draw(8), n=N_UNEQUAL)
    lo, hi = fit.ci_["theta_bootstrap"]
    assert lo < fit.theta_ < hi and fit.n_bootstrap_ok_ == 300
    # the bootstrap spread of ln theta matches the observed-information SE within 20 %
    assert abs(np.std(np.log(fit.bootstrap_[:, 0])) / (fit.theta_se_ / fit.theta_) - 1) < 0.2
    results = rs.synthetic_results({1: 0.3}, {1: 0.4}, n_records=4, n_irregularity=3, seed=1)
    results.loc[results.index[:5], "diverged"] = True
    row = fit_curves(results, limit_states=["qp"], n_bootstrap=0).table.iloc[0]
    assert row["n_excluded"] == 5 and row["n_cases"] == len(results) - 5


def test_lognormal_mean_std_matches_scipy():
    """mean = theta exp(beta^2/2), std = mean sqrt(exp(beta^2) - 1): the moments of scipy's lognorm(s=beta, scale=theta)."""
    theta, beta = np.array([0.3, 1.2]), np.array([0.4, 0.9])
    mean, std = lognormal_mean_std(theta, beta)
    np.testing.assert_allclose(mean, stats.lognorm(s=beta, scale=theta).mean(), rtol=1e-12)
    np.testing.assert_allclose(std, stats.lognorm(s=beta, scale=theta).std(), rtol=1e-12)
    # and back: beta^2 = ln(1 + (std/mean)^2), theta = mean / exp(beta^2 / 2)
    b2 = np.log1p((std / mean) ** 2)
    np.testing.assert_allclose(np.sqrt(b2), beta, rtol=1e-12)
    np.testing.assert_allclose(mean / np.exp(b2 / 2), theta, rtol=1e-12)
