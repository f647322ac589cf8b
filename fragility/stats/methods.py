"""Fragility methods by name, the ``auto`` choice, and the curves of one limit state.

Methods (each curve records the one that drew it):

* ``capacity`` — group capacities, censored lognormal MLE (:mod:`fragility.stats.capacity`);
* ``msa`` — the binomial stripe likelihood (Baker 2015, Eq. 11; :class:`fragility.stats.curves.LognormalFragility`);
* ``cloud`` — log-log demand regression with a collapse term (:mod:`fragility.stats.cloud`);
* ``msa-firth`` — the stripe likelihood with the Jeffreys (Firth) penalty, finite under
  separation (:mod:`fragility.stats.firth`);
* ``bound`` — not an estimator: what is shown where none of the above has an estimate (nothing
  or everything exceeds); the stripes' bracket of theta, e.g. theta > 0.45 g.

``auto`` tries, per limit state, the methods in the order the design supports: an IDA-style
design (every input group run at two or more stripes) ``capacity, msa, cloud, msa-firth``; other
stripe designs ``msa, cloud, msa-firth``; cloud designs (IM levels that do not repeat)
``cloud, msa, msa-firth``. It takes the first that every model supports, so that the Models
1–4 comparison compares like with like; only when no method serves every model does each model
get its own first supported method, and the note says so. ``capacity`` counts as supported when
at least :data:`MIN_CROSSINGS` groups reach the limit between two stripes (a capacity that is
observed, not censored).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from fragility.errors import UserInputError

METHODS = ("auto", "capacity", "msa", "cloud", "msa-firth")
#: accepted spellings of the stripe likelihood from earlier versions: estimator names
MSA_ESTIMATORS = {"msa": "mle", "mle": "mle", "probit": "probit", "msa-firth": "firth"}
#: groups whose capacity must lie between stripes before ``auto`` takes the capacity method
MIN_CROSSINGS = 2


@dataclass
class CurveData:
    """The cases of one curve: per case IM, exceedance, demand-to-capacity ratio, collapse, group."""

    im: np.ndarray
    exceeded: np.ndarray
    ratio: np.ndarray
    collapsed: np.ndarray
    groups: np.ndarray

    def stripes(self) -> pd.DataFrame:
        frame = pd.DataFrame({"im": self.im, "k": self.exceeded.astype(int)})
        out = frame.groupby("im", sort=True)["k"].agg(["size", "sum"]).reset_index()
        return out.rename(columns={"size": "n", "sum": "k"})

    def stripes_per_group(self) -> float:
        if not len(self.im):
            return 0.0
        return float(pd.Series(self.im).groupby(pd.Series(self.groups)).nunique().min())


def design_order(data: CurveData) -> tuple[str, tuple[str, ...]]:
    """(design name, methods in the order ``auto`` tries them) for the cases of a curve."""
    s = data.stripes()
    if len(s) and len(data.im) >= 2 * len(s):
        if data.stripes_per_group() >= 2:
            return "IDA-style (every group at every stripe)", ("capacity", "msa", "cloud", "msa-firth")
        return "multiple-stripe", ("msa", "cloud", "msa-firth")
    return "cloud", ("cloud", "msa", "msa-firth")


def fit_method(method: str, data: CurveData, options: dict, group_levels=None):
    """One curve fitted by ``method`` (not ``auto``); ``options``: n_bootstrap, ci_level, random_state."""
    from fragility.stats.curves import LognormalFragility
    from fragility.stats.capacity import fit_capacity
    from fragility.stats.cloud import CloudFragility

    stripes = data.stripes()
    if method == "capacity":
        return fit_capacity(data.im, data.ratio, data.groups, group_levels=group_levels, stripes=stripes, **options)
    if method == "cloud":
        return CloudFragility(**options).fit(data.im, data.ratio, data.collapsed, data.groups, group_levels, stripes)
    if method in MSA_ESTIMATORS:
        return LognormalFragility(method=MSA_ESTIMATORS[method], **options).fit(
            data.im, data.exceeded, groups=data.groups, group_levels=group_levels)
    raise UserInputError(f"unknown fragility method {method!r}; known: {', '.join(METHODS)}")


def supported(method: str, fit) -> bool:
    """Whether ``auto`` may show ``fit``: it has an estimate, the cases are neither all safe nor all
    unsafe (an estimate then only extrapolates), and a capacity fit observed crossings."""
    if not fit.identifiable_ or fit.n_exceed_ == 0 or fit.n_exceed_ == fit.n_cases_:
        return False
    if method == "capacity":
        return fit.n_exact_ + fit.n_interval_ >= MIN_CROSSINGS
    return True


def _why_not(method: str, fit) -> str:
    if fit.identifiable_ and fit.n_exceed_ in (0, fit.n_cases_):
        return "no case exceeds" if fit.n_exceed_ == 0 else "every case exceeds"
    if fit.identifiable_ and method == "capacity":
        return f"only {fit.n_exact_ + fit.n_interval_} group(s) reach the limit between stripes"
    return fit.reason_ or "no estimate"


def fit_limit_state(data_by_model: dict, method: str, options: dict, group_levels=None):
    """Curves of one limit state for every model: ({model: fit}, {model: (method, reason)}, note).

    ``method`` is a name of :data:`METHODS`. A named method that cannot fit a model's data falls
    back to ``auto``'s choice for that model, and the reason says so (a flagged fallback, never a
    silent blank); where nothing has an estimate the curve is a ``bound``.
    """
    models = list(data_by_model)
    design, order = design_order(data_by_model[models[0]])
    tried: dict[str, dict] = {}

    def attempt(name):
        if name not in tried:
            tried[name] = {m: fit_method(name, data_by_model[m], options, group_levels) for m in models}
        return tried[name]

    chosen: dict = {}
    if method != "auto":
        fits = attempt(method)
        for m in models:
            if fits[m].identifiable_:
                chosen[m] = (method, fits[m], f"{method}: requested")
    else:
        for name in order:
            fits = attempt(name)
            if all(supported(name, fits[m]) for m in models):
                why = [f"{n} not for every model ({_why_not(n, tried[n][m])}, Model {m})" for n in order[:order.index(name)]
                       for m in models if not supported(n, tried[n][m])][:1]
                reason = f"{name}: first method the {design} design supports for every model" + \
                         (f"; {why[0]}" if why else "")
                chosen = {m: (name, fits[m], reason) for m in models}
                break
    note = ""
    for m in models:
        if m in chosen:
            continue
        for name in order:
            fit = attempt(name)[m]
            if supported(name, fit):
                prefix = f"{method} could not be fitted ({_why_not(method, tried[method][m])}); " if method != "auto" else ""
                chosen[m] = (name, fit, f"{prefix}{name}: first method the {design} design supports for Model {m}")
                break
        else:
            fit = attempt("msa")[m]
            chosen[m] = ("bound", fit, f"bound: {bound_text(fit)}")
    if method == "auto" and len({chosen[m][0] for m in models}) > 1:
        note = "auto chose different methods for the models: " + \
               ", ".join(f"Model {m} {chosen[m][0]}" for m in models)
    fits = {m: chosen[m][1] for m in models}
    return fits, {m: (chosen[m][0], chosen[m][2]) for m in models}, note


def bound_text(fit) -> str:
    """What the stripes say about theta where no estimate exists (the reason and the bracket)."""
    lo, hi = getattr(fit, "theta_bracket_", (float("nan"), float("nan")))
    if np.isfinite(lo) and np.isposinf(hi):
        bracket = f"theta > {lo:.3g}"
    elif lo == 0.0 and np.isfinite(hi):
        bracket = f"theta <= {hi:.3g}"
    elif np.isfinite(lo) and np.isfinite(hi):
        bracket = f"{lo:.3g} <= theta <= {hi:.3g}"
    else:
        bracket = "theta not bracketed"
    return f"{fit.reason_ or 'no estimate'}; {bracket}"
