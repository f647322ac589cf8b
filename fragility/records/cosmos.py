"""COSMOS Volume 2 (corrected) files: the V2 format of CESMD and the COSMOS Virtual Data Center.

Layout (COSMOS Strong-Motion Data Format, version 1.20, August 2001, Consortium of
Organizations for Strong-Motion Observation Systems; Tables 1-3). A file holds one or more
records (a V2 file: acceleration, velocity and displacement of one channel, or of several
channels), each made of:

1. a text header whose line 1 ends its description with ``(Format v01.20 with 13 text lines)``
   (the count may be more than 13); line 2 names the earthquake, line 5 the station
   (``Statn No: ...``), a ``Chan  1: 360 deg`` line the component, and the last standard line
   ``Values used when parameter or data value is unknown/unspecified:   -999, -999.0``;
2. ``  100 Integer-header values follow on  10 lines, Format= (10I8)`` and those lines;
3. ``  100 Real-header values follow on  17 lines, Format= (6F13.6)`` and those lines;
   real-header value 62 is the time step of the data series in s (Table 3);
4. ``    1 Comment line(s) follow, each starting with a "|":`` and those lines;
5. ``   8000 acceleration pts, approx   40 secs, units=cm/sec2 (04), Format=(8F10.5)``: the
   number of points, the quantity, the units, and the Fortran format of the data lines;
6. the data lines, then ``End-of-data for Chan  1 acceleration``.

Only acceleration records are returned; the others are checked (their point counts) so that a
damaged file is refused whole. A file with several acceleration records needs ``channel``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from fragility.errors import UserInputError
from fragility.records.numeric import FLOAT, fortran_format, parse_fixed
from fragility.records.record import Record
from fragility.records.textfile import TextLines, read_text_lines
from fragility.units import TO_MPS2, canonical_units

REAL_DT_INDEX = 62  # 1-based: "time increment (sec) of this data series" (Table 3)

_TEXT_HEADER = re.compile(r"\(\s*Format\s+v\s*([\d.]+)\s+with\s+(\d+)\s+text\s+lines\s*\)", re.IGNORECASE)
_BLOCK = re.compile(r"^\s*(\d+)\s+(Integer|Real)-header\s+values\s+follow\s+on\s+(\d+)\s+lines?\s*,?\s*"
                    r"Format\s*=\s*(\([^)]*\))", re.IGNORECASE)
_COMMENTS = re.compile(r"^\s*(\d+)\s+Comment\s+line", re.IGNORECASE)
_DATA = re.compile(r"^\s*(\d+)\s+([A-Za-z]+)\s+pts\b(?:.*?approx\s+(" + FLOAT + r")\s*secs?)?"
                   r".*?units\s*=\s*([^\s(,]+)[^,]*,?.*?Format\s*=\s*(\([^)]*\))", re.IGNORECASE)
_END = re.compile(r"^\s*End-of-data", re.IGNORECASE)
_NULLS = re.compile(r"unknown/unspecified\s*:?\s*(" + FLOAT + r")\s*,\s*(" + FLOAT + r")", re.IGNORECASE)
_CHANNEL = re.compile(r"\bChan\s*(\d+)\s*:\s*([^\s(]+(?:\s*deg)?)", re.IGNORECASE)


@dataclass
class CosmosRecord:
    """One record of a COSMOS file: its header texts and values, and its data."""

    first_line: int
    text: list[str]
    ints: list[float] = field(default_factory=list)
    reals: list[float] = field(default_factory=list)
    reals_line: int = 0
    reals_per_line: int = 1
    quantity: str = ""
    units: str = ""
    data_line: int = 0
    approx_s: float | None = None
    values: np.ndarray | None = None


def looks_like_cosmos(lines) -> bool:
    """True when line 1 names the COSMOS format (``(Format v01.20 with 13 text lines)``)."""
    return bool(lines) and bool(_TEXT_HEADER.search(lines[0]))


class _Reader:
    """Walks the file's lines record by record; every error names the file and line."""

    def __init__(self, text: TextLines):
        self.text, self.i = text, 0  # self.i: 0-based index of the next line

    def where(self, i: int | None = None) -> str:
        return self.text.where((self.i if i is None else i) + 1)

    def next_line(self, what: str) -> str:
        while self.i < len(self.text.lines) and not self.text.lines[self.i].strip():
            self.i += 1
        if self.i >= len(self.text.lines):
            raise UserInputError(f"{self.where()}: COSMOS file ends where {what} should be: truncated file")
        self.i += 1
        return self.text.lines[self.i - 1]

    def expect(self, pattern: re.Pattern, what: str) -> re.Match:
        line = self.next_line(what)
        match = pattern.search(line)
        if not match:
            raise UserInputError(f"{self.where(self.i - 1)}: expected {what}, found {line.strip()[:60]!r}")
        return match

    def fixed_values(self, n: int, fmt: str, what: str) -> list[float]:
        per_line, width, decimals = fortran_format(fmt, self.where(self.i - 1))
        values: list[float] = []
        while len(values) < n:
            line = self.next_line(f"{what} value {len(values) + 1} of {n}")
            if _END.match(line) or _DATA.match(line) or _BLOCK.match(line):
                raise UserInputError(f"{self.where(self.i - 1)}: {what}: header says {n} values but only "
                                     f"{len(values)} come before this line")
            row = parse_fixed(line, per_line, width, decimals, self.where(self.i - 1))
            if len(row) < per_line and len(values) + len(row) < n:
                raise UserInputError(f"{self.where(self.i - 1)}: {what}: {len(row)} values on a line of "
                                     f"{per_line} before the last: damaged file")
            values.extend(row)
        if len(values) > n:
            raise UserInputError(f"{self.where(self.i - 1)}: {what}: {len(values)} values where the header says {n}")
        return values

    def record(self) -> CosmosRecord:
        match = self.expect(_TEXT_HEADER, "a COSMOS text header '(Format v01.20 with 13 text lines)'")
        first = self.i - 1
        n_text = int(match.group(2))
        self.i = first + n_text
        if self.i > len(self.text.lines):
            raise UserInputError(f"{self.where(len(self.text.lines))}: COSMOS text header of {n_text} lines "
                                 "is truncated")
        rec = CosmosRecord(first_line=first + 1, text=list(self.text.lines[first:self.i]))
        for kind in ("Integer", "Real"):
            block = self.expect(_BLOCK, f"'... {kind}-header values follow on ... lines, Format= (...)'")
            if block.group(2).lower() != kind.lower():
                raise UserInputError(f"{self.where(self.i - 1)}: expected the {kind}-header line, found the "
                                     f"{block.group(2)}-header line")
            if kind == "Real":
                rec.reals_line, rec.reals_per_line = self.i + 1, fortran_format(block.group(4), self.where())[0]
            values = self.fixed_values(int(block.group(1)), block.group(4), f"{kind}-header")
            rec.ints, rec.reals = (values, rec.reals) if kind == "Integer" else (rec.ints, values)
        n_comments = int(self.expect(_COMMENTS, "'... Comment line(s) follow ...'").group(1))
        self.i += n_comments
        data = self.expect(_DATA, "the data line '... acceleration pts, approx ... secs, units=..., Format=(...)'")
        rec.data_line = self.i
        rec.quantity, rec.units = data.group(2).lower(), data.group(4)
        rec.approx_s = float(data.group(3)) if data.group(3) else None
        rec.values = np.array(self.fixed_values(int(data.group(1)), data.group(5), f"{rec.quantity} data"))
        self.expect(_END, "the 'End-of-data for Chan ...' line after the data")
        return rec

    def records(self) -> list[CosmosRecord]:
        out = [self.record()]
        while any(line.strip() for line in self.text.lines[self.i:]):
            out.append(self.record())
        return out


