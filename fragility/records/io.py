"""Reading and writing ground-motion files: PEER NGA ``.AT2``, two-column and one-column text.

Every reader returns a :class:`~fragility.records.record.Record` in m/s². Every malformed input
raises :class:`~fragility.errors.UserInputError` with one line that names the file and, where it
applies, the 1-based line number (``elc.AT2 line 4: ...``).

PEER AT2 layout (PEER NGA database; physics_facts §11):

1. title, e.g. ``PEER NGA STRONG MOTION DATABASE RECORD``
2. event, date, station, component, e.g. ``Imperial Valley-02, 5/19/1940, El Centro Array #9, 180``
3. quantity and units, e.g. ``ACCELERATION TIME SERIES IN UNITS OF G``
4. ``NPTS=   5372, DT=   .0100 SEC,`` (NGA-West2) or ``4164    0.0100    NPTS, DT`` (older files)
5. the NPTS values, free format (usually 5 per line, the last line may be short)
"""

from __future__ import annotations

import math
import os
import re
import tempfile
from pathlib import Path

import numpy as np

from fragility.errors import UserInputError
from fragility.records.record import Record
from fragility.records.units import canonical_units, factor_to_mps2, G_MPS2, TO_MPS2

_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_NPTS_NEW = re.compile(r"NPTS\s*=\s*(\d+)", re.IGNORECASE)
_DT_NEW = re.compile(r"\bDT\s*=\s*(" + _FLOAT + r")", re.IGNORECASE)
_NPTS_DT_OLD = re.compile(r"^\s*(\d+)\s+(" + _FLOAT + r")\s+NPTS\s*,?\s*DT\b", re.IGNORECASE)
_UNITS = re.compile(r"UNITS\s+OF\s+([A-Za-z/^²0-9*]+)", re.IGNORECASE)
_DATE = re.compile(r"\b\d{1,2}/\d{1,2}/\d{2,4}\b")
_COMMENT_KEY = re.compile(r"^\s*#\s*(units|dt|dt_s)\s*[:=]\s*(\S+)", re.IGNORECASE)

AT2_TITLE = "PEER NGA STRONG MOTION DATABASE RECORD"


