"""Readers, writer and CLI of ground-motion records (fragility.records.io, fragility records ...).

Independent reference for the El Centro facts: docs/physics.md §11 and the
shipped README (two public copies of the classic record agree: 1560 samples at dt = 0.02 s,
PGA −0.31882 g at t = 2.02 s).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ground_motions
from fragility.errors import UserInputError
from fragility.records import G_MPS2, load_record, read_at2, read_one_column, read_record, scale_to_pga, write_at2
from fragility.records.record import Record

DATA = Path(__file__).parent / "data" / "records"
REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def elcentro():
    return load_record("elcentro_1940_ns")


# -- El Centro facts -------------------------------------------------------------------------

def test_elcentro_npts_dt_pga(elcentro):
    """1560 samples, dt 0.02 s, PGA 0.3188 g at 2.02 s (docs/physics.md §11, sources S5/S6)."""
    assert elcentro.npts == 1560
    assert elcentro.dt_s == pytest.approx(0.02, rel=1e-9)
    assert elcentro.duration_s == pytest.approx(31.18, abs=1e-9)
    assert elcentro.pga_g == pytest.approx(0.3188, abs=5e-5)
    assert elcentro.t_pga_s == pytest.approx(2.02, abs=1e-9)
    assert elcentro.acc_g[int(round(2.02 / 0.02))] < 0  # the peak is negative in this copy
    assert elcentro.units == "g" and elcentro.metadata["component"].startswith("NS")


def test_elcentro_held_in_si(elcentro):
    """Inside, m/s²: PGA 0.31882 g × 9.80665 m/s² (standard gravity, CGPM 1901) = 3.1266 m/s²."""
    assert elcentro.pga_mps2 == pytest.approx(0.31882 * 9.80665, rel=1e-12)
    assert not elcentro.acc_mps2.flags.writeable


def test_scaled_to_0p3g_reads_0p300g(elcentro):
    """Scaling is linear: factor 0.3/0.31882 = 0.94097 gives PGA 0.300 g (definition of PGA scaling)."""
    scaled, factor = scale_to_pga(elcentro.acc_mps2, 0.3 * G_MPS2)
    assert factor == pytest.approx(0.3 / 0.31882, rel=1e-12)
    assert np.max(np.abs(scaled)) / G_MPS2 == pytest.approx(0.300, abs=5e-4)
    assert elcentro.with_acc(scaled, note="0.3g").pga_g == pytest.approx(0.3, rel=1e-12)


# -- AT2 ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("header", ["new", "old"])
def test_at2_round_trip_identical(elcentro, tmp_path, header):
    """write_at2 → read_at2 gives back the same record (17 significant digits round-trip an
    IEEE double exactly, IEEE 754 §5.12.2), in both PEER header variants (docs/physics.md §11)."""
    path = write_at2(elcentro, tmp_path / f"elc_{header}.AT2", header=header)
    back = read_at2(path)
    assert back.npts == elcentro.npts and back.dt_s == elcentro.dt_s and back.units == "g"
    np.testing.assert_array_equal(back.acc_g, elcentro.acc_g)
    np.testing.assert_allclose(back.acc_mps2, elcentro.acc_mps2, rtol=1e-15, atol=0)
    assert back.metadata["station"] == elcentro.metadata["station"]
    assert back.metadata["component"] == elcentro.metadata["component"]
    assert not list(tmp_path.glob("*.tmp"))  # no temporary left behind


def test_at2_both_header_variants_parse_to_the_same_values():
    """The hand-written new- and old-style headers (docs/physics.md §11) hold the first 12 El Centro
    samples of the shipped two-column file; both read to those values, NPTS 12, DT 0.02 s."""
    new = read_at2(DATA / "elcentro_head_new_header.AT2")
    old = read_at2(DATA / "elcentro_head_old_header.AT2")
    ref = load_record("elcentro_1940_ns").acc_mps2[:12]
    for rec in (new, old):
        assert rec.npts == 12 and rec.dt_s == pytest.approx(0.02) and rec.units == "g"
        np.testing.assert_allclose(rec.acc_mps2, ref, rtol=1e-12)
    assert new.metadata["event"] == "Imperial Valley-02" and new.metadata["date"] == "5/19/1940"
    assert new.metadata["station"] == "El Centro Array #9" and new.metadata["component"] == "180"
    assert old.metadata["station"] == "EL CENTRO ARRAY #9" and old.metadata["date"] == "5/19/40"


def test_at2_units_from_header(tmp_path):
    """'UNITS OF CM/S/S' means 0.01 m/s² per unit (SI definition of the gal)."""
    text = (DATA / "elcentro_head_new_header.AT2").read_text().replace("UNITS OF G", "UNITS OF CM/S/S")
    (tmp_path / "cm.AT2").write_text(text)
    rec_cm = read_at2(tmp_path / "cm.AT2")
    rec_g = read_at2(DATA / "elcentro_head_new_header.AT2")
    assert rec_cm.units == "cm/s2"
    np.testing.assert_allclose(rec_cm.acc_mps2 * G_MPS2 / 0.01, rec_g.acc_mps2, rtol=1e-12)


# -- plain text ------------------------------------------------------------------------------

def test_one_and_two_column_agree(elcentro, tmp_path):
    """The same samples as one column (dt given) and in cm/s² read to the same SI record
    (1 g = 980.665 cm/s², exact by definition of standard gravity)."""
    np.savetxt(tmp_path / "one.txt", elcentro.acc_g * 980.665)
    one = read_one_column(tmp_path / "one.txt", dt_s=0.02, units="cm/s2")
    np.testing.assert_allclose(one.acc_mps2, elcentro.acc_mps2, rtol=1e-12, atol=1e-15)
    auto = read_record(tmp_path / "one.txt", dt_s=0.02, units="cm/s2")
    assert auto.npts == 1560
    np.savetxt(tmp_path / "two.txt", np.column_stack([elcentro.time_s, elcentro.acc_mps2]))
    two = read_record(tmp_path / "two.txt", units="m/s2")
    assert two.dt_s == pytest.approx(0.02) and two.pga_g == pytest.approx(elcentro.pga_g, rel=1e-12)


def test_record_is_frozen(elcentro):
    """The record is an immutable value (frozen dataclass, read-only array)."""
    with pytest.raises(Exception):
        elcentro.dt_s = 0.01
    with pytest.raises(ValueError):
        elcentro.acc_mps2[0] = 1.0


# -- malformed input ---------------------------------------------------------------------------

GOOD_AT2 = (DATA / "elcentro_head_new_header.AT2").read_text().splitlines()

BAD_FILES = {
    # name: (file text, line number that must be named or None)
    "truncated.AT2": ("\n".join(GOOD_AT2[:-1]) + "\n", 7),
    "no_dt.AT2": ("\n".join(GOOD_AT2[:3] + ["NPTS=     12,"] + GOOD_AT2[4:]) + "\n", 4),
    "text_in_data.AT2": ("\n".join(GOOD_AT2[:5] + [GOOD_AT2[5].replace(".2770000E-02", "abc")] + GOOD_AT2[6:]) + "\n", 6),
    "nan_in_data.AT2": ("\n".join(GOOD_AT2[:6] + [GOOD_AT2[6].replace(".8640000E-02", "NaN")]) + "\n", 7),
    "bad_units.AT2": ("\n".join(GOOD_AT2[:2] + ["ACCELERATION TIME SERIES IN UNITS OF FURLONGS"] + GOOD_AT2[3:]) + "\n", 3),
    "header_only.AT2": ("\n".join(GOOD_AT2[:2]) + "\n", None),
    "two_col_text.txt": ("# units: g\n0.00 0.1\n0.02 zero\n", 3),
    "two_col_nan.txt": ("# units: g\n0.00 0.1\n0.02 nan\n0.04 0.0\n", 3),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_malformed_file_raises_one_line_naming_file_and_line(tmp_path, name):
    """Each malformed file is refused with one UserInputError line naming the file and line
    (the project's error contract, docs/design.md §5: one clear line, never a traceback)."""
    text, line = BAD_FILES[name]
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(UserInputError) as info:
        read_record(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    if line is not None:
        assert f"line {line}" in message


def test_unknown_units_and_missing_dt_are_user_errors(tmp_path):
    """Plain-text files without units, and one-column files without dt, are refused (no guessing)."""
    (tmp_path / "a.txt").write_text("0.1\n0.2\n0.3\n")
    with pytest.raises(UserInputError, match="units"):
        read_record(tmp_path / "a.txt", dt_s=0.01)
    with pytest.raises(UserInputError, match="time step"):
        read_record(tmp_path / "a.txt", units="g")
    with pytest.raises(UserInputError, match="unknown acceleration units"):
        read_record(tmp_path / "a.txt", units="furlongs", dt_s=0.01)
    with pytest.raises(UserInputError):
        Record(name="x", dt_s=0.01, acc_mps2=[0.0, np.nan, 1.0])


# -- CLI ---------------------------------------------------------------------------------------

def _cli(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(REPO_ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "fragility", "records", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)


@pytest.mark.parametrize("name", ["truncated.AT2", "no_dt.AT2", "text_in_data.AT2", "nan_in_data.AT2"])
def test_cli_bad_file_exit_2_one_line(tmp_path, name):
    """`fragility records show BADFILE` exits 2 with exactly one stderr line, no traceback
    (fragility.cli contract)."""
    text, line = BAD_FILES[name]
    (tmp_path / name).write_text(text)
    proc = _cli("show", str(tmp_path / name), cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert name in lines[0] and f"line {line}" in lines[0]
    assert proc.stdout == ""


def test_cli_show_json_from_other_directory(tmp_path):
    """`records show elcentro_1940_ns --json` from an unrelated working directory finds the shipped
    record through importlib.resources and prints one JSON object with the §11 facts."""
    proc = _cli("show", "elcentro_1940_ns", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["npts"] == 1560 and out["dt_s"] == pytest.approx(0.02)
    assert out["pga_g"] == pytest.approx(0.3188, abs=5e-5) and out["t_pga_s"] == pytest.approx(2.02)
    assert out["duration_s"] == pytest.approx(31.18) and out["units"] == "g"
    assert Path(out["source"]).is_file() and Path(out["source"]) == ground_motions.record_path("elcentro_1940_ns")
    assert len(proc.stdout.strip().splitlines()) == 1


def test_cli_list_and_spectrum_plot(tmp_path):
    """`records list --json` names the shipped record; `records spectrum --plot` writes a PNG and
    reports PSA(0.5 s) equal to the library value (same Nigam–Jennings code path)."""
    proc = _cli("list", "--json", cwd=tmp_path)
    assert proc.returncode == 0 and "elcentro_1940_ns" in [r["name"] for r in json.loads(proc.stdout)["records"]]
    png = tmp_path / "spec.png"
    proc = _cli("spectrum", "elcentro_1940_ns", "--periods", "0.5:1:2", "--json", "--plot", str(png), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out["psa_g"][0] == pytest.approx(0.916, abs=0.002)


def test_cli_spectrum_error_writes_no_plot(tmp_path):
    """A bad record gives exit 2 and no PNG (nothing half-written, docs/design.md §5)."""
    png = tmp_path / "never.png"
    proc = _cli("spectrum", str(tmp_path / "missing.AT2"), "--plot", str(png), cwd=tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert not png.exists()
