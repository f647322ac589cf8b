"""Exceedance per case and limit state (TB 10761-2013 limits from the data file)."""

import json

import numpy as np
import pytest

from fragility.stats import limit_states as ex
from fragility.campaign import schema as rs
from fragility.errors import UserInputError


def _table():
    t = rs.synthetic_results({1: 0.3}, {1: 0.4}, n_records=1, n_irregularity=1, im_levels=(0.1, 0.2, 0.3, 0.4, 0.5), seed=0)
    t["max_qp"] = [0.5, 0.8, 0.81, 0.2, 0.2]
    t["max_dpp"] = [0.1, 0.1, 0.1, 0.9, 0.1]
    t["max_sum_q_kN"] = [10.0, 55.0, 10.0, 10.0, 10.0]
    t["max_wheel_lift_mm"] = [1.0, 1.0, 30.0, 1.0, 1.0]
    t["derailed"] = [False, False, False, False, True]
    t["diverged"] = [False, False, False, False, False]
    return t


def test_shipped_limits_are_tb10761_values():
    """Seed Table 2 (TB 10761-2013): Q/P 0.8, dP/P 0.8, sum Q 55 kN; lift 25 mm; 'any' of the three."""
    limits = ex.load_limits()
    assert (limits["qp"].limit, limits["dpp"].limit, limits["sum_q"].limit, limits["lift"].limit) == (0.8, 0.8, 55.0, 25.0)
    assert limits["qp"].column == "max_qp" and "TB 10761-2013" in limits["sum_q"].source
    assert limits["any"].members == ("qp", "dpp", "sum_q")


def test_strict_exceedance_and_derailed_exceeds_all():
    """A value equal to the limit is safe (limit is 'index <= limit'); a derailed case exceeds every limit state."""
    exc = ex.evaluate(_table())
    t = exc.table
    assert t["qp"].tolist() == [False, False, True, False, True]
    assert t["dpp"].tolist() == [False, False, False, True, True]
    assert t["sum_q"].tolist() == [False, False, False, False, True]
    assert t["any"].tolist() == [False, False, True, True, True]
    assert t["lift"].tolist() == [False, False, True, False, True]
    long = exc.long()
    assert len(long) == 5 * 5 and int(long["exceeded"].sum()) == 2 + 2 + 1 + 3 + 2


def test_diverged_and_nan_cases_are_excluded_and_counted():
    """Diverged cases (and NaN maxima) leave the table and are counted per model."""
    t = _table()
    t.loc[0, "diverged"] = True
    t.loc[1, "max_dpp"] = np.nan
    exc = ex.evaluate(t)
    assert len(exc.table) == 3 and exc.n_excluded == {1: 2}
    assert exc.excluded_case_ids == [int(t.loc[0, "case_id"]), int(t.loc[1, "case_id"])]


def test_user_limits_from_option_and_file(tmp_path):
    """--limit NAME=COLUMN:VALUE adds a limit; a JSON file replaces the defaults; bad specs are user errors."""
    lim = ex.parse_limit_option("dpp65=max_dpp:0.65")
    assert (lim.name, lim.column, lim.limit) == ("dpp65", "max_dpp", 0.65)
    exc = ex.evaluate(_table(), extra=[lim])
    assert exc.table["dpp65"].tolist() == [False, False, False, True, True]
    path = tmp_path / "limits.json"
    path.write_text(json.dumps({"limit_states": {"fz": {"column": "max_fz_kN", "limit": 100.0}}}))
    assert list(ex.load_limits(path)) == ["fz"]
    for bad in ("dpp65", "x=unknown_col:1", "x=max_dpp:abc"):
        with pytest.raises(UserInputError):
            ex.parse_limit_option(bad)
    path.write_text("{")
    with pytest.raises(UserInputError):
        ex.load_limits(path)
