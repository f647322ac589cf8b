"""Validation of the workbench against the seed paper (§4, §5, Table 3) and Nishimura et al. 2009.

Reads as the chain plan → runs → quantities → report:

* :mod:`~fragility.validation.seed_values` — the seed's published numbers and where they are printed;
* :mod:`~fragility.validation.runs` — the cases (ordinary running, El Centro 0.3 g, sine excitation)
  and their simulation in one batch;
* :mod:`~fragility.validation.stiffness` — static contact stiffness at the seed's reference contacts;
* :mod:`~fragility.validation.metrics` — pure functions from peaks and histories to quantities;
* :mod:`~fragility.validation.comparison` — computed beside seed, relative gap, explanation;
* :mod:`~fragility.validation.quantities` — every compared row (the seed's Models 1–4);
* :mod:`~fragility.validation.model5_rows` — Models 1–4 against Model 5, the non-Hertzian reference;
* :mod:`~fragility.validation.figures`, :mod:`~fragility.validation.report` — the written report.
"""
