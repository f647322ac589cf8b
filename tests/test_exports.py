"""Exports: fragility table, pelicun damage-model CSV, OpenQuake NRML 0.5 continuous logncdf."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

from fragility.stats import exports
from fragility.campaign import schema as rs
from fragility.stats.curves import fit_curves

NS = {"n": "http://openquake.org/xmlns/nrml/0.5"}


@pytest.fixture(scope="module")
def curves():
    results = rs.synthetic_results({1: 0.3, 2: 0.4, 3: 1e6}, {1: 0.4, 2: 0.5, 3: 0.4}, n_records=5, n_irregularity=4,
                                   speeds=(250.0, 300.0), seed=5)
    return fit_curves(results, limit_states=["qp", "any"], n_bootstrap=50, random_state=0).table


def test_nrml_parses_with_expected_elements(curves):
    """OpenQuake manual (Fragility Models, NRML 0.5): fragilityModel > fragilityFunction format=continuous shape=logncdf
    > imls (imt, minIML, maxIML) + params (ls, mean, stddev), mean/stddev of the IML: theta exp(b^2/2), mean sqrt(e^b^2 - 1)."""
    xml = exports.nrml_fragility_model(curves, "qp", "pga_g")
    root = ET.fromstring(xml.encode())
    assert root.tag == "{http://openquake.org/xmlns/nrml/0.5}nrml"
    model = root.find("n:fragilityModel", NS)
    assert model.get("id") == "crh2_running_safety_qp" and model.find("n:limitStates", NS).text == "qp"
    funcs = model.findall("n:fragilityFunction", NS)
    fitted = curves[(curves["limit_state"] == "qp") & curves["identifiable"]]
    assert len(funcs) == len(fitted) == 4  # models 1, 2 at two speeds; model 3 never exceeds -> left out
    assert "CRH2_M3_qp_v250" in xml  # named in the comment
    for func, row in zip(funcs, fitted.to_dict("records")):
        assert func.get("format") == "continuous" and func.get("shape") == "logncdf"
        assert func.get("id") == f"CRH2_M{row['model']}_qp_v{row['speed_kmh']:g}"
        imls = func.find("n:imls", NS)
        assert imls.get("imt") == "PGA" and float(imls.get("minIML")) == pytest.approx(row["im_min"])
        params = func.find("n:params", NS)
        mean, std = float(params.get("mean")), float(params.get("stddev"))
        assert params.get("ls") == "qp"
        assert mean == pytest.approx(row["theta"] * np.exp(row["beta"] ** 2 / 2), rel=1e-7)
        assert std == pytest.approx(mean * np.sqrt(np.exp(row["beta"] ** 2) - 1), rel=1e-7)
        # inverting the moments gives back the fitted median and dispersion
        beta_back = np.sqrt(np.log1p((std / mean) ** 2))
        assert beta_back == pytest.approx(row["beta"], rel=1e-6)
        assert mean / np.exp(beta_back**2 / 2) == pytest.approx(row["theta"], rel=1e-6)


def test_pelicun_csv_has_its_columns(curves, tmp_path):
    """pelicun damage-model CSV: ID, Incomplete, Demand-Type/-Unit/-Offset/-Directional, LS1-Family/-Theta_0/-Theta_1."""
    written = exports.export_all(curves, tmp_path)
    table = pd.read_csv(tmp_path / "pelicun_fragility.csv")
    assert tuple(table.columns) == exports.PELICUN_COLUMNS
    assert len(table) == len(curves) == 2 * 2 * 3
    row = table[table["ID"] == "CRH2.M1.qp.v300"].iloc[0]
    ref = curves[(curves["model"] == 1) & (curves["limit_state"] == "qp") & (curves["speed_kmh"] == 300)].iloc[0]
    assert row["Incomplete"] == 0 and row["Demand-Type"] == "Peak Ground Acceleration" and row["Demand-Unit"] == "g"
    assert row["LS1-Family"] == "lognormal"
    assert row["LS1-Theta_0"] == pytest.approx(ref["theta"]) and row["LS1-Theta_1"] == pytest.approx(ref["beta"])
    bad = table[table["ID"] == "CRH2.M3.qp.v300"].iloc[0]
    assert bad["Incomplete"] == 1 and np.isnan(bad["LS1-Theta_0"])
    names = sorted(p.name for p in written)
    assert names == sorted(["fragility_table.csv", "fragility_table.json", "pelicun_fragility.csv",
                            "nrml_fragility_qp_pga_g.xml", "nrml_fragility_any_pga_g.xml"])
    assert not list(tmp_path.glob("*.tmp"))


def test_fragility_table_csv_and_json(curves, tmp_path):
    """The table keeps theta, beta, SEs, CIs, n per stripe and diagnostics; JSON has null for non-finite values."""
    exports.export_all(curves, tmp_path)
    csv = pd.read_csv(tmp_path / "fragility_table.csv")
    for col in ("theta", "beta", "theta_se", "beta_se", "theta_boot_lo", "beta_wald_hi", "n_per_stripe", "gof_p",
                "converged", "limit_source"):
        assert col in csv.columns
    assert csv["n_per_stripe"].iloc[0] == "20;20;20;20;20;20"
    data = json.loads((tmp_path / "fragility_table.json").read_text())
    m3 = [c for c in data["curves"] if c["model"] == 3][0]
    assert m3["identifiable"] is False and m3["theta"] is None and m3["reason"] == "no case exceeds the limit state"


def test_sa_curves_need_a_period():
    """OpenQuake spells spectral acceleration SA(T): without T the NRML IMT cannot be written."""
    from fragility.errors import UserInputError

    assert exports.nrml_imt("sa_g", 1.0) == "SA(1)"
    with pytest.raises(UserInputError):
        exports.nrml_imt("sa_g")
