"""Exports of fitted fragility curves: our table (CSV/JSON), pelicun's CSV, OpenQuake NRML 0.5.

Formats (written with the standard library only; neither pelicun nor OpenQuake is needed):

* fragility table — one row per (model, limit state, speed, IM): theta, beta, standard errors,
  Wald and bootstrap intervals, cases and exceedances per stripe, fit diagnostics;
* pelicun damage-model CSV (pelicun 3 ``fragility.csv`` layout): columns ``ID``, ``Incomplete``,
  ``Demand-Type``, ``Demand-Unit``, ``Demand-Offset``, ``Demand-Directional``, ``LS1-Family``,
  ``LS1-Theta_0`` (median, in the demand unit), ``LS1-Theta_1`` (lognormal dispersion beta).
  Our limit states are different indices, not sequential damage states, so each curve is its
  own component with one limit state. A curve without a fit is kept with ``Incomplete`` = 1;
* OpenQuake NRML 0.5 ``fragilityModel`` with continuous ``logncdf`` functions, one file per
  limit state and IM. OpenQuake takes the mean and standard deviation of the IML itself (not of
  ln IML; OpenQuake engine manual, "Fragility Models"), so theta and beta are converted with
  :func:`fragility.stats.curves.lognormal_mean_std`. Curves without a fit are left out (an XML
  comment names them).
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd

from fragility.stats.curves import lognormal_mean_std
from fragility.errors import UserInputError
from fragility.files import atomic_write_text
from fragility.jsonout import to_jsonable

NRML_NS = "http://openquake.org/xmlns/nrml/0.5"

#: columns of the fragility table, in order
TABLE_COLUMNS = (
    "model", "limit_state", "speed_kmh", "im_name", "identifiable", "reason",
    "theta", "beta", "theta_se", "beta_se", "cov_lntheta_beta", "ci_level",
    "theta_wald_lo", "theta_wald_hi", "beta_wald_lo", "beta_wald_hi",
    "theta_boot_lo", "theta_boot_hi", "beta_boot_lo", "beta_boot_hi", "n_bootstrap", "n_bootstrap_ok",
    "n_cases", "n_exceed", "n_excluded", "n_stripes", "im_levels", "n_per_stripe", "k_per_stripe",
    "im_min", "im_max", "design", "method", "loglik", "n_iter", "converged", "gof_chi2", "gof_dof", "gof_p",
    "limit", "limit_column", "limit_source",
)

PELICUN_COLUMNS = ("ID", "Incomplete", "Demand-Type", "Demand-Unit", "Demand-Offset", "Demand-Directional",
                   "LS1-Family", "LS1-Theta_0", "LS1-Theta_1")

#: our IM names -> pelicun demand types (pelicun.base.EDP_to_demand_type keys)
PELICUN_DEMAND_TYPE = {"pga_g": "Peak Ground Acceleration", "sa_g": "Spectral Acceleration"}


def fragility_table(curves: pd.DataFrame) -> pd.DataFrame:
    """The curves table reduced to :data:`TABLE_COLUMNS` (those present), in that order."""
    return curves[[c for c in TABLE_COLUMNS if c in curves.columns]].reset_index(drop=True)


def _curve_id(row, sep: str) -> str:
    parts = []
    if "model" in row and row["model"] == row["model"]:
        parts.append(f"M{int(row['model'])}")
    if "limit_state" in row:
        parts.append(str(row["limit_state"]))
    if "speed_kmh" in row and row["speed_kmh"] == row["speed_kmh"]:
        parts.append(f"v{row['speed_kmh']:g}".replace(".", "p"))
    return sep.join(["CRH2"] + parts)


def pelicun_table(curves: pd.DataFrame) -> pd.DataFrame:
    """The curves in pelicun's damage-model CSV layout (one component per curve)."""
    rows = []
    for row in curves.to_dict("records"):
        ok = bool(row["identifiable"])
        im_name = row.get("im_name", "pga_g")
        rows.append({
            "ID": _curve_id(row, "."),
            "Incomplete": 0 if ok else 1,
            "Demand-Type": PELICUN_DEMAND_TYPE.get(im_name, im_name),
            "Demand-Unit": "g",
            "Demand-Offset": 0,
            "Demand-Directional": 1,
            "LS1-Family": "lognormal",
            "LS1-Theta_0": row["theta"] if ok else np.nan,
            "LS1-Theta_1": row["beta"] if ok else np.nan,
        })
    return pd.DataFrame(rows, columns=list(PELICUN_COLUMNS))


