"""Models 1–4 against Model 5 in validation cases a and b: (M_k − M_5) / M_5 per quantity.

Model 5 (Kik & Piotrowski's non-Hertzian contact, docs/physics.md §13; not in the seed) has no
published value to compare with. Beside the seed rows of :mod:`fragility.validation.quantities`,
``fragility validate`` therefore measures each of the seed's Models 1–4 against it, on the same
cases (the same irregularity sample, record and speed under every model):

* case a (ordinary running): K on the tread of WS1 left, the median while in contact (seed Fig. 13c's
  quantity; Model 5's K is the equivalent stiffness F_N / δ^1.5);
* case b (El Centro 0.3 g): the medians over the samples of the case maxima of Q/P, ΔP/P and ΣQ
  (seed Table 3's indices), the largest flange-region (zone 2) normal force and compression, and
  the medians of the flange-region and tread K while in contact (seed Figs. 16–17).

Case b pairs a model with Model 5 on the samples both ran where neither derailed nor diverged (as
:mod:`fragility.validation.model5_reference` does). Model 5 is the better contact law where Hertz's
assumptions fail (conformal patches, arc joints), not a measurement: a row says how far a Hertzian
model lies from it, not which is right. Pure functions over :class:`~fragility.validation.runs.ValidationRuns`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from fragility.validation import metrics
from fragility.validation.comparison import GAP_THRESHOLD, relative_difference
from fragility.validation.runs import case_ids

REFERENCE = 5
HERTZIAN = (1, 2, 3, 4)
NOTE = ("Model 5 (Kik–Piotrowski non-Hertzian contact, docs/physics.md §13) is the reference here, not a published "
        "value: the seed has no Model 5. Each row gives (M_k − M_5)/M_5 on the same cases; Model 5's K is its "
        "equivalent stiffness F_N / δ^1.5.")
WHERE = "Model 5 (docs/physics.md §13), not a published value"


@dataclass(frozen=True)
class ReferenceRow:
    """One quantity of Model ``model`` beside Model 5's on the same cases."""

    case: str
    quantity: str
    unit: str
    model: int
    value: float | None
    model5: float | None
    samples: int

    @property
    def relative_difference(self) -> float | None:
        return relative_difference(self.value, self.model5)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["relative_difference"] = self.relative_difference
        return d


def _finite(value) -> float | None:
    v = float(value)
    return v if math.isfinite(v) else None


def _median_k(histories: dict, ids, zone: int, wheels=metrics.WHEELS) -> float | None:
    k = metrics.active_stiffness(histories, ids, zone, wheels=wheels) if ids else np.zeros(0)
    return float(np.median(k)) if len(k) else None


def paired_seeds(table: pd.DataFrame, model: int) -> list[int]:
    """Case-b irregularity samples run under both ``model`` and Model 5 where neither derailed nor diverged."""
    b = table[table["group"] == "b"]
    bad = b["derailed"].astype(bool) | b["diverged"].astype(bool)
    ok = {m: set(b.loc[(b["model"] == m) & ~bad, "irregularity_seed"].astype(int)) for m in (model, REFERENCE)}
    return sorted(ok[model] & ok[REFERENCE])


def ordinary_rows(runs, models) -> list[ReferenceRow]:
    """Case a: tread K of WS1 left (median while in contact), each model against Model 5."""
    t, h = runs.table, runs.histories
    ref = _median_k(h, case_ids(t, "a", REFERENCE), 1, wheels=("w1l",))
    return [ReferenceRow("a", "K tread, WS1 left (median while in contact)", "N/m^1.5", m,
                         _median_k(h, case_ids(t, "a", m), 1, wheels=("w1l",)), ref, 1) for m in models]


def _seismic_values(runs, model: int, seeds) -> dict:
    """Case-b quantities of one model over the samples ``seeds``: name -> (value, unit)."""
    t, h = runs.table, runs.histories
    b = t[(t["group"] == "b") & (t["model"] == model) & t["irregularity_seed"].isin(seeds)]
    ids = list(b["case_id"])
    flange = metrics.flange_region_maxima(h, ids) if ids else {"fn_kN": math.nan, "delta_mm": math.nan}
    out = {f"max {label} (median over samples)": (_finite(b[col].median()) if len(b) else None,
                                                  "kN" if col.endswith("kN") else "-")
           for col, label in (("max_qp", "Q/P"), ("max_dpp", "ΔP/P"), ("max_sum_q_kN", "ΣQ"))}
    out["max F_N flange region (over wheels, time, samples)"] = (_finite(flange["fn_kN"]), "kN")
    out["max δ flange region (over wheels, time, samples)"] = (_finite(flange["delta_mm"]), "mm")
    out["K flange region (median while in contact)"] = (_median_k(h, ids, 2), "N/m^1.5")
    out["K tread (median while in contact)"] = (_median_k(h, ids, 1), "N/m^1.5")
    return out


