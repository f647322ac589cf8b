"""K-NET and KiK-net ASCII acceleration files (NIED, Japan).

Layout (NIED, "K-NET, KiK-net ASCII format" description that comes with the K-NET/KiK-net
strong-motion data downloads; one file per component, ``.NS`` ``.EW`` ``.UD`` for K-NET and
``.NS1`` ... ``.UD2`` for KiK-net borehole/surface): 17 header lines, a label in columns 1-18
and its value after it, then the data::

     1 Origin Time       2011/03/11 14:46:00
     2 Lat.              38.103
     3 Long.             142.860
     4 Depth. (km)       24
     5 Mag.              9.0
     6 Station Code      MYG004
     7 Station Lat.      38.7294
     8 Station Long.     141.0218
     9 Station Height(m) 230
    10 Record Time       2011/03/11 14:46:45
    11 Sampling Freq(Hz) 100Hz
    12 Duration Time(s)  300
    13 Dir.              N-S
    14 Scale Factor      3920(gal)/6182761
    15 Max. Acc. (gal)   2699.995
    16 Last Correction   2011/03/11 14:46:30
    17 Memo.
    18 -  integer counts, 8 per line (the last line may be short)

Acceleration in gal (cm/s²) is count × Scale Factor (``3920(gal)/6182761`` means 3920/6182761
gal per count). The counts carry the recorder's offset; NIED's ``Max. Acc.`` is the largest |a|
after the mean of the whole record has been subtracted, and the reader returns exactly that
mean-removed record. Its peak must agree with ``Max. Acc.`` (1 %): a file that disagrees is
damaged, or its scale factor was misread, and is refused.
"""

from __future__ import annotations

import re

import numpy as np

from fragility.errors import UserInputError
from fragility.records.numeric import FLOAT, parse_float, parse_numbers
from fragility.records.record import Record
from fragility.records.textfile import TextLines, read_text_lines
from fragility.units import TO_MPS2

#: the 17 header labels, in order (spaces inside a label are optional when matching)
LABELS = ("Origin Time", "Lat.", "Long.", "Depth. (km)", "Mag.", "Station Code", "Station Lat.",
          "Station Long.", "Station Height(m)", "Record Time", "Sampling Freq(Hz)", "Duration Time(s)",
          "Dir.", "Scale Factor", "Max. Acc. (gal)", "Last Correction", "Memo.")
VALUES_PER_LINE = 8
MAX_ACC_REL_TOL = 0.01

_SCALE = re.compile(rf"^({FLOAT})\s*\(\s*gal\s*\)\s*/\s*({FLOAT})$", re.IGNORECASE)
_FREQ = re.compile(rf"^({FLOAT})\s*(?:Hz)?$", re.IGNORECASE)
#: Dir. values -> component (KiK-net: 1-3 borehole, 4-6 surface)
_COMPONENTS = {"N-S": "NS", "E-W": "EW", "U-D": "UD", "1": "NS1", "2": "EW1", "3": "UD1",
               "4": "NS2", "5": "EW2", "6": "UD2"}


def _label_pattern(label: str) -> re.Pattern:
    body = r"\s*".join(re.escape(c) for c in label.replace(" ", ""))
    return re.compile(rf"^\s*{body}\s*(.*)$", re.IGNORECASE)


_PATTERNS = tuple(_label_pattern(label) for label in LABELS)


def looks_like_knet(lines) -> bool:
    """True when the file starts with the K-NET header (``Origin Time`` ... ``Scale Factor``)."""
    return (len(lines) >= 17 and bool(_PATTERNS[0].match(lines[0]))
            and bool(_PATTERNS[13].match(lines[13])))


def parse_knet_header(text: TextLines) -> dict:
    """The 17 header values by label (strings), each checked to be where NIED puts it."""
    if len(text.lines) < len(LABELS):
        raise UserInputError(f"{text.where(len(text.lines) + 1)}: truncated K-NET header "
                             f"(needs {len(LABELS)} lines, file has {len(text.lines)})")
    values = {}
    for i, (label, pattern) in enumerate(zip(LABELS, _PATTERNS)):
        match = pattern.match(text.lines[i])
        if not match:
            raise UserInputError(f"{text.where(i + 1)}: expected the K-NET header field {label!r}, "
                                 f"found {text.lines[i].strip()[:40]!r}")
        values[label] = match.group(1).strip()
    return values


def _number(values: dict, label: str, pattern: re.Pattern, text: TextLines) -> re.Match:
    match = pattern.match(values[label])
    if not match:
        raise UserInputError(f"{text.where(LABELS.index(label) + 1)}: cannot read {label} {values[label]!r}")
    return match


def _scale_and_rate(values: dict, text: TextLines) -> tuple[float, float]:
    """(gal per count, sampling rate Hz) from lines 14 and 11."""
    scale = _number(values, "Scale Factor", _SCALE, text)
    where = text.where(LABELS.index("Scale Factor") + 1)
    numerator, denominator = parse_float(scale.group(1), where), parse_float(scale.group(2), where)
    if denominator == 0 or numerator == 0:
        raise UserInputError(f"{where}: Scale Factor {values['Scale Factor']!r} is zero or divides by zero")
    rate_where = text.where(LABELS.index("Sampling Freq(Hz)") + 1)
    rate = parse_float(_number(values, "Sampling Freq(Hz)", _FREQ, text).group(1), rate_where)
    if rate <= 0:
        raise UserInputError(f"{rate_where}: Sampling Freq must be positive, got {rate:g} Hz")
    return numerator / denominator, rate


