"""The per-case results table: its columns, the store reader and the synthetic generator."""

import json

import numpy as np
import pandas as pd
import pytest

from fragility.campaign import schema as rs
from fragility.errors import UserInputError


def _small():
    return rs.synthetic_results({1: 0.3, 2: 0.4}, {1: 0.4, 2: 0.4}, n_records=2, n_irregularity=2,
                                im_levels=(0.2, 0.4), seed=1, batch_size=5)


def test_column_set_matches_the_issue():
    """The results schema: 13 inputs (the profile pair's two among them), 7 overall maxima, 5 x 8
    per-wheel, 4 per-wheelset maxima, 2 flags = 66."""
    names = rs.COLUMN_NAMES
    assert len(names) == 13 + 7 + 5 * 8 + 4 + 2 == 66
    assert rs.INPUT_COLUMNS[-2:] == ("wheel_profile", "rail_profile")
    assert len(set(names)) == len(names)
    assert names[:3] == ("case_id", "batch_id", "model")
    for prefix in ("max_qp", "max_dpp", "max_fy_kN", "max_fz_kN", "max_lift_mm"):
        assert [f"{prefix}_w{i}{s}" for i in range(1, 5) for s in "lr"] == [n for n in names if n.startswith(prefix + "_w")]
    assert [n for n in names if n.startswith("max_sum_q_kN_ws")] == [f"max_sum_q_kN_ws{i}" for i in range(1, 5)]
    assert all(rs.COLUMN_DOCS[n] for n in names)
    kinds = {c.name: c.kind for c in rs.COLUMNS}
    assert kinds["max_contacts"] == "int" and kinds["derailed"] == "bool" and kinds["record"] == "str"


def test_store_round_trip_ignores_tmp_files(tmp_path):
    """read_results_dir concatenates batch_*.parquet (not *.tmp) back to the written table."""
    table = _small()
    rs.write_results_dir(tmp_path, table)
    files = rs.batch_files(tmp_path)
    assert len(files) == int(table["batch_id"].max()) + 1 == 4  # 16 cases, 5 per batch
    table.iloc[:3].to_parquet(tmp_path / "batches" / "batch_00009.parquet.tmp")  # a batch in progress
    back = rs.read_results_dir(tmp_path)
    assert len(back) == 16
    pd.testing.assert_frame_equal(back, table.sort_values("case_id").reset_index(drop=True), check_dtype=False)
    assert back["max_contacts"].dtype == np.int64 and back["derailed"].dtype == bool


@pytest.mark.parametrize("damage", ["no_dir", "no_manifest", "bad_manifest", "no_batches", "bad_parquet",
                                    "missing_column", "bad_model", "duplicate_case"])
def test_malformed_store_is_a_user_error(tmp_path, damage):
    """Every malformed store gives one UserInputError (one line), never a raw exception."""
    table = _small()
    root = tmp_path / "store"
    rs.write_results_dir(root, table)
    first = rs.batch_files(root)[0]
    if damage == "no_dir":
        root = tmp_path / "absent"
    elif damage == "no_manifest":
        (root / "manifest.json").unlink()
    elif damage == "bad_manifest":
        (root / "manifest.json").write_text("{not json")
    elif damage == "no_batches":
        for f in rs.batch_files(root):
            f.unlink()
    elif damage == "bad_parquet":
        first.write_bytes(b"PAR1 this is not parquet")
    elif damage == "missing_column":
        pd.read_parquet(first).drop(columns=["max_qp"]).to_parquet(first)
    elif damage == "bad_model":
        pd.read_parquet(first).assign(model=7).to_parquet(first)
    elif damage == "duplicate_case":
        pd.read_parquet(first).assign(case_id=0).to_parquet(first)
    with pytest.raises(UserInputError) as err:
        rs.read_results_dir(root)
    assert "\n" not in str(err.value)


def test_synthetic_results_are_paired_and_follow_the_fragility():
    """Common random numbers: each (record, irregularity, speed, im) once per model; P(Q/P > 0.8) = Phi(ln(im/theta)/beta)."""
    from scipy.special import ndtr

    theta, beta = {1: 0.3, 2: 0.5}, {1: 0.4, 2: 0.3}
    table = rs.synthetic_results(theta, beta, n_records=25, n_irregularity=16, im_levels=(0.3, 0.5), seed=2)
    counts = table.groupby(list(rs.PAIR_KEYS) + ["model"]).size()
    assert counts.max() == 1 and len(counts) == 2 * 25 * 16 * 2
    for (model, im), rows in table.groupby(["model", "im"]):
        p = ndtr(np.log(im / theta[model]) / beta[model])
        share = float((rows["max_qp"] > 0.8).mean())
        assert abs(share - p) < 3.0 * np.sqrt(p * (1 - p) / len(rows)) + 1e-9  # binomial 3-sigma, n = 400
    wheels = table[[f"max_qp_{w}" for w in rs.WHEELS]].max(axis=1)
    np.testing.assert_allclose(wheels, table["max_qp"])  # the overall maximum is the largest wheel's


def test_manifest_is_json_object(tmp_path):
    """write_results_dir records the schema version; a non-object manifest is rejected."""
    rs.write_results_dir(tmp_path, _small(), manifest={"campaign": "test"})
    meta = rs.read_manifest(tmp_path)
    assert meta["schema_version"] == rs.SCHEMA_VERSION and meta["campaign"] == "test"
    (tmp_path / "manifest.json").write_text(json.dumps([1, 2]))
    with pytest.raises(UserInputError):
        rs.read_manifest(tmp_path)


def test_a_table_without_profile_columns_ran_the_default_pair():
    """Schema version 1 tables (before profile pairs were a factor) read as LMA on CHN60."""
    table = rs.synthetic_results({1: 0.3}, {1: 0.4}, n_records=2, n_irregularity=1, im_levels=(0.2,), seed=1)
    old = table.drop(columns=["wheel_profile", "rail_profile"])
    again = rs.validate_results(old)
    assert set(again["wheel_profile"]) == {"lma"} and set(again["rail_profile"]) == {"chn60"}
    pd.testing.assert_frame_equal(again[list(rs.COLUMN_NAMES)], table[list(rs.COLUMN_NAMES)])
