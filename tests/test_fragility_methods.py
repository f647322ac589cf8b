"""Capacity, cloud and Firth-penalised fragility estimators, and the `auto` choice between them.

Independent references, per test: the closed-form normal MLE (mean and 1/n standard deviation,
SE(beta) = beta / sqrt(2n); e.g. Casella & Berger 2002 §7.2, §10.1) for uncensored capacities;
sampling error (|estimate - truth| < 3 SE) for draws from a known lognormal with censoring
(Klein & Moeschberger 2003 Eq. 3.5.1 likelihood); numpy.polyfit as a second least-squares
implementation for the PSDM regression (Cornell et al. 2002 Eq. 5); a direct maximisation of
the Firth-penalised likelihood (Firth 1993 Eq. 2) written here with scipy.stats and Nelder-Mead;
and the synthetic demand model of fragility.campaign.schema.synthetic_results, whose demand is
a power law in IM with lognormal scatter, so capacity, cloud and stripe MLE share one true
(theta, beta).
"""

import numpy as np
import pytest
from scipy import optimize, stats

from fragility.campaign import schema as rs
from fragility.stats.curves import LognormalFragility, fit_curves
from fragility.stats.capacity import CapacityFragility, capacities, group_capacity
from fragility.stats.cloud import CloudFragility
from fragility.stats.firth import penalised_loglik, separation_bracket
from fragility.stats.methods import CurveData, fit_limit_state

THETA, BETA = 0.35, 0.4


def test_uncensored_capacity_mle_is_the_closed_form():
    """No censoring: theta = exp(mean ln C), beta = 1/n std of ln C, SE(ln theta) = beta/sqrt(n), SE(beta) = beta/sqrt(2n)."""
    x = np.log(THETA) + BETA * np.random.default_rng(1).standard_normal(60)
    fit = CapacityFragility().fit(x, x, np.arange(60))
    assert fit.identifiable_ and fit.n_exact_ == 60
    assert fit.theta_ == pytest.approx(np.exp(x.mean()), rel=1e-9)
    assert fit.beta_ == pytest.approx(x.std(), rel=1e-7)
    assert fit.theta_se_ / fit.theta_ == pytest.approx(x.std() / np.sqrt(60), rel=1e-4)
    assert fit.beta_se_ == pytest.approx(x.std() / np.sqrt(120), rel=1e-4)


@pytest.mark.parametrize("censor", [False, True])
def test_capacity_recovers_a_known_lognormal(censor):
    """400 capacities from LN(0.35, 0.4), optionally censored below 0.2 g and above 0.5 g: truth within 3 SE."""
    x = np.log(THETA) + BETA * np.random.default_rng(5).standard_normal(400)
    lo, hi = x.copy(), x.copy()
    if censor:
        top, bottom = np.log(0.5), np.log(0.2)
        lo[x > top], hi[x > top] = top, np.inf
        lo[x < bottom], hi[x < bottom] = -np.inf, bottom
    fit = CapacityFragility(n_bootstrap=200, random_state=2).fit(lo, hi, np.arange(400))
    assert fit.identifiable_
    if censor:
        assert fit.n_right_ > 40 and fit.n_left_ > 20
    assert abs(fit.theta_ - THETA) < 3 * fit.theta_se_
    assert abs(fit.beta_ - BETA) < 3 * fit.beta_se_
    # the group bootstrap's spread agrees with the observed-information SE within 25 %
    assert np.std(np.log(fit.bootstrap_[:, 0])) == pytest.approx(fit.theta_se_ / fit.theta_, rel=0.25)
    lo_ci, hi_ci = fit.ci_["theta_bootstrap"]
    assert lo_ci < fit.theta_ < hi_ci