def _null_real(rec: CosmosRecord) -> float:
    for line in rec.text:
        match = _NULLS.search(line)
        if match:
            return float(match.group(2))
    return -999.0


def _dt(rec: CosmosRecord, where_line, dt_given: float | None = None) -> tuple[float, bool]:
    """(time step, whether the header gave it): real-header value 62, or ``dt_given`` where the
    header leaves it unknown; checked against the data line's approximate duration."""
    line = rec.reals_line + (REAL_DT_INDEX - 1) // rec.reals_per_line
    dt = rec.reals[REAL_DT_INDEX - 1] if len(rec.reals) >= REAL_DT_INDEX else _null_real(rec)
    if dt == _null_real(rec) or not dt > 0:
        if dt_given is None:
            raise UserInputError(f"{where_line(line)}: real-header value {REAL_DT_INDEX} (time step) is "
                                 f"{'missing' if len(rec.reals) < REAL_DT_INDEX else f'{dt:g}'}: dt unknown; "
                                 "pass dt (--dt S) if you know it")
        dt, stated = dt_given, False
    else:
        stated = True
    length = rec.values.size * dt
    if rec.approx_s is not None and abs(length - rec.approx_s) > max(1.0, 0.02 * rec.approx_s):
        raise UserInputError(f"{where_line(rec.data_line)}: the data line says approx {rec.approx_s:g} secs but "
                             f"{rec.values.size} points at dt = {dt:g} s (real-header value {REAL_DT_INDEX}) "
                             f"last {length:g} s")
    return dt, stated