def nrml_imt(im_name: str, sa_period_s: float | None = None) -> str:
    """OpenQuake's IMT string of our IM name (``PGA``, ``SA(T)``)."""
    if im_name == "pga_g":
        return "PGA"
    if im_name == "sa_g":
        if sa_period_s is None:
            raise UserInputError("NRML export of sa_g curves needs the spectral period (--sa-period)")
        return f"SA({float(sa_period_s):g})"
    raise UserInputError(f"no OpenQuake IMT for im_name {im_name!r}")


def nrml_fragility_model(curves: pd.DataFrame, limit_state: str, im_name: str = "pga_g",
                         sa_period_s: float | None = None) -> str | None:
    """NRML 0.5 XML text of the curves of one limit state and IM, or None when none has a fit."""
    sel = curves[(curves["limit_state"] == limit_state)]
    if "im_name" in sel.columns:
        sel = sel[sel["im_name"] == im_name]
    fitted = sel[sel["identifiable"].astype(bool)]
    if fitted.empty:
        return None
    imt = nrml_imt(im_name, sa_period_s)
    ET.register_namespace("", NRML_NS)
    root = ET.Element(f"{{{NRML_NS}}}nrml")
    model = ET.SubElement(root, f"{{{NRML_NS}}}fragilityModel", id=f"crh2_running_safety_{limit_state}",
                          assetCategory="rolling_stock", lossCategory="structural")
    ET.SubElement(model, f"{{{NRML_NS}}}description").text = (
        f"CRH2 running-safety fragility, limit state {limit_state}, lognormal fit (fragility workbench)")
    ET.SubElement(model, f"{{{NRML_NS}}}limitStates").text = limit_state
    left_out = [_curve_id(r, "_") + f" ({r['reason']})" for r in sel[~sel["identifiable"].astype(bool)].to_dict("records")]
    if left_out:
        model.append(ET.Comment(" not identifiable, left out: " + "; ".join(left_out).replace("--", "- -") + " "))
    for row in fitted.to_dict("records"):
        mean, std = lognormal_mean_std(row["theta"], row["beta"])
        func = ET.SubElement(model, f"{{{NRML_NS}}}fragilityFunction", id=_curve_id(row, "_"),
                             format="continuous", shape="logncdf")
        ET.SubElement(func, f"{{{NRML_NS}}}imls", imt=imt, minIML=f"{row['im_min']:.6g}", maxIML=f"{row['im_max']:.6g}")
        ET.SubElement(func, f"{{{NRML_NS}}}params", ls=limit_state, mean=f"{float(mean):.8g}", stddev=f"{float(std):.8g}")
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _json_text(curves: pd.DataFrame) -> str:
    records = fragility_table(curves).to_dict("records")
    return json.dumps({"curves": to_jsonable(records)}, indent=2, allow_nan=False) + "\n"


def export_all(curves: pd.DataFrame, out_dir: str | Path, sa_period_s: float | None = None) -> list[Path]:
    """Write every export of ``curves`` into ``out_dir``; return the paths written.

    Files: ``fragility_table.csv``, ``fragility_table.json``, ``pelicun_fragility.csv`` and
    ``nrml_fragility_<limit_state>_<im_name>.xml`` per limit state with a fit. Every text is
    rendered first and each file is written atomically (:func:`fragility.files.atomic_write_text`),
    so a failure leaves no half-written file behind.
    """
    out = Path(out_dir)
    texts: dict[str, str] = {
        "fragility_table.csv": fragility_table(curves).to_csv(index=False, lineterminator="\n"),
        "fragility_table.json": _json_text(curves),
        "pelicun_fragility.csv": pelicun_table(curves).to_csv(index=False, lineterminator="\n"),
    }
    im_names = sorted(curves["im_name"].unique()) if "im_name" in curves.columns else ["pga_g"]
    for im_name in im_names:
        for ls in pd.unique(curves["limit_state"]):
            if im_name == "sa_g" and sa_period_s is None:
                continue  # no OpenQuake IMT without the period; the CLI says so
            xml = nrml_fragility_model(curves, ls, im_name, sa_period_s)
            if xml is not None:
                name = re.sub(r"[^A-Za-z0-9_-]", "_", f"nrml_fragility_{ls}_{im_name}") + ".xml"
                texts[name] = xml
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserInputError(f"cannot create export directory {out}: {exc.strerror}") from None
    written = []
    try:
        for name, text in texts.items():
            written.append(atomic_write_text(out / name, text))
    except OSError as exc:
        raise UserInputError(f"cannot write exports to {out}: {exc.strerror}") from None
    return written