def test_group_capacity_interpolates_a_power_law_exactly():
    """r = (IM / C)^b is a straight line in log-log, so the interpolated crossing is C itself."""
    im = np.array([0.1, 0.2, 0.3, 0.4])
    for c in (0.13, 0.25, 0.39):
        lo, hi = group_capacity(np.log(im), (im / c) ** 1.7)
        assert lo == hi == pytest.approx(np.log(c), abs=1e-12)
    assert group_capacity(np.log(im), (im / 0.05) ** 2) == (-np.inf, np.log(0.1))   # exceeds at the lowest stripe
    assert group_capacity(np.log(im), (im / 0.9) ** 2) == (np.log(0.4), np.inf)     # never exceeds
    # a derailed case (ratio +inf) leaves an interval between its stripe and the one below
    assert group_capacity(np.log(im), np.array([0.3, 0.7, np.inf, np.inf])) == (np.log(0.2), np.log(0.3))
    # the first crossing counts, even if a higher stripe falls back below the limit
    lo, hi = group_capacity(np.log(im), np.array([0.5, 2.0, 0.9, 3.0]))
    assert np.log(0.1) < lo == hi < np.log(0.2)


def test_capacities_table_from_cases():
    """Per group, cases in any order: one row with its bounds; a group's stripes are sorted by IM first.

    Group a reaches r = 1 exactly at 0.2 g (exceeding, r > 1, only at 0.3 g): its capacity is 0.2 g."""
    im = np.array([0.3, 0.1, 0.2, 0.1, 0.2, 0.3])
    ratio = np.array([2.0, 0.5, 1.0, 0.1, 0.2, 0.4])
    table = capacities(im, ratio, np.array(["a", "a", "a", "b", "b", "b"])).set_index("group")
    assert table.loc["a", "lo"] == table.loc["a", "hi"] == pytest.approx(np.log(0.2))
    assert table.loc["b", "hi"] == np.inf and table.loc["b", "lo"] == pytest.approx(np.log(0.3))


def test_cloud_regression_matches_polyfit_and_recovers_the_psdm():
    """ln r = c + b ln IM + eps: c, b as numpy.polyfit, sigma^2 = SSE/(n-2); theta = exp(-c/b), beta = sigma/b within 3 SE."""
    rng = np.random.default_rng(3)
    im = np.exp(rng.uniform(np.log(0.05), np.log(1.0), 300))
    b_true, sigma_true = 1.5, 0.45
    c_true = -b_true * np.log(THETA)
    ratio = np.exp(c_true + b_true * np.log(im) + sigma_true * rng.standard_normal(300))
    fit = CloudFragility(n_bootstrap=200, random_state=0).fit(im, ratio, np.zeros(300, bool), np.arange(300))
    b, c = np.polyfit(np.log(im), np.log(ratio), 1)
    resid = np.log(ratio) - c - b * np.log(im)
    assert fit.b_ == pytest.approx(b, rel=1e-10) and fit.a_ == pytest.approx(np.exp(c), rel=1e-10)
    assert fit.sigma_ == pytest.approx(np.sqrt(np.sum(resid**2) / 298), rel=1e-10)
    assert fit.theta_ == pytest.approx(np.exp(-c / b), rel=1e-10) and fit.beta_ == pytest.approx(fit.sigma_ / b)
    assert abs(fit.theta_ - THETA) < 3 * fit.theta_se_
    assert abs(fit.beta_ - sigma_true / b_true) < 3 * fit.beta_se_
    assert fit.r2_ > 0.7 and fit.normality_p_ > 0.01
    # the delta-method SE of ln theta agrees with the bootstrap within 25 %
    assert np.std(np.log(fit.bootstrap_[:, 0])) == pytest.approx(fit.theta_se_ / fit.theta_, rel=0.25)