def _counts(text: TextLines) -> np.ndarray:
    """The data counts from line 18 on; only the last line may hold fewer than 8."""
    rows = [(i, parse_numbers(line, text.at(i))) for i, line in enumerate(text.lines[17:], start=18)
            if line.strip()]
    if not rows:
        raise UserInputError(f"{text.where(18)}: K-NET file has a header but no data")
    for i_row, (i_line, row) in enumerate(rows[:-1]):
        if len(row) != VALUES_PER_LINE:
            raise UserInputError(f"{text.where(i_line)}: {len(row)} values where a K-NET data line holds "
                                 f"{VALUES_PER_LINE} (only the last line may be shorter): damaged file")
    if len(rows[-1][1]) > VALUES_PER_LINE:
        raise UserInputError(f"{text.where(rows[-1][0])}: {len(rows[-1][1])} values on a K-NET data line "
                             f"(at most {VALUES_PER_LINE})")
    return np.array([v for _, row in rows for v in row])


def _check_duration(values: dict, n: int, rate: float, text: TextLines) -> None:
    where = text.where(LABELS.index("Duration Time(s)") + 1)
    try:
        duration = float(values["Duration Time(s)"])
    except ValueError:
        raise UserInputError(f"{where}: cannot read Duration Time(s) {values['Duration Time(s)']!r}") from None
    expected = duration * rate
    if abs(n - expected) > max(rate, 0.01 * expected):
        raise UserInputError(f"{where}: Duration Time(s) {duration:g} s at {rate:g} Hz means about "
                             f"{expected:.0f} samples but the file holds {n}: truncated or damaged file")


def _check_max_acc(values: dict, acc_gal: np.ndarray, text: TextLines) -> float:
    where = text.where(LABELS.index("Max. Acc. (gal)") + 1)
    stated = parse_float(values["Max. Acc. (gal)"], where) if values["Max. Acc. (gal)"] else None
    peak = float(np.max(np.abs(acc_gal)))
    if stated is not None and abs(peak - stated) > MAX_ACC_REL_TOL * abs(stated) + 1e-3:
        raise UserInputError(f"{where}: Max. Acc. says {stated:g} gal but the data times the Scale Factor, "
                             f"mean removed (NIED), peak at {peak:.6g} gal: damaged file or misread scale")
    return peak if stated is None else stated


def _component(direction: str, suffix: str) -> str:
    """NS/EW/UD from Dir.; a KiK-net file's extension (.NS1 borehole, .NS2 surface) adds the sensor."""
    component = _COMPONENTS.get(direction.upper(), direction)
    suffix = suffix.lstrip(".").upper()
    if len(suffix) == 3 and suffix[2] in "12" and suffix[:2] == component:
        return suffix
    return component


def _metadata(values: dict, suffix: str) -> dict:
    origin = values["Origin Time"]
    component = _component(values["Dir."], suffix)
    event = (f"{origin} M{values['Mag.']}, hypocentre {values['Lat.']}N {values['Long.']}E "
             f"depth {values['Depth. (km)']} km")
    return {"event": event, "date": origin.split()[0] if origin else "", "station": values["Station Code"],
            "component": component, "origin_time": origin, "magnitude": values["Mag."],
            "hypocentre_lat": values["Lat."], "hypocentre_lon": values["Long."],
            "depth_km": values["Depth. (km)"], "station_lat": values["Station Lat."],
            "station_lon": values["Station Long."], "station_height_m": values["Station Height(m)"],
            "record_time": values["Record Time"], "scale_factor": values["Scale Factor"],
            "last_correction": values["Last Correction"], "memo": values["Memo."]}


def parse_knet(text: TextLines, name: str | None = None) -> Record:
    """A K-NET / KiK-net ASCII file's lines as a Record in SI (gal read, mean removed)."""
    values = parse_knet_header(text)
    gal_per_count, rate = _scale_and_rate(values, text)
    counts = _counts(text)
    _check_duration(values, counts.size, rate, text)
    acc_gal = counts * gal_per_count
    mean_gal = float(acc_gal.mean())
    acc_gal = acc_gal - mean_gal
    max_acc = _check_max_acc(values, acc_gal, text)
    meta = _metadata(values, text.path.suffix)
    header = {"layout": "K-NET/KiK-net ASCII", "units": "gal", "dt_s": 1.0 / rate, "sampling_hz": rate,
              "station": meta["station"], "component": meta["component"], "event": meta["event"],
              "origin_time": meta["origin_time"], "magnitude": meta["magnitude"],
              "scale_factor": values["Scale Factor"], "max_acc_gal": max_acc, "mean_removed_gal": mean_gal}
    return Record(name=name or text.path.stem, dt_s=1.0 / rate, acc_mps2=acc_gal * TO_MPS2["cm/s2"],
                  units="cm/s2", source=str(text.path), metadata={**meta, **text.file_metadata()},
                  file_format="knet", header=header)


def read_knet(path, name: str | None = None) -> Record:
    """Read a K-NET or KiK-net ASCII file (see the module docstring) into SI."""
    return parse_knet(read_text_lines(path), name=name)