def _parse_float(token: str, where: str) -> float:
    try:
        value = float(token.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise UserInputError(f"{where}: not a number: {token!r}") from None
    if not math.isfinite(value):
        raise UserInputError(f"{where}: non-finite value {token!r} (NaN/inf are not accelerations)")
    return value


def _read_lines(path: Path) -> list[str]:
    try:
        return path.read_text(encoding="utf-8", errors="replace").splitlines()
    except FileNotFoundError:
        raise UserInputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UserInputError(f"{path}: is a directory, not a record file") from None
    except OSError as exc:
        raise UserInputError(f"{path}: cannot read ({exc.strerror or exc})") from None


# -- PEER AT2 ------------------------------------------------------------------------------------

def parse_at2_header(lines: list[str], path: Path | str) -> dict:
    """Parse the four AT2 header lines into npts, dt_s, units and metadata (event, station, ...)."""
    if len(lines) < 4:
        raise UserInputError(f"{path} line {len(lines) + 1}: truncated AT2 header "
                             f"(needs 4 header lines, file has {len(lines)})")
    # line 2: event[, date], station, component (comma separated; old files fold the date into the event)
    info = lines[1].strip()
    metadata = {"title": lines[0].strip(), "header": info}
    parts = [p.strip() for p in info.split(",") if p.strip()]
    if len(parts) >= 4:
        metadata.update(event=", ".join(parts[:-3]), date=parts[-3], station=parts[-2], component=parts[-1])
    elif len(parts) == 3:
        metadata.update(event=parts[0], station=parts[1], component=parts[2])
        date = _DATE.search(parts[0])
        if date:
            metadata["date"] = date.group(0)
    elif parts:
        metadata["event"] = parts[0]
    # line 3: units
    match = _UNITS.search(lines[2])
    if not match:
        raise UserInputError(f"{path} line 3: no 'UNITS OF ...' in the AT2 header line {lines[2].strip()!r}")
    units = canonical_units(match.group(1), f"{path} line 3")
    metadata["quantity"] = lines[2].split(" IN ")[0].strip() if " IN " in lines[2].upper() else lines[2].strip()
    # line 4: NPTS / DT, new or old variant
    line4 = lines[3]
    old = _NPTS_DT_OLD.match(line4)
    if old:
        npts, dt_token = int(old.group(1)), old.group(2)
    else:
        npts_m, dt_m = _NPTS_NEW.search(line4), _DT_NEW.search(line4)
        if not npts_m:
            raise UserInputError(f"{path} line 4: no NPTS in AT2 header line {line4.strip()!r} "
                                 "(expected 'NPTS= n, DT= d SEC' or 'n d NPTS, DT')")
        if not dt_m:
            raise UserInputError(f"{path} line 4: AT2 header has no DT: {line4.strip()!r}")
        npts, dt_token = int(npts_m.group(1)), dt_m.group(1)
    dt_s = _parse_float(dt_token, f"{path} line 4")
    if dt_s <= 0.0:
        raise UserInputError(f"{path} line 4: DT must be positive, got {dt_s}")
    if npts < 2:
        raise UserInputError(f"{path} line 4: NPTS must be at least 2, got {npts}")
    return {"npts": npts, "dt_s": dt_s, "units": units, "metadata": metadata}


def read_at2(path, name: str | None = None) -> Record:
    """Read a PEER NGA ``.AT2`` acceleration file (either NPTS/DT header variant) into SI."""
    path = Path(path)
    lines = _read_lines(path)
    header = parse_at2_header(lines, path)
    npts = header["npts"]
    values: list[float] = []
    for i_line, line in enumerate(lines[4:], start=5):
        for token in line.split():
            values.append(_parse_float(token, f"{path} line {i_line}"))
    if len(values) < npts:
        raise UserInputError(f"{path} line {len(lines) + 1}: truncated AT2 file: NPTS = {npts} "
                             f"but only {len(values)} values")
    if len(values) > npts:
        raise UserInputError(f"{path}: AT2 file has {len(values)} values but its header says NPTS = {npts}")
    factor = TO_MPS2[header["units"]]
    return Record(name=name or path.stem, dt_s=header["dt_s"], acc_mps2=np.asarray(values) * factor,
                  units=header["units"], source=str(path), metadata=header["metadata"])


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
    return _write_atomic(Path(path), text)


def _write_atomic(path: Path, text: str) -> Path:
    fd, tmp = tempfile.mkstemp(dir=path.parent or ".", prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# -- plain text: two-column (t, a) and one-column (a) ------------------------------------------

def _data_rows(lines: list[str], path: Path):
    """(line_number, tokens) of the non-blank, non-comment lines, and the "# units:" / "# dt:" comments."""
    comments = {}
    rows = []
    for i_line, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped[0] in "#%!":
            m = _COMMENT_KEY.match(stripped if stripped[0] == "#" else "#" + stripped[1:])
            if m:
                comments[m.group(1).lower().replace("dt_s", "dt")] = (m.group(2), i_line)
            continue
        rows.append((i_line, stripped.replace(",", " ").split()))
    if not rows:
        raise UserInputError(f"{path}: no data lines")
    return rows, comments


def _resolve_units(units, comments, path):
    if units is not None:
        return canonical_units(units, str(path))
    if "units" in comments:
        token, i_line = comments["units"]
        return canonical_units(token, f"{path} line {i_line}")
    raise UserInputError(f"{path}: acceleration units unknown; pass units (g, m/s2 or cm/s2) "
                         "or add a '# units: g' line")


def read_two_column(path, units: str | None = None, name: str | None = None,
                    rel_tol_dt: float = 1e-4) -> Record:
    """Read a text file of (time s, acceleration) rows with a uniform time step."""
    path = Path(path)
    rows, comments = _data_rows(_read_lines(path), path)
    units = _resolve_units(units, comments, path)
    t, a = np.empty(len(rows)), np.empty(len(rows))
    for i_row, (i_line, tokens) in enumerate(rows):
        if len(tokens) != 2:
            raise UserInputError(f"{path} line {i_line}: expected 2 columns (time, acceleration), "
                                 f"found {len(tokens)}")
        t[i_row] = _parse_float(tokens[0], f"{path} line {i_line}")
        a[i_row] = _parse_float(tokens[1], f"{path} line {i_line}")
    if t.size < 2:
        raise UserInputError(f"{path}: a record needs at least 2 samples")
    steps = np.diff(t)
    dt_s = (t[-1] - t[0]) / (t.size - 1)
    bad = np.flatnonzero(np.abs(steps - dt_s) > rel_tol_dt * abs(dt_s))
    if dt_s <= 0 or bad.size:
        i_line = rows[int(bad[0]) + 1][0] if bad.size else rows[1][0]
        raise UserInputError(f"{path} line {i_line}: time column is not uniformly increasing "
                             f"(mean step {dt_s:g} s); resample the record first")
    metadata = {"t0_s": f"{t[0]:g}"} if t[0] != 0.0 else {}
    return Record(name=name or path.stem, dt_s=float(dt_s), acc_mps2=a * TO_MPS2[units],
                  units=units, source=str(path), metadata=metadata)


def read_one_column(path, dt_s: float | None = None, units: str | None = None,
                    name: str | None = None) -> Record:
    """Read acceleration values (whitespace separated, any number per line) sampled at ``dt_s``."""
    path = Path(path)
    rows, comments = _data_rows(_read_lines(path), path)
    units = _resolve_units(units, comments, path)
    if dt_s is None and "dt" in comments:
        token, i_line = comments["dt"]
        dt_s = _parse_float(token, f"{path} line {i_line}")
    if dt_s is None:
        raise UserInputError(f"{path}: a one-column record needs its time step (dt) in s")
    if not (dt_s > 0):
        raise UserInputError(f"{path}: time step must be positive, got {dt_s}")
    values = [_parse_float(tok, f"{path} line {i_line}") for i_line, tokens in rows for tok in tokens]
    return Record(name=name or path.stem, dt_s=float(dt_s), acc_mps2=np.asarray(values) * TO_MPS2[units],
                  units=units, source=str(path))


# -- one entry point ----------------------------------------------------------------------------

def sniff_format(path) -> str:
    """``"at2"``, ``"two-column"`` or ``"one-column"`` from the extension or the first lines."""
    path = Path(path)
    if path.suffix.lower() == ".at2":
        return "at2"
    lines = _read_lines(path)
    if lines and ("PEER" in lines[0].upper() or any(_NPTS_NEW.search(x) or _NPTS_DT_OLD.match(x)
                                                     for x in lines[3:4])):
        return "at2"
    rows, _ = _data_rows(lines, path)
    return "two-column" if len(rows[0][1]) == 2 else "one-column"


def read_record(path, dt_s: float | None = None, units: str | None = None, name: str | None = None,
                fmt: str | None = None) -> Record:
    """Read any supported file; ``fmt`` forces ``"at2"``, ``"two-column"`` or ``"one-column"``.

    ``units`` overrides for plain-text files (AT2 files carry their own units; a conflicting
    ``units`` is an error). ``dt_s`` is required for one-column files and, for the others, must
    agree with the file.
    """
    path = Path(path)
    fmt = fmt or sniff_format(path)
    if fmt == "at2":
        record = read_at2(path, name=name)
        if units is not None and canonical_units(units, str(path)) != record.units:
            raise UserInputError(f"{path}: the AT2 header says units of {record.units}, not {units}")
    elif fmt == "two-column":
        record = read_two_column(path, units=units, name=name)
    elif fmt == "one-column":
        return read_one_column(path, dt_s=dt_s, units=units, name=name)
    else:
        raise UserInputError(f"{path}: unknown record format {fmt!r}")
    if dt_s is not None and not math.isclose(dt_s, record.dt_s, rel_tol=1e-4):
        raise UserInputError(f"{path}: the file says dt = {record.dt_s:g} s, not {dt_s:g} s")
    return record


def load_record(spec, dt_s: float | None = None, units: str | None = None) -> Record:
    """A shipped record by name (``"elcentro_1940_ns"``) or any record file by path."""
    import ground_motions

    spec = str(spec)
    if spec in ground_motions.CATALOGUE:
        info = ground_motions.record_info(spec)
        if units is not None and canonical_units(units, spec) != canonical_units(info["units"]):
            raise UserInputError(f"{spec}: the shipped record is in units of {info['units']}, not {units}")
        record = read_record(ground_motions.record_path(spec), fmt=info.pop("format"),
                             units=info.pop("units"), name=spec)
        if dt_s is not None and not math.isclose(dt_s, record.dt_s, rel_tol=1e-4):
            raise UserInputError(f"{spec}: the shipped record has dt = {record.dt_s:g} s, not {dt_s:g} s")
        info.pop("file")
        return Record(name=spec, dt_s=record.dt_s, acc_mps2=record.acc_mps2, units=record.units,
                      source=record.source, metadata={**record.metadata, **info})
    path = Path(spec)
    if not path.exists():
        known = ", ".join(ground_motions.names())
        raise UserInputError(f"{spec}: no such record file and not a shipped record (shipped: {known})")
    return read_record(path, dt_s=dt_s, units=units)


__all__ = ["read_at2", "write_at2", "parse_at2_header", "read_two_column", "read_one_column",
           "read_record", "load_record", "sniff_format", "G_MPS2", "factor_to_mps2"]