def test_cloud_collapse_term_is_added_as_jalayer_cornell():
    """P = P_C + (1 - P_C) Phi((c + b ln IM)/sigma); theta is where P = 0.5, and collapse lowers it."""
    rng = np.random.default_rng(8)
    im = np.repeat([0.1, 0.2, 0.3, 0.45, 0.6, 0.8], 40)
    ratio = np.exp(1.2 * np.log(im / 0.5) + 0.4 * rng.standard_normal(im.size))
    collapsed = rng.random(im.size) < stats.norm.cdf(np.log(im / 0.7) / 0.3)
    fit = CloudFragility().fit(im, ratio, collapsed, np.arange(im.size))
    without = CloudFragility().fit(im[~collapsed], ratio[~collapsed], np.zeros((~collapsed).sum(), bool))
    assert fit.collapse_ is not None and fit.n_collapse_ == collapsed.sum()
    ac, bc = fit.collapse_
    grid = np.array([0.2, 0.5, 0.9])
    p_nc = stats.norm.cdf((np.log(fit.a_) + fit.b_ * np.log(grid)) / fit.sigma_)
    p_c = stats.norm.cdf(ac + bc * np.log(grid))
    np.testing.assert_allclose(fit.predict_proba(grid), p_c + (1 - p_c) * p_nc, rtol=1e-12)
    assert fit.predict_proba(fit.theta_) == pytest.approx(0.5, abs=1e-9)
    assert fit.theta_ < without.theta_
    # the collapse probit (Firth) finds the generating median 0.7 g within 20 %
    assert np.exp(-ac / bc) == pytest.approx(0.7, rel=0.2)


def _penalised_reference(x, n, k):
    """l + 1/2 ln det I written directly (loops, scipy.stats), maximised by Nelder-Mead from a grid's best point."""
    def objective(p):
        a, b = p
        ll, info = 0.0, np.zeros((2, 2))
        for xj, nj, kj in zip(x, n, k):
            eta = a + b * xj
            cdf, pdf = stats.norm.cdf(eta), stats.norm.pdf(eta)
            ll += kj * stats.norm.logcdf(eta) + (nj - kj) * stats.norm.logsf(eta)
            w = nj * pdf**2 / (cdf * (1 - cdf))
            info += w * np.array([[1, xj], [xj, xj * xj]])
        return -(ll + 0.5 * np.log(np.linalg.det(info)))

    grid = [(a, b) for a in np.linspace(-5, 15, 81) for b in np.linspace(0.2, 15, 75)]
    best = min(grid, key=objective)
    res = optimize.minimize(objective, best, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12,
                                                                          "maxiter": 4000})
    return res.x, -res.fun


@pytest.mark.parametrize("counts", [
    ((0, 0, 3, 4), "separated"),          # every safe case below every unsafe one: no MLE
    ((0, 1, 2, 4), "overlapping"),
])
def test_firth_estimate_matches_a_direct_penalised_maximisation(counts):
    """The batched Newton maximiser and a direct Nelder-Mead maximisation of Firth's l* agree to 1e-4 in (a, b)."""
    k, _ = counts
    im = np.array([0.15, 0.25, 0.35, 0.45])
    n = np.full(4, 4)
    fit = LognormalFragility(method="firth").fit(im, np.array(k), n=n)
    (a_ref, b_ref), best_ref = _penalised_reference(np.log(im), n, np.array(k))
    assert fit.identifiable_
    assert fit.intercept_ == pytest.approx(a_ref, abs=1e-4 * (1 + abs(a_ref)))
    assert fit.slope_ == pytest.approx(b_ref, abs=1e-4 * (1 + abs(b_ref)))
    ours = penalised_loglik(np.array([[fit.intercept_, fit.slope_]]), np.log(im), n[None], np.array(k)[None])[0]
    assert ours == pytest.approx(best_ref, abs=1e-8)


def test_firth_is_finite_under_separation_and_lies_in_the_bracket():
    """Separated stripes: the MLE does not exist (Albert & Anderson 1984), Firth's theta lies between the stripes that separate."""
    im = np.array([0.15, 0.25, 0.35, 0.45])
    n, k = np.full(4, 5), np.array([0, 0, 5, 5])
    assert not LognormalFragility(method="mle").fit(im, k, n=n).identifiable_
    fit = LognormalFragility(method="firth", n_bootstrap=100, random_state=0).fit(im, k, n=n)
    assert separation_bracket(im, n, k) == (0.25, 0.35)
    assert fit.identifiable_ and 0.25 < fit.theta_ < 0.35 and 0 < fit.beta_ < 1
    assert fit.n_bootstrap_ok_ == 100
    assert separation_bracket(im, n, np.zeros(4)) == (0.45, np.inf)
    assert separation_bracket(im, n, n) == (0.0, 0.15)
    assert np.isnan(separation_bracket(im, n, np.array([0, 2, 1, 5]))[0])


