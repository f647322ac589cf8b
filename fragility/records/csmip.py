"""CSMIP / CDMG corrected ``.V2`` files: the Volume 2 data blocks of the California program.

Layout (California Strong Motion Instrumentation Program, California Division of Mines and
Geology / California Geological Survey, processed "Volume 2" data as distributed by CESMD in
"CSMIP format"): for each channel a text header whose first line is ``CORRECTED ACCELEROGRAM``
(event, ``STATION NO. 24087 ...``, ``CHAN 1: 360 DEG``, ``PEAK ACCELERATION = ... AT ... SEC``),
integer- and real-header blocks of numbers, then three data series, each a line such as::

    8000 POINTS OF ACCEL DATA EQUALLY SPACED AT  .005 SEC, IN UNITS OF CM/SEC/SEC
    8000 POINTS OF VELOC DATA EQUALLY SPACED AT  .005 SEC, IN UNITS OF CM/SEC
    8000 POINTS OF DISPL DATA EQUALLY SPACED AT  .005 SEC, IN UNITS OF CM

followed by exactly that many values (8 per line in ``8F10.3`` fields; values that fill their
field touch the next one, ``-1234.567-234.567``, and are split). A file may hold several
channels one after another; then ``channel`` says which one (1 = the first in the file).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from fragility.errors import UserInputError
from fragility.records.numeric import FLOAT, parse_float, parse_numbers, tokens_of
from fragility.records.record import Record
from fragility.records.textfile import TextLines, read_text_lines
from fragility.units import TO_MPS2, canonical_units

PEAK_REL_TOL = 0.01

_SERIES = re.compile(r"^\s*(\d+)\s+POINTS\s+OF\s+([A-Z]+)\.?\s+DATA\b", re.IGNORECASE)
_ACCEL = re.compile(r"^\s*(\d+)\s+POINTS\s+OF\s+ACCEL\w*\.?\s+DATA\s+EQUALLY\s+SPACED\s+AT\s+(" + FLOAT
                    + r")\s*SEC\w*\.?\s*,?\s*IN\s+UNITS\s+OF\s+([^\s,]+)", re.IGNORECASE)
_PEAK = re.compile(r"PEAK\s+ACCEL\w*\s*=\s*(" + FLOAT + r")\s*([A-Z][A-Z/0-9]*)\s+AT\s+(" + FLOAT + r")\s*SEC",
                   re.IGNORECASE)
_STATION = re.compile(r"\bSTATION\s+(?:NO\.?|#)\s*(\w+)", re.IGNORECASE)
_CHANNEL = re.compile(r"\bCHAN(?:NEL)?\s*(\d+)\s*[:.]\s*([^,;]+?)\s*(?:[,;]|\s{2,}|$)", re.IGNORECASE)
_EVENT = re.compile(r"EARTHQUAKE|QUAKE|地震", re.IGNORECASE)


@dataclass
class Series:
    """One data series: where its header line is, what it holds, and its values."""

    line: int          # 1-based line of the "... POINTS OF ... DATA ..." header
    quantity: str      # ACCEL, VELOC, DISPL
    npts: int
    values: np.ndarray
    end: int           # 1-based line of the last data line
    header_text: str


def looks_like_csmip(lines) -> bool:
    """True when a line announces ``... POINTS OF ACCEL DATA EQUALLY SPACED AT ... SEC``."""
    return any(_ACCEL.match(line) for line in lines)


def _read_series(text: TextLines, i_header: int, npts: int) -> tuple[np.ndarray, int]:
    """The ``npts`` values after the header on line ``i_header``; (values, last data line)."""
    values: list[float] = []
    i_line = i_header
    for i_line in range(i_header + 1, len(text.lines) + 1):
        line = text.lines[i_line - 1]
        if not line.strip():
            continue
        if tokens_of(line) is None:
            if len(values) < npts:
                raise UserInputError(f"{text.where(i_line)}: the series on line {i_header} says {npts} points "
                                     f"but only {len(values)} values come before this line")
            break
        if len(values) >= npts:
            raise UserInputError(f"{text.where(i_line)}: more values than the {npts} points that line "
                                 f"{i_header} announces")
        values.extend(parse_numbers(line, text.at(i_line)))
        if len(values) > npts:
            raise UserInputError(f"{text.where(i_line)}: {len(values)} values where line {i_header} "
                                 f"announces {npts} points")
    if len(values) < npts:
        raise UserInputError(f"{text.where(len(text.lines) + 1)}: truncated file: the series on line "
                             f"{i_header} says {npts} points but only {len(values)} values follow")
    return np.array(values), i_line


def series_of(text: TextLines) -> list[Series]:
    """Every data series in the file, each checked to hold its announced number of points."""
    out = []
    for i_line, line in enumerate(text.lines, start=1):
        match = _SERIES.match(line)
        if match:
            npts = int(match.group(1))
            values, end = _read_series(text, i_line, npts)
            out.append(Series(i_line, match.group(2).upper(), npts, values, end, line.strip()))
    return out


def _channel_text(text: TextLines, series: list[Series], accel: Series) -> list[tuple[int, str]]:
    """The text lines of the channel whose acceleration series is ``accel``."""
    start = max((s.end for s in series if s.end < accel.line), default=0)
    return [(i, " ".join(text.lines[i - 1].split())) for i in range(start + 1, accel.line)
            if text.lines[i - 1].strip() and tokens_of(text.lines[i - 1]) is None]


def _metadata(lines: list[tuple[int, str]]) -> dict:
    meta = {}
    if lines:
        meta["description"] = lines[0][1]
    for _, line in lines:
        if "event" not in meta and _EVENT.search(line):
            meta["event"] = line
        station = _STATION.search(line)
        if station and "station" not in meta:
            meta["station"] = station.group(1)
            meta["station_line"] = line
        channel = _CHANNEL.search(line)
        if channel and "component" not in meta:
            meta.update(channel=channel.group(1), component=channel.group(2))
    return meta


def _choose(text: TextLines, accel: list[Series], channel: int | None, series: list[Series]) -> Series:
    if not accel:
        raise UserInputError(f"{text.where()}: no '... POINTS OF ACCEL DATA EQUALLY SPACED AT ...' series")
    if channel is None:
        if len(accel) > 1:
            names = "; ".join(f"{i}: {_metadata(_channel_text(text, series, a)).get('component', '?')} "
                              f"(line {a.line})" for i, a in enumerate(accel, start=1))
            raise UserInputError(f"{text.where()}: CSMIP file holds {len(accel)} channels ({names}); "
                                 "pass channel (--channel N) or give one file per channel")
        return accel[0]
    if not 1 <= channel <= len(accel):
        raise UserInputError(f"{text.where()}: channel {channel} asked for, the file holds {len(accel)}")
    return accel[channel - 1]


def _check_peak(lines, acc_mps2: np.ndarray, text: TextLines) -> None:
    """A ``PEAK ACCELERATION = x UNITS AT t SEC`` line must agree with the data (1 %)."""
    for i_line, line in lines:
        match = _PEAK.search(line)
        if not match:
            continue
        try:
            factor = TO_MPS2[canonical_units(match.group(2))]
        except UserInputError:
            return
        stated = abs(parse_float(match.group(1), text.where(i_line))) * factor
        peak = float(np.max(np.abs(acc_mps2)))
        if abs(peak - stated) > PEAK_REL_TOL * stated + 1e-3 * factor:
            raise UserInputError(f"{text.where(i_line)}: the header's peak {match.group(0)!r} disagrees with the "
                                 f"data's peak {peak / factor:.6g} {match.group(2)}: damaged file")
        return


def parse_csmip(text: TextLines, name: str | None = None, channel: int | None = None) -> Record:
    """The acceleration series of one channel of a CSMIP ``.V2`` file as a Record in SI."""
    series = series_of(text)
    accel = _choose(text, [s for s in series if s.quantity.startswith("ACCEL")], channel, series)
    match = _ACCEL.match(text.lines[accel.line - 1])
    where = text.where(accel.line)
    dt = parse_float(match.group(2), where)
    if dt <= 0:
        raise UserInputError(f"{where}: sample spacing must be positive, got {dt:g} s")
    units = canonical_units(match.group(3), where)
    acc = accel.values * TO_MPS2[units]
    lines = _channel_text(text, series, accel)
    _check_peak(lines, acc, text)
    meta = _metadata(lines)
    header = {"layout": "CSMIP Volume 2 (corrected)", "units": match.group(3), "dt_s": dt, "npts": accel.npts,
              **{k: meta[k] for k in ("event", "station", "component", "channel") if k in meta}}
    return Record(name=name or text.path.stem, dt_s=dt, acc_mps2=acc, units=units, source=str(text.path),
                  metadata={**meta, **text.file_metadata()}, file_format="csmip", header=header)


def read_csmip(path, name: str | None = None, channel: int | None = None) -> Record:
    """Read one channel's acceleration from a CSMIP / CDMG corrected ``.V2`` file into SI."""
    return parse_csmip(read_text_lines(path), name=name, channel=channel)