def seismic_rows(runs, models) -> list[ReferenceRow]:
    """Case b: Table 3's indices and the flange-region maxima, each model against Model 5 on paired samples."""
    rows = []
    for m in models:
        seeds = paired_seeds(runs.table, m)
        mine, ref = _seismic_values(runs, m, seeds), _seismic_values(runs, REFERENCE, seeds)
        rows += [ReferenceRow("b", name, unit, m, value, ref[name][0], len(seeds))
                 for name, (value, unit) in mine.items()]
    order = list(dict.fromkeys(r.quantity for r in rows))
    return sorted(rows, key=lambda r: (order.index(r.quantity), r.model))


def reference_rows(runs) -> list[ReferenceRow]:
    """Every row of the section, or none where Model 5 was not run (``--models`` without 5)."""
    t = runs.table
    run = set(t.loc[t["group"].isin(["a", "b"]), "model"].astype(int))
    if REFERENCE not in run:
        return []
    models = [m for m in HERTZIAN if m in run]
    rows = []
    if (t["group"] == "a").any():
        rows += ordinary_rows(runs, models)
    if (t["group"] == "b").any():
        rows += seismic_rows(runs, models)
    return rows


def to_frame(rows) -> pd.DataFrame:
    """The rows in the columns of comparison.csv (:func:`fragility.validation.comparison.to_frame`), with
    ``reference`` = "Model 5" and ``model5`` its value; ``seed`` is empty: no published value."""
    out = []
    for r in rows:
        rd = r.relative_difference
        out.append({"group": f"Model 5 reference (case {r.case})", "name": f"{r.quantity}, Model {r.model} vs Model 5",
                    "computed": r.value, "seed": None, "unit": r.unit, "relative_difference": rd,
                    "large_gap": rd is not None and abs(rd) > GAP_THRESHOLD, "where": WHERE, "explanation": NOTE,
                    "reference": "Model 5", "model5": r.model5})
    return pd.DataFrame(out, columns=["group", "name", "computed", "seed", "unit", "relative_difference", "large_gap",
                                      "where", "explanation", "reference", "model5"])


def _cell(value, rd=None) -> str:
    from fragility.validation.comparison import _fmt

    text = _fmt(value)
    return text if rd is None else f"{text} ({rd:+.1%})"


def to_markdown(rows) -> list[str]:
    """The report's section: the note, then one line per quantity, Model 5's value and each model's with
    (M_k − M_5)/M_5 in brackets ("–" where a value is missing: no contact in that zone, or no paired sample)."""
    if not rows:
        return ["## Models 1–4 against Model 5", "", "Model 5 was not run (`--models`).", ""]
    models = sorted({r.model for r in rows})
    head = "| case | quantity | unit | Model 5 | " + " | ".join(f"Model {m} (vs M5)" for m in models) + " | samples |"
    lines = ["## Models 1–4 against Model 5 (the non-Hertzian reference)", "", NOTE, "",
             ("Each cell: Model k's value and, in brackets, (M_k − M_5)/M_5; '–' where a value or the ratio is "
              "undefined (no contact in that zone under the model in this run, or Model 5's value is zero). Case b "
              "pairs each model with Model 5 on the samples both ran where neither derailed (column samples)."), "",
             head,
             "|" + "---|" * (5 + len(models))]
    for case, quantity in dict.fromkeys((r.case, r.quantity) for r in rows):
        by_model = {r.model: r for r in rows if (r.case, r.quantity) == (case, quantity)}
        first = next(iter(by_model.values()))
        cells = " | ".join(_cell(by_model[m].value, by_model[m].relative_difference) if m in by_model else "–"
                           for m in models)
        samples = "/".join(str(by_model[m].samples) for m in models if m in by_model)
        lines.append(f"| {case} | {quantity} | {first.unit} | {_cell(first.model5)} | {cells} | {samples} |")
    return lines + [""]
