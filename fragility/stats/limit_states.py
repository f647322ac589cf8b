"""Exceedance of running-safety limit states, one row per case (docs/design.md §4).

A case exceeds a limit state when its maximum is strictly greater than the limit
(TB 10761-2013 states the limits as "index <= limit" for a safe run, seed Table 2). A derailed
case exceeds every limit state; a diverged case (or one whose maximum is NaN) is excluded and
counted. The limits and their source clause are data: ``fragility/data/limits.json``; a user
may replace that file or add limits of their own.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from fragility.errors import UserInputError
from fragility.campaign.schema import COLUMN_NAMES

#: key columns copied from the results into the exceedance table
KEY_COLUMNS = ("case_id", "model", "record", "irregularity_sample", "speed_kmh", "im_name", "im", "derailed")


@dataclass(frozen=True)
class LimitState:
    """A limit state: ``column > limit`` (or any member exceeded, for a composite)."""

    name: str
    column: str | None
    limit: float | None
    unit: str = "-"
    description: str = ""
    source: str = ""
    members: tuple[str, ...] = ()

    @property
    def is_composite(self) -> bool:
        return bool(self.members)


def _parse_limits(data: dict, origin: str) -> dict[str, LimitState]:
    if not isinstance(data, dict) or not isinstance(data.get("limit_states"), dict):
        raise UserInputError(f"{origin}: expected an object with a 'limit_states' table")
    out: dict[str, LimitState] = {}
    for name, spec in data["limit_states"].items():
        if not isinstance(spec, dict):
            raise UserInputError(f"{origin}: limit state {name!r} must be an object")
        try:
            out[name] = make_limit(name, spec["column"], spec["limit"], unit=spec.get("unit", "-"),
                                   description=spec.get("description", ""), source=spec.get("source", ""))
        except KeyError as exc:
            raise UserInputError(f"{origin}: limit state {name!r} lacks {exc.args[0]!r}") from None
    for name, spec in (data.get("composites") or {}).items():
        members = tuple(spec.get("members", ())) if isinstance(spec, dict) else ()
        unknown = [m for m in members if m not in out]
        if not members or unknown:
            raise UserInputError(f"{origin}: composite {name!r} needs members among {sorted(out)}")
        out[name] = LimitState(name, None, None, description=spec.get("description", ""),
                               source=spec.get("source", ""), members=members)
    return out


def make_limit(name: str, column: str, limit, unit: str = "-", description: str = "", source: str = "user") -> LimitState:
    """A simple limit state ``column > limit``; UserInputError for an unknown column or bad value."""
    if not name or not str(name).replace("_", "").replace("-", "").isalnum():
        raise UserInputError(f"limit-state name {name!r} must be letters, digits, '_' or '-'")
    if column not in COLUMN_NAMES:
        raise UserInputError(f"limit state {name!r}: unknown results column {column!r}")
    try:
        value = float(limit)
    except (TypeError, ValueError):
        raise UserInputError(f"limit state {name!r}: limit {limit!r} is not a number") from None
    if not math.isfinite(value):
        raise UserInputError(f"limit state {name!r}: limit must be finite")
    return LimitState(str(name), column, value, unit, description, source)


def load_limits(path: str | Path | None = None) -> dict[str, LimitState]:
    """The limit states of ``path`` (a JSON file like the shipped one) or the shipped defaults."""
    if path is None:
        text = (resources.files("fragility") / "data" / "limits.json").read_text(encoding="utf-8")
        origin = "fragility/data/limits.json"
    else:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as exc:
            raise UserInputError(f"cannot read limits file {path}: {exc.strerror}") from None
        origin = str(path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserInputError(f"malformed limits file {origin}: {exc}") from None
    return _parse_limits(data, origin)


def with_campaign_limits(specs: dict | None) -> dict[str, LimitState]:
    """The shipped limit states with a campaign's own replacing or added to them.

    ``specs`` maps a name to ``{"column", "limit", "unit", "description", "source"}``: the
    ``limits`` table of a campaign file, as :meth:`fragility.campaign.config.Campaign.to_dict`
    writes it and a results store's manifest keeps it.
    """
    limits = load_limits()
    for name, spec in (specs or {}).items():
        if not isinstance(spec, dict) or "column" not in spec or "limit" not in spec:
            raise UserInputError(f"limit state {name!r}: expected a table with column and limit")
        limits[name] = make_limit(name, spec["column"], spec["limit"], unit=spec.get("unit", "-"),
                                  description=spec.get("description", ""), source=spec.get("source", "campaign"))
    return limits


def parse_limit_option(text: str) -> LimitState:
    """A user limit from the command line: ``NAME=COLUMN:VALUE`` (e.g. ``dpp65=max_dpp:0.65``)."""
    name, sep, rest = text.partition("=")
    column, sep2, value = rest.rpartition(":")
    if not sep or not sep2:
        raise UserInputError(f"--limit {text!r}: expected NAME=COLUMN:VALUE, e.g. dpp65=max_dpp:0.65")
    return make_limit(name.strip(), column.strip(), value.strip())


@dataclass
class Exceedance:
    """The exceedance table and what was left out.

    ``table`` has the :data:`KEY_COLUMNS` and one boolean column per limit state (named as the
    limit state), one row per included case. ``n_excluded`` counts excluded cases per model.
    ``ratios`` has, row for row, the demand-to-capacity ratio of each limit state: index / limit
    (NaN for a limit <= 0), the largest member ratio for a composite (Jalayer, Franchin & Pinto
    2007), +inf for a derailed case; a case exceeds exactly where its ratio is above 1.
    """

    table: pd.DataFrame
    limits: dict[str, LimitState]
    n_excluded: dict[int, int] = field(default_factory=dict)
    excluded_case_ids: list[int] = field(default_factory=list)
    ratios: pd.DataFrame | None = None

    @property
    def limit_state_names(self) -> list[str]:
        return list(self.limits)

    def long(self) -> pd.DataFrame:
        """The same data with one row per case and limit state (column ``limit_state``, ``exceeded``)."""
        return self.table.melt(id_vars=list(KEY_COLUMNS), value_vars=self.limit_state_names,
                               var_name="limit_state", value_name="exceeded")


def evaluate(results: pd.DataFrame, limits: dict[str, LimitState] | None = None,
             extra: list[LimitState] | tuple = ()) -> Exceedance:
    """Per case and limit state: does the case exceed it?

    ``limits`` defaults to :func:`load_limits`; ``extra`` adds user limits (a name already in
    ``limits`` is replaced). A derailed case exceeds every limit state; a diverged case, or one
    with a NaN in a column a limit state reads, is excluded and counted in ``n_excluded``.
    """
    limits = dict(load_limits() if limits is None else limits)
    for ls in extra:
        limits[ls.name] = ls
    simple = [ls for ls in limits.values() if not ls.is_composite]
    columns = sorted({ls.column for ls in simple})
    missing = [c for c in columns + list(KEY_COLUMNS) + ["diverged"] if c not in results.columns]
    if missing:
        raise UserInputError(f"results lack column(s) {', '.join(missing)}")
    values = results[columns].to_numpy(dtype=float) if columns else np.empty((len(results), 0))
    excluded = results["diverged"].to_numpy(bool) | np.isnan(values).any(axis=1)
    kept = results.loc[~excluded]
    derailed = kept["derailed"].to_numpy(bool)
    table = kept[list(KEY_COLUMNS)].reset_index(drop=True)
    ratios = pd.DataFrame(index=table.index)
    for ls in simple:
        value = kept[ls.column].to_numpy(float)
        table[ls.name] = (value > ls.limit) | derailed
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = value / ls.limit if ls.limit > 0 else np.full(len(value), np.nan)
        ratios[ls.name] = np.where(derailed, np.inf, ratio)
    for ls in limits.values():
        if ls.is_composite:
            table[ls.name] = table[list(ls.members)].any(axis=1).to_numpy() | derailed
            ratios[ls.name] = np.where(derailed, np.inf, ratios[list(ls.members)].max(axis=1, skipna=False).to_numpy())
    n_excluded = results.loc[excluded].groupby("model").size()
    return Exceedance(
        table=table,
        limits=limits,
        n_excluded={int(m): int(n) for m, n in n_excluded.items()},
        excluded_case_ids=[int(c) for c in results.loc[excluded, "case_id"]],
        ratios=ratios,
    )
