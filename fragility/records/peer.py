"""PEER ``.AT2`` acceleration files: the NGA-West2, NGA-West1 and Pacific Engineering headers.

Layout (PEER Strong Motion Database, Pacific Engineering and Analysis 1999-2000; PEER NGA-West1
database, Chiou et al. 2008, Earthquake Spectra 24(1); PEER NGA-West2 database, Ancheta et al.
2014, Earthquake Spectra 30(3), and its user manual PEER Report 2013/03):

1. title: ``PEER NGA STRONG MOTION DATABASE RECORD`` (NGA) or
   ``PEER STRONG MOTION DATABASE RECORD. PROCESSING BY PACIFIC ENGINEERING.``
2. event, date, station, component: ``Northridge-01, 1/17/1994, Arleta - Nordhoff Fire Sta, 360``
   (NGA-West2) or ``NORTHRIDGE 01/17/94 1231, ARLETA, 360`` (older: date and time in the event)
3. quantity and units: ``ACCELERATION TIME SERIES IN UNITS OF G`` (NGA-West2) or
   ``ACCELERATION TIME HISTORY IN UNITS OF G`` (older)
4. ``NPTS=   4000, DT=   .0050 SEC`` (NGA-West2) or ``4000    0.0050    NPTS, DT`` (older)
5. the NPTS values, free format (5 per line in PEER files, the last line may be short)

The four header lines are the first four non-blank lines, so a file whose CR CR LF line ends
show as blank lines in some tools still reads (the line numbers in messages are the editor's).
``.VT2`` / ``.DT2`` files (velocity, displacement) are refused: give the ``.AT2`` file.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from fragility.errors import UserInputError
from fragility.files import atomic_write_text
from fragility.records.numeric import FLOAT, parse_float, parse_numbers
from fragility.records.record import Record
from fragility.records.textfile import TextLines, read_text_lines
from fragility.units import TO_MPS2, canonical_units

_NPTS_NEW = re.compile(r"NPTS\s*=\s*(\d+)", re.IGNORECASE)
_DT_NEW = re.compile(r"\bDT\s*=\s*(" + FLOAT + r")", re.IGNORECASE)
_NPTS_DT_OLD = re.compile(r"^\s*(\d+)\s+(" + FLOAT + r")\s+NPTS\s*,?\s*DT\b", re.IGNORECASE)
_UNITS = re.compile(r"UNITS\s+OF\s+([A-Za-z/^²0-9*]+)", re.IGNORECASE)
_DATE = re.compile(r"\b\d{1,2}/\d{1,2}/\d{2,4}\b")
_OTHER_QUANTITY = re.compile(r"^\s*(VELOCITY|DISPLACEMENT)\b", re.IGNORECASE)

AT2_TITLE = "PEER NGA STRONG MOTION DATABASE RECORD"


def looks_like_at2(lines: list[str] | tuple[str, ...]) -> bool:
    """True when the first four non-blank lines are a PEER header (title or NPTS line and units)."""
    head = [line for line in lines[:12] if line.strip()][:4]
    if len(head) < 2:
        return False
    if "PEER" in head[0].upper() and "STRONG MOTION" in head[0].upper():
        return True
    return (len(head) == 4 and bool(_UNITS.search(head[2]))
            and bool(_NPTS_DT_OLD.match(head[3]) or _NPTS_NEW.search(head[3])))


def _layout(title: str, npts_line: str) -> str:
    if "PACIFIC ENGINEERING" in title.upper():
        return "Pacific Engineering"
    if _NPTS_DT_OLD.match(npts_line):
        return "NGA-West1" if "NGA" in title.upper() else "PEER (old NPTS, DT line)"
    return "NGA-West2" if "NGA" in title.upper() else "PEER (NPTS=, DT= line)"


def _info_fields(info: str) -> dict:
    """Line 2: event[, date], station, component (older files fold the date into the event)."""
    meta = {}
    parts = [p.strip() for p in info.split(",") if p.strip()]
    if len(parts) >= 4:
        meta.update(event=", ".join(parts[:-3]), date=parts[-3], station=parts[-2], component=parts[-1])
    elif len(parts) == 3:
        meta.update(event=parts[0], station=parts[1], component=parts[2])
        date = _DATE.search(parts[0])
        if date:
            meta["date"] = date.group(0)
    elif parts:
        meta["event"] = parts[0]
    return meta


def _npts_dt(line: str, where: str) -> tuple[int, float]:
    old = _NPTS_DT_OLD.match(line)
    if old:
        npts, dt_token = int(old.group(1)), old.group(2)
    else:
        npts_m, dt_m = _NPTS_NEW.search(line), _DT_NEW.search(line)
        if not npts_m:
            raise UserInputError(f"{where}: no NPTS in AT2 header line {line.strip()!r} "
                                 "(expected 'NPTS= n, DT= d SEC' or 'n d NPTS, DT')")
        if not dt_m:
            raise UserInputError(f"{where}: AT2 header has no DT: {line.strip()!r}")
        npts, dt_token = int(npts_m.group(1)), dt_m.group(1)
    dt_s = parse_float(dt_token, where)
    if dt_s <= 0.0:
        raise UserInputError(f"{where}: DT must be positive, got {dt_s}")
    if npts < 2:
        raise UserInputError(f"{where}: NPTS must be at least 2, got {npts}")
    return npts, dt_s


def _header_lines(lines, path) -> list[tuple[int, str]]:
    """(line number, text) of the first four non-blank lines."""
    head = [(i, line) for i, line in enumerate(lines, start=1) if line.strip()][:4]
    if len(head) < 4:
        raise UserInputError(f"{path} line {len(lines) + 1}: truncated AT2 header "
                             f"(needs 4 header lines, file has {len(head)})")
    return head


def parse_at2_header(lines, path: Path | str) -> dict:
    """Parse the four AT2 header lines into npts, dt_s, units, metadata and the header facts."""
    (_, title), (_, info), (i_units, units_line), (i_npts, npts_line) = _header_lines(lines, path)
    metadata = {"title": title.strip(), "header": info.strip(), **_info_fields(info.strip())}
    other = _OTHER_QUANTITY.match(units_line)
    if other:
        raise UserInputError(f"{path} line {i_units}: this is a {other.group(1).lower()} file "
                             f"({units_line.strip()!r}); give the acceleration file (.AT2)")
    match = _UNITS.search(units_line)
    if not match:
        raise UserInputError(f"{path} line {i_units}: no 'UNITS OF ...' in the AT2 header line {units_line.strip()!r}")
    units = canonical_units(match.group(1), f"{path} line {i_units}")
    upper = units_line.upper()
    metadata["quantity"] = units_line[:upper.index(" IN ")].strip() if " IN " in upper else units_line.strip()
    npts, dt_s = _npts_dt(npts_line, f"{path} line {i_npts}")
    facts = {"layout": _layout(title, npts_line), "units": match.group(1), "npts": npts, "dt_s": dt_s,
             **{k: metadata[k] for k in ("event", "date", "station", "component") if k in metadata}}
    return {"npts": npts, "dt_s": dt_s, "units": units, "metadata": metadata, "header": facts,
            "data_start": i_npts + 1}


def parse_at2(text: TextLines, name: str | None = None) -> Record:
    """A PEER AT2 file's lines (see the module docstring) as a Record in SI."""
    path = text.path
    header = parse_at2_header(text.lines, path)
    npts = header["npts"]
    values: list[float] = []
    for i_line in range(header["data_start"], len(text.lines) + 1):
        values.extend(parse_numbers(text.lines[i_line - 1], text.at(i_line)))
    if len(values) < npts:
        raise UserInputError(f"{path} line {len(text.lines) + 1}: truncated AT2 file: NPTS = {npts} "
                             f"but only {len(values)} values")
    if len(values) > npts:
        raise UserInputError(f"{path}: AT2 file has {len(values)} values but its header says NPTS = {npts}")
    factor = TO_MPS2[header["units"]]
    return Record(name=name or path.stem, dt_s=header["dt_s"], acc_mps2=np.asarray(values) * factor,
                  units=header["units"], source=str(path),
                  metadata={**header["metadata"], **text.file_metadata()}, file_format="at2",
                  header=header["header"])


