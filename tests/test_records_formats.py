"""Ground-motion files as users have them: K-NET, COSMOS V2, CSMIP .V2, PEER variants, plain text.

Each test writes a small file of the real layout (line endings and encodings included) into
``tmp_path``, from the format's defining document as cited in the reader's docstring:

- PEER AT2: PEER Strong Motion Database (Pacific Engineering 1999-2000), NGA-West1 (Chiou et
  al. 2008), NGA-West2 (Ancheta et al. 2014, PEER Report 2013/03);
- K-NET / KiK-net ASCII: NIED format description (17 header lines, counts × Scale Factor,
  Max. Acc. after removing the mean of the whole record);
- COSMOS Strong-Motion Data Format v1.20 (2001): text header, integer and real headers, comment
  lines, data line with its Fortran format, End-of-data line;
- CSMIP / CDMG Volume 2: ``N POINTS OF ACCEL DATA EQUALLY SPACED AT dt SEC, IN UNITS OF ...``.

The expected values are computed here independently of the readers: from the numbers as
written (or, for K-NET, counts × scale − mean), PGA in g with g = 9.80665 m/s² (CGPM 1901).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fragility.cli import main
from fragility.errors import UserInputError
from fragility.records import read_record
from fragility.records.io import sniff_format

G = 9.80665


def signal(n: int, dt: float, amplitude: float, t_peak: float = 2.0, seed: int = 3) -> np.ndarray:
    """A deterministic accelerogram-like series: a Gaussian-windowed 2.3 Hz wave plus noise."""
    t = np.arange(n) * dt
    rng = np.random.default_rng(seed)
    return amplitude * (np.exp(-((t - t_peak) / 0.8) ** 2) * np.sin(2 * np.pi * 2.3 * (t - t_peak) + 1.2)
                        + 0.05 * rng.standard_normal(n))


def rows(values, per_line: int, fmt) -> list[str]:
    return ["".join(fmt(v) for v in values[i:i + per_line]) for i in range(0, len(values), per_line)]


def peak(acc_mps2: np.ndarray, dt: float) -> tuple[float, float]:
    """(PGA in g, time of the first largest |a|) computed directly."""
    i = int(np.argmax(np.abs(acc_mps2)))
    return float(abs(acc_mps2[i]) / G), i * dt


# -- builders of each real layout ----------------------------------------------------------------

def knet_file(counts: np.ndarray, rate_hz: int = 100, direction: str = "N-S",
              scale: tuple[int, int] = (7845, 8223790), max_acc: float | None = None) -> str:
    """A K-NET ASCII file (NIED layout, 17 header lines, 8 counts per line in 8-wide columns)."""
    gal = counts * scale[0] / scale[1]
    gal = gal - gal.mean()
    max_acc = float(np.max(np.abs(gal))) if max_acc is None else max_acc
    header = [
        "Origin Time       2011/03/11 14:46:00",
        "Lat.              38.103",
        "Long.             142.860",
        "Depth. (km)       24",
        "Mag.              9.0",
        "Station Code      MYG004",
        "Station Lat.      38.7294",
        "Station Long.     141.0218",
        "Station Height(m) 230",
        "Record Time       2011/03/11 14:46:45",
        f"Sampling Freq(Hz) {rate_hz}Hz",
        f"Duration Time(s)  {len(counts) // rate_hz}",
        f"Dir.              {direction}",
        f"Scale Factor      {scale[0]}(gal)/{scale[1]}",
        f"Max. Acc. (gal)   {max_acc:.3f}",
        "Last Correction   2011/03/11 14:46:30",
        "Memo.",
    ]
    return "\n".join(header + rows(counts, 8, lambda v: f"{int(v):8d}")) + "\n"


def knet_counts(n: int = 1000) -> np.ndarray:
    """Counts with a recorder offset of 1234 counts (which NIED's mean removal takes off)."""
    return np.round(1234 + signal(n, 0.01, 2.5e5)).astype(int)


def _fortran_f(value: float, width: int, decimals: int) -> str:
    text = f"{value:{width}.{decimals}f}"
    if text.startswith("0.") or text.startswith("-0."):  # Fortran drops the leading zero when short of room
        text = text.replace("0.", ".", 1)
    return text.rjust(width)[-width:]


def cosmos_record(values: np.ndarray, dt: float, quantity: str, units_text: str, channel: int = 1,
                  azimuth: str = "360", dt_real: float | None = None) -> list[str]:
    """One COSMOS v1.20 record: 13 text lines, 100 ints (10I8), 100 reals (6F13.6), 1 comment,
    the data line and 8F10.5 data, End-of-data."""
    n = len(values)
    text = [
        f"Corrected {quantity:<15s}(Format v01.20 with 13 text lines) Src: 24087v2.lis",
        "Northridge Earthquake                    Jan 17, 1994 04:30:55.4 PST",
        "Hypocenter: 34.209  -118.541   H= 18km(CIT)  ML=6.4(CIT)  Mw=6.7(CIT)",
        "Origin: 01/17/1994, 12:30:55.4 UTC (CIT)",
        "Statn No: 05- 24087  Code:CE-24087  CGS  Arleta - Nordhoff Ave. Fire Station",
        "Coords: 34.2360 -118.4390   Site geology: Alluvium",
        "Recorder: SMA-1  s/n:  2847 (  3 Chns of   3 at Sta) Sensor: FBA   s/n 1234",
        "Rcrd start time: 1/17/1994, 12:31:00.0 UTC (Q=5)  RcrdId: CE24087.1",
        f"Sta Chan {channel:3d}: {azimuth} deg (Rcrdr Chan {channel:2d}) Location: Free field",
        f"Raw record length = {n * dt:7.3f} sec, Uncor max = 12345 counts at 5.000 sec",
        "Processed: 02/20/94 12:00 CGS  Max = 302.700 cm/sec/sec at 5.560 sec",
        "Record filtered below  0.12 Hz (periods over  8.3 secs), and above 23.0 Hz",
        "Values used when parameter or data value is unknown/unspecified:   -999, -999.0",
    ]
    ints = [-999] * 100
    ints[0], ints[1] = {"acceleration": 1, "velocity": 2}[quantity], 2
    reals = [-999.0] * 100
    reals[0], reals[1] = 34.236, -118.439
    reals[61] = dt if dt_real is None else dt_real
    reals[62] = n * dt
    out = text + ["100 Integer-header values follow on  10 lines, Format= (10I8)"]
    out += rows(ints, 10, lambda v: f"{v:8d}")
    out += ["100 Real-header values follow on  17 lines, Format= (6F13.6)"]
    out += rows(reals, 6, lambda v: f"{v:13.6f}")
    out += ['  1 Comment line(s) follow, each starting with a "|":',
            "| Sensor: 2g full scale. Processed with CGS standard processing."]
    out += [f"{n:8d} {quantity} pts, approx {round(n * dt):4d} secs, units={units_text} (04), Format=(8F10.5)"]
    out += rows(values, 8, lambda v: _fortran_f(v, 10, 5))
    out += [f"End-of-data for Chan {channel:3d} {quantity}"]
    return out


def csmip_channel(acc: np.ndarray, dt: float, channel: int, direction: str) -> list[str]:
    """One channel of a CSMIP Volume 2 file: text header, integer and real headers, then the
    ACCEL, VELOC and DISPL series (8F10.3)."""
    n = len(acc)
    vel = np.cumsum(acc) * dt
    disp = np.cumsum(vel) * dt
    i_peak = int(np.argmax(np.abs(acc)))
    text = [
        "CORRECTED ACCELEROGRAM DATA",
        "CALIFORNIA STRONG MOTION INSTRUMENTATION PROGRAM",
        "NORTHRIDGE EARTHQUAKE JANUARY 17, 1994 04:31 PST",
        "STATION NO. 24087 34.236N, 118.439W",
        "ARLETA - NORDHOFF AVE. FIRE STATION",
        f"CHAN {channel}: {direction}",
        "ACCELEROGRAM BANDPASS-FILTERED WITH RAMPS AT .10-.12 AND 23.0-25.0 HZ.",
        f"{n} POINTS OF INSTRUMENT- AND BASELINE-CORRECTED DATA AT {round(1 / dt)} SAMPLES/SEC.",
        f"PEAK ACCELERATION = {acc[i_peak]:8.2f} CM/SEC/SEC AT {i_peak * dt:7.3f} SEC",
        "INTEGER HEADER VALUES",
    ]
    out = text + rows([1994, 1, 17, 12, 31, channel, n, 0, 0, 0] * 10, 16, lambda v: f"{v:5d}")
    out += ["REAL HEADER VALUES"]
    out += rows([34.236, -118.439, dt, n * dt] * 25, 10, lambda v: f"{v:8.3f}")
    for what, units, values in (("ACCEL", "CM/SEC/SEC", acc), ("VELOC", "CM/SEC", vel), ("DISPL", "CM", disp)):
        out += [f"{n:6d} POINTS OF {what} DATA EQUALLY SPACED AT {dt:5.3f} SEC, IN UNITS OF {units}"]
        out += rows(values, 8, lambda v: _fortran_f(v, 10, 3))
    return out


def at2_lines(values_g: np.ndarray, dt: float, layout: str) -> list[str]:
    """A PEER AT2 file in one of the three header layouts, values as PEER writes them (E15.7)."""
    n = len(values_g)
    headers = {
        "NGA-West2": ["PEER NGA STRONG MOTION DATABASE RECORD",
                      "Northridge-01, 1/17/1994, Arleta - Nordhoff Fire Sta, 360",
                      "ACCELERATION TIME SERIES IN UNITS OF G",
                      f"NPTS=  {n:5d}, DT=   {dt:.4f} SEC"],
        "NGA-West1": ["PEER NGA STRONG MOTION DATABASE RECORD",
                      "NORTHRIDGE 01/17/94 1231, ARLETA - NORDHOFF FIRE STA, 360",
                      "ACCELERATION TIME HISTORY IN UNITS OF G",
                      f"  {n:5d}    {dt:.4f}    NPTS, DT"],
        "Pacific Engineering": ["PEER STRONG MOTION DATABASE RECORD. PROCESSING BY PACIFIC ENGINEERING.",
                                "NORTHRIDGE 01/17/94 1231, ARLETA, 360",
                                "ACCELERATION TIME HISTORY IN UNITS OF G",
                                f" {n:5d}   {dt:.5f}    NPTS, DT"],
    }
    return headers[layout] + rows(values_g, 5, lambda v: f"{v:15.7E}")


def as_written(lines: list[str], start: int, width: int | None = None) -> np.ndarray:
    """The numbers of data lines ``lines[start:]`` as a plain float parse (the test's own)."""
    out = []
    for line in lines[start:]:
        if width:
            out += [float(line[i:i + width]) for i in range(0, len(line), width) if line[i:i + width].strip()]
        else:
            out += [float(tok) for tok in line.split()]
    return np.array(out)


def show_json(capsys, *args) -> dict:
    assert main(["records", "show", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def show_error(capsys, *args) -> str:
    assert main(["records", "show", *map(str, args)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


# -- K-NET / KiK-net ------------------------------------------------------------------------------

def test_knet_scale_factor_and_nied_mean_removal(tmp_path, capsys):
    """Scale Factor 7845(gal)/8223790 and integer counts give counts × 7845/8223790 gal, minus
    their mean (NIED's Max. Acc. convention), in m/s² (1 gal = 0.01 m/s²)."""
    counts = knet_counts()
    path = tmp_path / "MYG0041103111446.NS"
    path.write_text(knet_file(counts))
    gal = counts * 7845 / 8223790
    expected = (gal - gal.mean()) * 0.01
    rec = read_record(path)
    np.testing.assert_allclose(rec.acc_mps2, expected, rtol=1e-12, atol=1e-15)
    assert rec.units == "cm/s2" and rec.dt_s == pytest.approx(0.01)
    assert abs(rec.acc_mps2.mean()) < 1e-12  # the 1234-count offset is gone
    out = show_json(capsys, path)
    pga, t_pga = peak(expected, 0.01)
    assert out["format"] == "knet" and out["npts"] == 1000 and out["dt_s"] == pytest.approx(0.01)
    assert out["pga_g"] == pytest.approx(pga, rel=5e-3) and abs(out["t_pga_s"] - t_pga) <= 0.01
    header = out["header"]
    assert header["units"] == "gal" and header["dt_s"] == pytest.approx(0.01)
    assert header["station"] == "MYG004" and header["component"] == "NS"
    assert header["event"].startswith("2011/03/11 14:46:00 M9.0")
    assert header["mean_removed_gal"] == pytest.approx(gal.mean(), rel=1e-12)
    assert out["metadata"]["station_lat"] == "38.7294"


def test_kiknet_borehole_component_and_crlf(tmp_path):
    """KiK-net files use the same layout; the .EW1 extension (or Dir. 1-3) marks the borehole
    sensor, .EW2 the surface one. CRLF line endings read the same as LF."""
    counts = knet_counts()
    lf, crlf = tmp_path / "IWTH250806132943.EW1", tmp_path / "crlf.EW2"
    lf.write_text(knet_file(counts, direction="E-W"))
    crlf.write_bytes(knet_file(counts, direction="E-W").replace("\n", "\r\n").encode("ascii"))
    a, b = read_record(lf), read_record(crlf)
    assert a.header["component"] == "EW1" and b.header["component"] == "EW2"
    assert b.metadata["line_endings"] == "CRLF"
    np.testing.assert_array_equal(a.acc_mps2, b.acc_mps2)
    (tmp_path / "x.txt").write_text(knet_file(counts, direction="3"))
    assert read_record(tmp_path / "x.txt").header["component"] == "UD1"


def test_knet_max_acc_disagreeing_is_refused(tmp_path, capsys):
    """A Max. Acc. that the scaled, mean-removed data do not reach means a damaged file."""
    path = tmp_path / "bad.NS"
    path.write_text(knet_file(knet_counts(), max_acc=2699.995))
    message = show_error(capsys, path)
    assert str(path) in message and "line 15" in message and "Max. Acc." in message


def test_knet_truncated_and_short_line_are_refused(tmp_path):
    """A data line with fewer than 8 counts before the last line, and a file much shorter than its
    Duration Time, are each refused with the line named (nothing half-read)."""
    lines = knet_file(knet_counts()).splitlines()
    short = tmp_path / "short.NS"
    short.write_text("\n".join(lines[:30] + [lines[30].rsplit(None, 3)[0]] + lines[31:]) + "\n")
    with pytest.raises(UserInputError, match=r"line 31: 5 values where a K-NET data line holds 8"):
        read_record(short)
    cut = tmp_path / "cut.NS"
    cut.write_text("\n".join(lines[:17 + 60]) + "\n")  # 480 of 1000 samples
    with pytest.raises(UserInputError, match=r"line 12: Duration Time"):
        read_record(cut)


# -- COSMOS V2 -------------------------------------------------------------------------------------

def _cosmos_file(tmp_path, acc_cm, dt=0.01, name="CE24087.V2", **kw) -> tuple[Path, list[str]]:
    lines = cosmos_record(acc_cm, dt, "acceleration", "cm/sec2", **kw)
    vel = np.cumsum(acc_cm) * dt
    lines += cosmos_record(vel, dt, "velocity", "cm/sec", **kw)
    path = tmp_path / name
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("ascii"))
    return path, lines


def test_cosmos_v2_fixed_width_fields(tmp_path, capsys):
    """COSMOS v1.20: dt from real-header value 62, units from the data line, 8F10.5 fields that
    touch when a value fills its field (−312.04917 is 10 characters)."""
    acc = signal(1200, 0.01, 300.0)
    path, lines = _cosmos_file(tmp_path, acc)
    start = next(i for i, line in enumerate(lines) if "acceleration pts" in line) + 1
    written = as_written(lines[start:start + 150], 0, width=10)
    assert any(len(line.split()) < 8 for line in lines[start:start + 150])  # some fields do touch
    rec = read_record(path)
    np.testing.assert_allclose(rec.acc_mps2, written * 0.01, rtol=1e-12)
    out = show_json(capsys, path)
    pga, t_pga = peak(written * 0.01, 0.01)
    assert out["format"] == "cosmos" and out["npts"] == 1200 and out["dt_s"] == pytest.approx(0.01)
    assert out["pga_g"] == pytest.approx(pga, rel=5e-3) and abs(out["t_pga_s"] - t_pga) <= 0.01
    header = out["header"]
    assert header["units"] == "cm/sec2" and header["layout"].startswith("COSMOS V2")
    assert header["component"] == "360 deg" and "Arleta" in header["station"]
    assert header["event"].startswith("Northridge Earthquake")
    assert out["metadata"]["line_endings"] == "CRLF"


def test_cosmos_several_channels_need_channel(tmp_path, capsys):
    """A COSMOS file holding two acceleration records asks for --channel; --channel 2 reads the second."""
    first, second = signal(800, 0.01, 100.0, seed=1), signal(800, 0.01, 200.0, seed=2)
    lines = cosmos_record(first, 0.01, "acceleration", "cm/sec2", channel=1, azimuth="360")
    lines += cosmos_record(second, 0.01, "acceleration", "cm/sec2", channel=2, azimuth="90")
    path = tmp_path / "two.v2"
    path.write_text("\n".join(lines) + "\n")
    message = show_error(capsys, path)
    assert "2 acceleration records" in message and "--channel" in message
    out = show_json(capsys, path, "--channel", "2")
    assert out["header"]["component"] == "90 deg"
    assert out["pga_g"] == pytest.approx(np.max(np.abs(np.round(second, 5))) * 0.01 / G, rel=1e-6)


@pytest.mark.parametrize("damage, words", [
    ("truncate", "only 792 come before this line"),
    ("dt_unknown", "real-header value 62 (time step) is -999"),
    ("dt_wrong", "approx 8 secs"),
])
def test_cosmos_damaged_files_are_refused(tmp_path, damage, words):
    """NPTS that the data do not fill, an unknown dt (−999, the file's null value) and a dt that
    contradicts the stated duration are each one error line naming the file and the line."""
    acc = signal(800, 0.01, 100.0)
    kw = {"dt_unknown": {"dt_real": -999.0}, "dt_wrong": {"dt_real": 0.05}}.get(damage, {})
    lines = cosmos_record(acc, 0.01, "acceleration", "cm/sec2", **kw)
    if damage == "truncate":
        lines = lines[:-2] + lines[-1:]  # one data line (8 values) missing before End-of-data
    path = tmp_path / "bad.v2"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(UserInputError) as info:
        read_record(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message and " line " in message and words in message


# -- CSMIP .V2 -------------------------------------------------------------------------------------

def test_csmip_v2_accel_block(tmp_path, capsys):
    """CSMIP Volume 2: npts, dt and units from '... POINTS OF ACCEL DATA EQUALLY SPACED AT .010 SEC,
    IN UNITS OF CM/SEC/SEC'; the velocity and displacement series are not acceleration."""
    acc = signal(1000, 0.01, 350.0)
    lines = csmip_channel(acc, 0.01, 1, "360 DEG")
    path = tmp_path / "CHAN001.V2"
    path.write_text("\n".join(lines) + "\n", encoding="latin-1")
    start = next(i for i, line in enumerate(lines) if "POINTS OF ACCEL" in line) + 1
    written = as_written(lines[start:start + 125], 0, width=10)
    out = show_json(capsys, path)
    pga, t_pga = peak(written * 0.01, 0.01)
    assert out["format"] == "csmip" and out["npts"] == 1000 and out["dt_s"] == pytest.approx(0.01)
    assert out["pga_g"] == pytest.approx(pga, rel=5e-3) and abs(out["t_pga_s"] - t_pga) <= 0.01
    header = out["header"]
    assert header["units"] == "CM/SEC/SEC" and header["station"] == "24087" and header["component"] == "360 DEG"
    assert "NORTHRIDGE" in header["event"]


def test_csmip_two_channels_and_wrong_peak(tmp_path):
    """Two channels in one file: --channel picks one; a PEAK ACCELERATION line the data do not
    reach is refused with its line."""
    a1, a2 = signal(400, 0.01, 100.0, seed=4), signal(400, 0.01, 250.0, seed=5)
    path = tmp_path / "both.v2"
    path.write_text("\n".join(csmip_channel(a1, 0.01, 1, "360 DEG") + csmip_channel(a2, 0.01, 2, "UP")) + "\n")
    with pytest.raises(UserInputError, match="holds 2 channels"):
        read_record(path)
    second = read_record(path, channel=2)
    assert second.header["component"] == "UP"
    assert second.pga_mps2 == pytest.approx(np.max(np.abs(np.round(a2, 3))) * 0.01, rel=1e-9)
    lines = csmip_channel(a1, 0.01, 1, "360 DEG")
    i_peak = next(i for i, line in enumerate(lines) if line.startswith("PEAK ACCELERATION"))
    lines[i_peak] = "PEAK ACCELERATION =   999.99 CM/SEC/SEC AT   1.000 SEC"
    bad = tmp_path / "bad.v2"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(UserInputError, match=rf"line {i_peak + 1}: the header's peak"):
        read_record(bad)


# -- PEER AT2 variants -----------------------------------------------------------------------------

@pytest.mark.parametrize("layout", ["NGA-West2", "NGA-West1", "Pacific Engineering"])
def test_peer_layouts(tmp_path, capsys, layout):
    """The three PEER header layouts read to the same values; layout, station, component named."""
    acc_g = signal(1003, 0.005, 0.4)
    lines = at2_lines(acc_g, 0.005, layout)
    path = tmp_path / "NORTHR_ARL360.AT2"
    path.write_text("\n".join(lines) + "\n")
    written = as_written(lines, 4)
    out = show_json(capsys, path)
    pga, t_pga = peak(written * G, 0.005)
    assert out["format"] == "at2" and out["header"]["layout"] == layout
    assert out["npts"] == 1003 and out["dt_s"] == pytest.approx(0.005)
    assert out["pga_g"] == pytest.approx(pga, rel=5e-3) and abs(out["t_pga_s"] - t_pga) <= 0.005
    assert out["header"]["component"] == "360" and out["header"]["units"] == "G"
    assert "ARLETA" in out["header"]["station"].upper()


def test_pacific_engineering_cr_cr_lf_reads_as_its_lf_version(tmp_path):
    """The Pacific Engineering Arleta 360 file has CR CR LF line ends: read, it equals its LF copy
    (the extra CR used to shift the header by a blank line)."""
    lines = at2_lines(signal(600, 0.01, 0.3), 0.01, "Pacific Engineering")
    lf, crcrlf = tmp_path / "lf.at2", tmp_path / "ARL360.at2"
    lf.write_bytes(("\n".join(lines) + "\n").encode())
    crcrlf.write_bytes(("\r\r\n".join(lines) + "\r\r\n").encode())
    a, b = read_record(lf), read_record(crcrlf)
    np.testing.assert_array_equal(a.acc_mps2, b.acc_mps2)
    assert b.metadata["line_endings"] == "CR CR LF" and b.header["layout"] == "Pacific Engineering"
    assert b.header["event"] == "NORTHRIDGE 01/17/94 1231" and b.header["station"] == "ARLETA"


def test_peer_velocity_file_is_refused(tmp_path):
    """A .VT2 (velocity) file is not an acceleration record."""
    lines = at2_lines(signal(50, 0.01, 3.0), 0.01, "NGA-West2")
    lines[2] = "VELOCITY TIME SERIES IN UNITS OF CM/S"
    path = tmp_path / "x.VT2"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(UserInputError, match=r"line 3: this is a velocity file"):
        read_record(path)


def test_detection_is_by_content_not_extension(tmp_path):
    """A K-NET file named .txt and an AT2 file named .dat are recognised by what they hold."""
    (tmp_path / "knet.txt").write_text(knet_file(knet_counts()))
    (tmp_path / "peer.dat").write_text("\n".join(at2_lines(signal(20, 0.01, 0.1), 0.01, "NGA-West2")) + "\n")
    assert sniff_format(tmp_path / "knet.txt") == "knet" and sniff_format(tmp_path / "peer.dat") == "at2"


# -- plain files: encodings, comments, units and dt from the header -------------------------------

def test_gbk_dollar_comment_one_column(tmp_path, capsys):
    """A one-column record with '$' comment lines in GBK (the Tianjin 1976 layout) reads its
    numbers; units and dt come from the Chinese header (单位 gal, 时间间隔 0.01 s)."""
    acc = np.round(signal(900, 0.01, 104.0), 3)
    header = ["$ 1976年11月15日 宁河地震 天津医院 南北向", "$ 时间间隔：0.01 s  单位：gal  点数：900"]
    path = tmp_path / "tianjin_ns.txt"
    path.write_bytes(("\r\n".join(header + [f"{v:10.3f}" for v in acc]) + "\r\n").encode("gbk"))
    out = show_json(capsys, path)
    pga, t_pga = peak(acc * 0.01, 0.01)
    assert out["format"] == "one-column" and out["npts"] == 900 and out["dt_s"] == pytest.approx(0.01)
    assert out["pga_g"] == pytest.approx(pga, rel=5e-3) and abs(out["t_pga_s"] - t_pga) <= 0.01
    assert out["header"]["units"] == "gal" and out["header"]["npts"] == 900
    assert out["metadata"]["encoding"].startswith("gbk") and "天津医院" in out["metadata"]["title"]


def test_gbk_one_column_without_dt_says_what_to_pass(tmp_path, capsys):
    """One column and no dt anywhere: the error says to pass --dt (ambiguous file)."""
    path = tmp_path / "tianjin.txt"
    path.write_bytes("$ 天津波 南北向 单位 gal\n1.0\n-2.5\n3.0\n".encode("gbk"))
    message = show_error(capsys, path)
    assert str(path) in message and "--dt" in message
    out = show_json(capsys, path, "--dt", "0.02")
    assert out["npts"] == 3 and out["pga_g"] == pytest.approx(0.03 / G)


def test_shift_jis_header_and_sampling_frequency(tmp_path):
    """A Shift-JIS header (Japanese) with 'サンプリング周波数 100Hz' and '単位: gal'."""
    path = tmp_path / "jp.dat"
    text = "観測点 仙台 NS成分\nサンプリング周波数 100Hz 単位: gal\n1.5\n-3.0\n2.0\n0.5\n"
    path.write_bytes(text.encode("shift_jis"))
    rec = read_record(path)
    assert rec.dt_s == pytest.approx(0.01) and rec.units == "cm/s2" and rec.pga_mps2 == pytest.approx(0.03)
    assert rec.metadata["encoding"].startswith("shift_jis")


def test_time_accel_g_header_gives_units(tmp_path, capsys):
    """A two-column file headed 'Time[s] Accel[g]' needs no --units."""
    acc = np.round(signal(500, 0.02, 0.25), 6)
    path = tmp_path / "two.csv"
    path.write_text("Time[s] Accel[g]\n" + "".join(f"{i * 0.02:.2f} {v:.6f}\n" for i, v in enumerate(acc)))
    out = show_json(capsys, path)
    pga, t_pga = peak(acc * G, 0.02)
    assert out["format"] == "two-column" and out["header"]["units"] == "g"
    assert out["pga_g"] == pytest.approx(pga, rel=1e-9) and abs(out["t_pga_s"] - t_pga) <= 0.02


@pytest.mark.parametrize("header, dt, units", [
    ("DT= .0050 SEC   UNITS OF CM/SEC/SEC", 0.005, "cm/s2"),
    ("% dt = 10 ms, acceleration (m/s^2)", 0.01, "m/s2"),
    ("! Sampling Freq(Hz) 200Hz  Acc (cm/s/s)", 0.005, "cm/s2"),
    ("# 200 SAMPLES/SEC  ACCEL [m/s2]", 0.005, "m/s2"),
    ("dt: 0.02\nunits: g", 0.02, "g"),
    ("NS component, acceleration in gal, time step 0.01 s", 0.01, "cm/s2"),
])
def test_units_and_dt_from_header_spellings(tmp_path, header, dt, units):
    """Units and dt as headers spell them: DT=, dt = 10 ms, Sampling Freq(Hz), SAMPLES/SEC,
    UNITS OF CM/SEC/SEC, (m/s^2), (cm/s/s), [m/s2], units: g."""
    path = tmp_path / "rec.txt"
    path.write_text(header + "\n0.5 -1.0 0.25\n2.0 -0.5 1.5\n0.75\n", encoding="latin-1")
    rec = read_record(path)
    assert rec.dt_s == pytest.approx(dt) and rec.units == units and rec.npts == 7


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "utf-16", "latin-1", "gbk", "cp932"])
@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r\r\n", "\r"])
def test_any_encoding_any_line_ending_reads_the_same(tmp_path, encoding, newline):
    """The same two-column file in six encodings and four line endings reads to the same record."""
    title = {"gbk": "# 记录 南北向", "cp932": "# 記録 なんぼく"}.get(encoding, "# Registro señal ±")
    lines = [title, "# units: g", *(f"{i * 0.01:.2f}\t{v:.5f}" for i, v in enumerate([0.01, -0.2, 0.15, 0.05]))]
    path = tmp_path / "r.txt"
    path.write_bytes((newline.join(lines) + newline).encode(encoding))
    rec = read_record(path)
    assert rec.npts == 4 and rec.dt_s == pytest.approx(0.01) and rec.pga_g == pytest.approx(0.2)
    assert rec.metadata["title"] == title.lstrip("# ")


@pytest.mark.parametrize("text, words", [
    ("# units: g\n# dt: 0.01\n# NPTS= 5\n0.1\n0.2\n0.3\n0.4\n", "says 5 samples"),
    ("Time[s] Accel[g]\n# dt = 0.01\n0.00 0.1\n0.02 0.2\n0.04 0.1\n", "time column steps 0.02"),
    ("# units: g\n# units: gal\n0.0 0.1\n0.01 0.2\n", "states units"),
    ("# units: g\n# dt: 0.01\n0.1 0.2 0.3\n0.4\n0.5 0.6\n", "1 values where line 3 holds 3"),
    ("time acc_x acc_y\n0.0 0.1 0.2\n0.01 0.1 0.2\n0.02 0.3 0.1\n", "3 columns, the first one a time axis"),
])
def test_plain_inconsistencies_are_one_line_errors(tmp_path, text, words):
    """NPTS that disagrees with the data, a dt the time column contradicts, two units, a short
    line inside the data, several acceleration columns: each refused in one line with file and line."""
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(UserInputError) as info:
        read_record(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path} line ") and words in message


def test_npts_dt_first_line(tmp_path):
    """Older one-column files start with 'NPTS DT'; the line counts the values after it."""
    path = tmp_path / "old.txt"
    path.write_text("# units: gal\n5 0.02\n1.0 2.0 -3.0\n0.5 0.25\n")
    rec = read_record(path)
    assert rec.npts == 5 and rec.dt_s == pytest.approx(0.02) and rec.header["npts"] == 5


def test_explicit_units_contradicting_a_header_are_refused(tmp_path):
    """--units that contradict what the file states are an error, for every self-describing format."""
    (tmp_path / "k.NS").write_text(knet_file(knet_counts()))
    with pytest.raises(UserInputError, match=r"K-NET header says units of cm/s2 \('gal'\), not g"):
        read_record(tmp_path / "k.NS", units="g")
    assert read_record(tmp_path / "k.NS", units="cm/s2").npts == 1000


def test_fortran_numbers_and_date_header(tmp_path):
    """Values that fill their Fortran field touch (-1234.567-234.567) and D exponents (1.0D-03)
    read as numbers; a header line that is only a date (1976-07-28) stays a header line."""
    from fragility.records.numeric import parse_numbers

    assert parse_numbers("-1234.567-234.567   1.0D-03", "x") == [-1234.567, -234.567, 1.0e-3]
    path = tmp_path / "dated.txt"
    path.write_text("1976-07-28\n# units: gal\n# dt: 0.01\n1.0\n-2.0\n")
    rec = read_record(path)
    assert rec.npts == 2 and rec.header["header_lines"] == 3
