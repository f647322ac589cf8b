"""The comparison table of ``fragility validate``: computed value beside the seed's, with the gap.

One :class:`Comparison` per compared quantity. The relative difference is
``(computed − seed) / |seed|``; it is undefined (None) where the seed gives no number, the seed
value is zero, or nothing was computed. Every gap larger than :data:`GAP_THRESHOLD` must carry
a sentence saying why (:func:`missing_explanations` finds the rows that lack one).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import pandas as pd

#: relative gaps above this need an explanation in the validation report
GAP_THRESHOLD = 0.20


def relative_difference(computed, seed) -> float | None:
    """(computed − seed)/|seed|, or None when either is missing or non-finite, or seed is 0."""
    if computed is None or seed is None or isinstance(seed, str) or isinstance(computed, str):
        return None
    c, s = float(computed), float(seed)
    if not (math.isfinite(c) and math.isfinite(s)) or s == 0.0:
        return None
    return (c - s) / abs(s)


@dataclass(frozen=True)
class Comparison:
    """One compared quantity. ``seed`` is a number, or a statement (str) where the seed gives none."""

    group: str
    name: str
    computed: object
    seed: object
    unit: str = "-"
    where: str = ""
    explanation: str = ""

    @property
    def relative_difference(self) -> float | None:
        return relative_difference(self.computed, self.seed)

    @property
    def large_gap(self) -> bool:
        rd = self.relative_difference
        return rd is not None and abs(rd) > GAP_THRESHOLD

    def to_dict(self) -> dict:
        d = asdict(self)
        d["relative_difference"] = self.relative_difference
        d["large_gap"] = self.large_gap
        return d


def compare(group: str, name: str, computed, seed, unit: str = "-", where: str = "", why_gap: str = "",
            note: str = "") -> Comparison:
    """A :class:`Comparison` whose explanation is ``why_gap`` when the gap exceeds the threshold, else ``note``
    (or a sentence that the value agrees)."""
    rd = relative_difference(computed, seed)
    if rd is not None and abs(rd) > GAP_THRESHOLD:
        text = why_gap
    elif rd is not None:
        text = note or f"agrees within {GAP_THRESHOLD:.0%}."
    else:
        text = note or why_gap
    return Comparison(group, name, computed, seed, unit, where, text)


def missing_explanations(rows) -> list[Comparison]:
    """Rows whose gap exceeds the threshold but that have no explanation."""
    return [r for r in rows if r.large_gap and not r.explanation.strip()]


def to_frame(rows) -> pd.DataFrame:
    """The rows as a tidy table (one row per quantity)."""
    cols = ["group", "name", "computed", "seed", "unit", "relative_difference", "large_gap", "where", "explanation"]
    return pd.DataFrame([r.to_dict() for r in rows], columns=cols)


def _fmt(value) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    v = float(value)
    if not math.isfinite(v):
        return "–"
    return f"{v:.3e}" if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3) else f"{v:.4g}"


def to_markdown(rows) -> str:
    """A Markdown table: quantity | computed | seed | gap | where | why."""
    lines = ["| quantity | computed | seed | unit | gap | seed ref. | comment |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        rd = r.relative_difference
        gap = "–" if rd is None else f"{rd:+.1%}" + (" **>20%**" if r.large_gap else "")
        lines.append(f"| {r.name} | {_fmt(r.computed)} | {_fmt(r.seed)} | {r.unit} | {gap} | {r.where} | "
                     f"{r.explanation.replace('|', '/')} |")
    return "\n".join(lines)