def _metadata(rec: CosmosRecord) -> dict:
    lines = [" ".join(line.split()) for line in rec.text]
    meta = {"description": _TEXT_HEADER.split(lines[0])[0].strip()}
    if len(lines) > 1 and lines[1]:
        meta["event"] = lines[1]
    station = next((line for line in lines if re.match(r"^Sta\w*\s+No\b", line, re.IGNORECASE)), None)
    if station:
        meta["station"] = re.sub(r"^Sta\w*\s+No\s*[.:]?\s*", "", station, flags=re.IGNORECASE)
    channel = next((m for m in map(_CHANNEL.search, lines) if m), None)
    if channel:
        meta.update(channel=channel.group(1), component=channel.group(2))
    description = meta["description"].lower()
    meta["volume"] = ("V1" if "uncorrected" in description else "V2" if "corrected" in description
                      else "V0" if "raw" in description else "")
    return meta


def _choose(records: list[CosmosRecord], channel: int | None, text: TextLines) -> CosmosRecord:
    accel = [r for r in records if r.quantity.startswith("accel")]
    if not accel:
        kinds = ", ".join(sorted({r.quantity for r in records}))
        raise UserInputError(f"{text.where()}: COSMOS file holds no acceleration record (only {kinds})")
    if channel is None:
        if len(accel) > 1:
            names = "; ".join(f"{i}: {_metadata(r).get('component', '?')} (line {r.first_line})"
                              for i, r in enumerate(accel, start=1))
            raise UserInputError(f"{text.where()}: COSMOS file holds {len(accel)} acceleration records "
                                 f"({names}); pass channel (--channel N) or give one file per channel")
        return accel[0]
    if not 1 <= channel <= len(accel):
        raise UserInputError(f"{text.where()}: channel {channel} asked for, the file holds "
                             f"{len(accel)} acceleration record(s)")
    return accel[channel - 1]


def parse_cosmos(text: TextLines, name: str | None = None, channel: int | None = None,
                 dt_s: float | None = None) -> Record:
    """The acceleration record of a COSMOS V1/V2 file as a Record in SI (``dt_s`` is used only
    where the real header leaves the time step unknown)."""
    records = _Reader(text).records()
    rec = _choose(records, channel, text)
    units = canonical_units(rec.units, text.where(rec.data_line))
    dt, stated = _dt(rec, text.where, dt_s)
    meta = _metadata(rec)
    header = {"layout": f"COSMOS {meta['volume'] or 'record'} (format v1.20)", "units": rec.units,
              **({"dt_s": dt} if stated else {}), "npts": int(rec.values.size),
              **{k: meta[k] for k in ("event", "station", "component", "channel") if k in meta}}
    return Record(name=name or text.path.stem, dt_s=dt, acc_mps2=rec.values * TO_MPS2[units], units=units,
                  source=str(text.path), metadata={**meta, **text.file_metadata()}, file_format="cosmos",
                  header=header)


def read_cosmos(path, name: str | None = None, channel: int | None = None, dt_s: float | None = None) -> Record:
    """Read the acceleration record of a COSMOS Volume 2 (or 1) file into SI."""
    return parse_cosmos(read_text_lines(path), name=name, channel=channel, dt_s=dt_s)
