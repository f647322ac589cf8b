"""Models 1–4 on the same cases: paired statistics (seed §4.2, docs/design.md §2 and §4).

Cases are paired across models by (record, irregularity_sample, speed_kmh, im_name, im): the
campaign runs every such combination under every model (common random numbers). For a pair of
models (a, b) this module gives

* :func:`relative_differences` — Delta_ab = (R_a - R_b) / R_b of every maximum (seed §4.2:
  Delta12 = (R1 - R2)/R2, Delta23, Delta34), summarised by median, quartiles, min and max, with a
  paired Wilcoxon signed-rank test of R_a against R_b (scipy.stats.wilcoxon, two-sided);
* :func:`decision_disagreement` — per IM stripe, the share of paired cases that model a calls
  unsafe and model b safe and the reverse, with an exact McNemar test (the discordant counts
  against Binomial(n_a_only + n_b_only, 1/2), two-sided; McNemar 1947, exact form);
* :func:`median_differences` — theta_a - theta_b (and relative) of the fitted fragility medians
  with percentile intervals from the paired group bootstrap of :func:`fragility.stats.curves.fit_curves`
  (every model sees the same resample of records and irregularity samples).

Everything returns tidy DataFrames; :mod:`fragility.tables` renders them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from fragility.errors import UserInputError
from fragility.campaign.schema import MAXIMA_COLUMNS, PAIR_KEYS

#: the model pairs of seed §4.2: Delta12, Delta23, Delta34 (what :func:`default_pairs` gives for Models 1-4)
DEFAULT_PAIRS = ((1, 2), (2, 3), (3, 4))


def default_pairs(models) -> list[tuple[int, int]]:
    """Neighbouring pairs of the models run, in their order: (1, 2, 3, 4) -> 12, 23, 34 (seed §4.2); (1, 4) -> 14."""
    ordered = sorted({int(m) for m in models})
    return list(zip(ordered[:-1], ordered[1:]))


def check_pairs(results: pd.DataFrame, pairs) -> list[tuple[int, int]]:
    """``pairs`` (None: :func:`default_pairs` of the results) as int tuples; UserInputError for a model not run."""
    models = sorted(int(m) for m in results["model"].unique())
    if pairs is None:
        return default_pairs(models)
    for a, b in pairs:
        for m in (a, b):
            if int(m) not in models:
                raise UserInputError(f"model pair {a}-{b}: Model {m} is not in the results "
                                     f"(models run: {', '.join(map(str, models))})")
    return [(int(a), int(b)) for a, b in pairs]


def _present_pairs(results: pd.DataFrame, pairs) -> list[tuple[int, int]]:
    models = set(int(m) for m in results["model"].unique())
    if pairs is None:
        return default_pairs(models)
    return [(int(a), int(b)) for a, b in pairs if int(a) in models and int(b) in models]


def paired(results: pd.DataFrame, model_a: int, model_b: int, columns) -> pd.DataFrame:
    """Rows of model a joined to the same case under model b (both not diverged).

    Columns: the pairing keys, ``<col>_a`` and ``<col>_b`` for each requested column.
    UserInputError when a pairing key appears twice under one model.
    """
    keys = list(PAIR_KEYS)
    parts = []
    for model, tag in ((model_a, "a"), (model_b, "b")):
        rows = results[(results["model"] == model) & ~results["diverged"].astype(bool)]
        if rows.duplicated(keys).any():
            raise UserInputError(f"cases of model {model} are not unique per {', '.join(keys)}; cannot pair models")
        parts.append(rows[keys + list(columns)].rename(columns={c: f"{c}_{tag}" for c in columns}))
    return parts[0].merge(parts[1], on=keys, how="inner")


def _wilcoxon(diff: np.ndarray) -> tuple[float, float]:
    diff = diff[np.isfinite(diff)]
    if len(diff) == 0 or np.all(diff == 0):
        return float("nan"), float("nan")
    res = stats.wilcoxon(diff, zero_method="wilcox", alternative="two-sided")
    return float(res.statistic), float(res.pvalue)


def relative_differences(results: pd.DataFrame, pairs=None, columns=MAXIMA_COLUMNS, by=()) -> pd.DataFrame:
    """Summary of Delta_ab = (R_a - R_b)/R_b per model pair and maximum (overall, per wheel, per wheelset).

    ``pairs`` defaults to the neighbouring pairs of the models run (:func:`default_pairs`).
    Quartiles are numpy's linear-interpolation percentiles. A pair in which either case derailed
    is left out and counted in ``n_derailed_pairs``: after a derailment the simulated forces and
    lift describe no running train (their exceedance still counts, in :func:`decision_disagreement`).
    Cases with R_b = 0 have no relative difference and are counted in ``n_zero_reference``; the Wilcoxon test uses every pair
    (R_a - R_b, zeros dropped). ``by`` adds grouping columns (e.g. ``("speed_kmh",)``).
    """
    by = list(by)
    rows = []
    for a, b in _present_pairs(results, pairs):
        flags = ["derailed"] if "derailed" in results.columns else []
        both = paired(results, a, b, list(columns) + flags)
        derailed = (both["derailed_a"].astype(bool) | both["derailed_b"].astype(bool)) if flags else \
            pd.Series(False, index=both.index)
        both = both[~derailed]
        groups = both.groupby(by, sort=True) if by else [((), both)]
        for key, sub in groups:
            key = key if isinstance(key, tuple) else (key,)
            for col in columns:
                ra = sub[f"{col}_a"].to_numpy(float)
                rb = sub[f"{col}_b"].to_numpy(float)
                finite = np.isfinite(ra) & np.isfinite(rb)
                nonzero = finite & (rb != 0)
                rel = (ra[nonzero] - rb[nonzero]) / rb[nonzero]  # seed §4.2
                w_stat, w_p = _wilcoxon(ra[finite] - rb[finite])
                row = {"pair": f"{a}-{b}", "delta": f"Delta{a}{b}", "model_a": a, "model_b": b, "index": col}
                row.update(dict(zip(by, key)))
                q = np.percentile(rel, [0, 25, 50, 75, 100]) if len(rel) else [np.nan] * 5
                row.update(n_pairs=int(finite.sum()), n_derailed_pairs=int(derailed.sum()),
                           n_zero_reference=int((finite & (rb == 0)).sum()),
                           median=q[2], q25=q[1], q75=q[3], min=q[0], max=q[4],
                           mean=float(rel.mean()) if len(rel) else float("nan"),
                           wilcoxon_stat=w_stat, wilcoxon_p=w_p)
                rows.append(row)
    return pd.DataFrame(rows)


def mcnemar_exact(n_a_only: int, n_b_only: int) -> float:
    """Two-sided exact McNemar p-value: discordant counts against Binomial(n, 1/2)."""
    n = int(n_a_only) + int(n_b_only)
    if n == 0:
        return 1.0
    return float(stats.binomtest(int(n_a_only), n, 0.5, alternative="two-sided").pvalue)


def decision_disagreement(results: pd.DataFrame, pairs=None, limit_states=None, limits=None,
                          extra_limits=()) -> pd.DataFrame:
    """Per model pair, limit state and stripe (im_name, speed, im): how often the models disagree.

    ``n_a_only``: paired cases model a calls unsafe and model b safe; ``n_b_only`` the reverse;
    shares are of ``n_pairs``; ``mcnemar_p`` is the exact test of :func:`mcnemar_exact`.
    Exceedance follows :func:`fragility.stats.limit_states.evaluate` (diverged cases drop their pair).
    """
    from fragility.stats.limit_states import evaluate

    exc = evaluate(results, limits, extra_limits)
    names = list(limit_states) if limit_states else exc.limit_state_names
    table = exc.table.assign(diverged=False)
    stripe = ["im_name", "speed_kmh", "im"]
    rows = []
    for a, b in _present_pairs(results, pairs):
        both = paired(table, a, b, names)
        for key, sub in both.groupby(stripe, sort=True):
            for ls in names:
                ua = sub[f"{ls}_a"].to_numpy(bool)
                ub = sub[f"{ls}_b"].to_numpy(bool)
                n = len(sub)
                n_a, n_b = int((ua & ~ub).sum()), int((~ua & ub).sum())
                row = {"pair": f"{a}-{b}", "model_a": a, "model_b": b, "limit_state": ls}
                row.update(dict(zip(stripe, key)))
                row.update(n_pairs=n, n_a_unsafe=int(ua.sum()), n_b_unsafe=int(ub.sum()),
                           n_a_only=n_a, n_b_only=n_b, share_a_only=n_a / n, share_b_only=n_b / n,
                           mcnemar_p=mcnemar_exact(n_a, n_b))
                rows.append(row)
    return pd.DataFrame(rows)


def median_differences(curveset, pairs=None, ci_level=None) -> pd.DataFrame:
    """theta_a - theta_b, (theta_a - theta_b)/theta_b and beta_a - beta_b with paired bootstrap intervals.

    ``curveset`` is a :class:`fragility.stats.curves.CurveSet` fitted by any method; replicate r of
    model a and of model b come from the same group resample, so the intervals reflect the
    paired design. Only replicates where both fits exist are used (``n_bootstrap_ok``).
    ``method_a``/``method_b`` name what drew each curve (equal under ``auto`` unless its note
    says otherwise). ``pairs`` defaults to the neighbouring pairs of the models fitted.
    """
    rows = []
    fits = curveset.fits
    models = sorted({key[3] for key in fits})
    pairs = default_pairs(models) if pairs is None else pairs
    methods = {} if curveset.table is None or not len(curveset.table) else {
        (r["im_name"], r["speed_kmh"], r["limit_state"], r["model"]): r["method"]
        for r in curveset.table[["im_name", "speed_kmh", "limit_state", "model", "method"]].to_dict("records")}
    for a, b in pairs:
        if a not in models or b not in models:
            continue
        for im_name, speed, ls in dict.fromkeys(key[:3] for key in fits):
            fa, fb = fits.get((im_name, speed, ls, a)), fits.get((im_name, speed, ls, b))
            if fa is None or fb is None:
                continue
            row = {"pair": f"{a}-{b}", "delta": f"Delta{a}{b}", "model_a": a, "model_b": b, "limit_state": ls,
                   "im_name": im_name, "speed_kmh": speed,
                   "method_a": methods.get((im_name, speed, ls, a), fa.method_),
                   "method_b": methods.get((im_name, speed, ls, b), fb.method_),
                   "theta_a": fa.theta_, "theta_b": fb.theta_, "beta_a": fa.beta_, "beta_b": fb.beta_,
                   "ci_level": fa.ci_level if ci_level is None else ci_level}
            row.update(_paired_differences(fa, fb, row["ci_level"]))
            reasons = [f"model {m}: {f.reason_}" for m, f in ((a, fa), (b, fb)) if not f.identifiable_]
            row.update(identifiable=fa.identifiable_ and fb.identifiable_, reason="; ".join(reasons) or None)
            rows.append(row)
    return pd.DataFrame(rows)


def _paired_differences(fa, fb, level: float) -> dict:
    """Point differences of theta and beta and their percentile intervals over paired replicates."""
    from fragility.stats.bootstrap import percentile_interval

    nan = float("nan")
    out = dict(diff=nan, diff_lo=nan, diff_hi=nan, rel_diff=nan, rel_lo=nan, rel_hi=nan,
               beta_diff=nan, beta_diff_lo=nan, beta_diff_hi=nan, n_bootstrap_ok=0)
    if not (fa.identifiable_ and fb.identifiable_):
        return out
    out["diff"] = fa.theta_ - fb.theta_
    out["rel_diff"] = (fa.theta_ - fb.theta_) / fb.theta_
    out["beta_diff"] = fa.beta_ - fb.beta_
    ba, bb = fa.bootstrap_, fb.bootstrap_
    if len(ba) and len(ba) == len(bb):
        ok = np.all(np.isfinite(ba), 1) & np.all(np.isfinite(bb), 1)
        if ok.any():
            out["diff_lo"], out["diff_hi"] = percentile_interval(ba[ok, 0] - bb[ok, 0], level)
            out["rel_lo"], out["rel_hi"] = percentile_interval((ba[ok, 0] - bb[ok, 0]) / bb[ok, 0], level)
            out["beta_diff_lo"], out["beta_diff_hi"] = percentile_interval(ba[ok, 1] - bb[ok, 1], level)
            out["n_bootstrap_ok"] = int(ok.sum())
    return out


def compare_models(results: pd.DataFrame, pairs=None, limit_states=None, n_bootstrap=200,
                   ci_level=0.90, random_state=0, limits=None, extra_limits=(), method="auto") -> dict[str, pd.DataFrame]:
    """The three comparison tables of a results table, keyed by name (``pairs``: see :func:`check_pairs`)."""
    from fragility.stats.curves import fit_curves

    if results["model"].nunique() < 2:
        raise UserInputError("the results hold a single contact model; nothing to compare")
    pairs = check_pairs(results, pairs)
    curves = fit_curves(results, limits=limits, extra_limits=extra_limits, limit_states=limit_states, method=method,
                        n_bootstrap=n_bootstrap, ci_level=ci_level, random_state=random_state)
    return {
        "relative_differences": relative_differences(results, pairs),
        "disagreement": decision_disagreement(results, pairs, limit_states, limits, extra_limits),
        "median_differences": median_differences(curves, pairs),
    }
