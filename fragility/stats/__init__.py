"""Fragility estimators beyond the binomial stripe likelihood of :mod:`fragility.stats.curves`.

* :mod:`fragility.stats.capacity` — capacity (IDA-style) fragility: per input group the IM at
  which the index first reaches its limit, censored where it never or always does, lognormal MLE;
* :mod:`fragility.stats.cloud` — cloud / PSDM fragility: ln EDP = ln a + b ln IM + eps with a
  separate probability of collapse;
* :mod:`fragility.stats.firth` — the Jeffreys-prior (Firth) penalised stripe likelihood, finite
  under separation, and the bracket of theta that separation leaves;
* :mod:`fragility.stats.methods` — method names, the ``auto`` choice and one curve per method;
* :mod:`fragility.stats.bootstrap` and :mod:`fragility.stats.newton2` — the group resamples every
  estimator shares and the batched two-parameter maximiser behind the likelihood fits.
"""