def read_at2(path, name: str | None = None) -> Record:
    """Read a PEER ``.AT2`` acceleration file (any of the three header styles) into SI."""
    return parse_at2(read_text_lines(path), name=name)


def write_at2(record: Record, path, header: str = "new", units: str | None = None) -> Path:
    """Write ``record`` as a PEER AT2 file (values in ``units``, default the record's own units).

    ``header="new"`` writes ``NPTS=  n, DT=  d SEC,``; ``"old"`` writes ``n  d  NPTS, DT``.
    Values are written with 17 significant digits, so they read back to the same doubles in
    the written units. The file is written to a temporary name and renamed (never half-written).
    """
    if header not in ("new", "old"):
        raise ValueError(f"header must be 'new' or 'old', got {header!r}")
    units = canonical_units(units or record.units)
    meta = record.metadata
    fields = (meta.get("event", record.name), meta.get("date", ""), meta.get("station", ""),
              meta.get("component", ""))
    info = ", ".join(str(x).replace(",", ";") for x in fields if x)  # commas separate the fields
    units_word = {"g": "G", "m/s2": "M/S/S", "cm/s2": "CM/S/S"}[units]
    dt_text = repr(float(record.dt_s))
    npts_line = (f"NPTS= {record.npts:8d}, DT= {dt_text} SEC," if header == "new"
                 else f"{record.npts:8d}  {dt_text}  NPTS, DT")
    values = record.acc_mps2 / TO_MPS2[units]
    rows = [" ".join(f"{v: .16E}" for v in values[i:i + 5]) for i in range(0, values.size, 5)]
    text = "\n".join([AT2_TITLE, info or record.name,
                      f"ACCELERATION TIME SERIES IN UNITS OF {units_word}", npts_line, *rows]) + "\n"
    return atomic_write_text(Path(path), text)