def test_capacity_cloud_and_msa_agree_on_a_large_synthetic_campaign():
    """The synthetic demand ln(X/L) = s[(ln IM - ln theta)/beta - eps] gives all three one truth: intervals overlap and cover it.

    eps is one draw per group (group_corr = model_corr = 1), as when one record is scaled to every
    stripe: each group's capacity is then exactly theta exp(beta eps). 99 % group-bootstrap
    intervals (the cases of a group are not independent, so Wald errors of the cloud regression
    are too narrow; the bootstrap resamples whole groups)."""
    results = rs.synthetic_results({1: THETA}, {1: BETA}, n_records=20, n_irregularity=6, group_corr=1.0,
                                   model_corr=1.0, im_levels=(0.1, 0.15, 0.2, 0.3, 0.4, 0.55, 0.8), seed=12)
    fits = {m: fit_curves(results, limit_states=["qp"], method=m, n_bootstrap=300, ci_level=0.99,
                          random_state=4).table.iloc[0] for m in ("capacity", "cloud", "msa")}
    for method, row in fits.items():
        assert row["method"] == method and row["identifiable"], method
        assert row["theta_boot_lo"] < THETA < row["theta_boot_hi"], method
        assert row["beta_boot_lo"] < BETA < row["beta_boot_hi"], method
        assert row["max_stripe_gap"] < 0.15, method
    lows = [row["theta_boot_lo"] for row in fits.values()]
    highs = [row["theta_boot_hi"] for row in fits.values()]
    assert max(lows) < min(highs)


def _separated_data(model_shift=1.0):
    im = np.repeat([0.15, 0.25, 0.35, 0.45], 5)
    groups = np.tile(np.arange(5), 4)
    ratio = (im / (0.3 * model_shift)) ** 8 * np.exp(0.01 * np.tile(np.arange(5), 4))
    return CurveData(im=im, exceeded=ratio > 1, ratio=ratio, collapsed=np.zeros(20, bool), groups=groups)


def test_auto_takes_capacity_on_an_ida_design_and_names_it():
    """Five groups at four stripes, all crossing between 0.25 and 0.35 g: the stripe MLE has no estimate, capacity does."""
    data = {1: _separated_data(1.0), 4: _separated_data(1.05)}
    fits, chosen, note = fit_limit_state(data, "auto", {"n_bootstrap": 50, "ci_level": 0.9, "random_state": 0})
    assert {m: chosen[m][0] for m in data} == {1: "capacity", 4: "capacity"} and note == ""
    assert "IDA-style" in chosen[1][1]
    for m in data:
        assert fits[m].identifiable_ and 0.25 < fits[m].theta_ < 0.35
        assert not LognormalFragility().fit(data[m].im, data[m].exceeded).identifiable_


def test_auto_falls_back_to_firth_or_a_bound_and_says_why():
    """Separated stripes without IDA pairing -> msa-firth; nothing exceeding -> a bound 'theta > top stripe'."""
    sep = _separated_data()
    sep.groups = np.arange(20)   # every case its own group: no capacity per group
    sep.ratio = np.full(20, np.nan)   # and no index ratio either (cloud cannot fit)
    safe = _separated_data(10.0)
    fits, chosen, note = fit_limit_state({1: sep, 2: safe}, "auto", {"n_bootstrap": 0, "ci_level": 0.9,
                                                                      "random_state": 0})
    assert chosen[1][0] == "msa-firth" and fits[1].identifiable_
    assert chosen[2][0] == "bound" and "theta > 0.45" in chosen[2][1]
    assert "Model 1 msa-firth" in note and "Model 2 bound" in note
