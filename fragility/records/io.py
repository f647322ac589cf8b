"""Reading ground-motion files of any supported format, and the PEER AT2 writer.

One entry point, :func:`read_record`, detects the format from the file's content
(:mod:`~fragility.records.detect`) and hands it to its reader:

- :mod:`~fragility.records.peer`    PEER ``.AT2``: NGA-West2, NGA-West1, Pacific Engineering
- :mod:`~fragility.records.knet`    K-NET / KiK-net ASCII (NIED)
- :mod:`~fragility.records.cosmos`  COSMOS Volume 2 (format v1.20; CESMD, COSMOS VDC)
- :mod:`~fragility.records.csmip`   CSMIP / CDMG corrected ``.V2``
- :mod:`~fragility.records.plain`   two-column (time, acceleration) and one-column text

Every file is decoded by :mod:`~fragility.records.textfile` (any encoding, any line ending).
Every reader returns a :class:`~fragility.records.record.Record` in m/s², or raises
:class:`~fragility.errors.UserInputError` with one line naming the file and, where it applies,
the 1-based line number (``elc.AT2 line 4: ...``); nothing is half-read.
"""

from __future__ import annotations

import math
from pathlib import Path

from fragility.errors import UserInputError
from fragility.records.cosmos import parse_cosmos, read_cosmos
from fragility.records.csmip import parse_csmip, read_csmip
from fragility.records.detect import FORMATS, detect
from fragility.records.knet import parse_knet, read_knet
from fragility.records.peer import AT2_TITLE, parse_at2, parse_at2_header, read_at2, write_at2
from fragility.records.plain import PlainScan, parse_one_column, parse_two_column, read_one_column, read_two_column
from fragility.records.record import Record
from fragility.records.textfile import read_text_lines
from fragility.units import G_MPS2, canonical_units, factor_to_mps2

#: formats that carry one channel only (``channel`` other than 1 is an error)
_SINGLE_CHANNEL = ("at2", "knet", "two-column", "one-column")
_SHORT_NAMES = {"at2": "AT2", "knet": "K-NET", "cosmos": "COSMOS", "csmip": "CSMIP"}


def sniff_format(path) -> str:
    """The format of the file at ``path`` from its content: a key of ``detect.FORMATS``."""
    return detect(read_text_lines(path))[0]


def _check_channel(fmt: str, channel: int | None, path) -> None:
    if channel is not None and fmt in _SINGLE_CHANNEL and channel != 1:
        raise UserInputError(f"{path}: a {FORMATS[fmt]} file holds one channel; channel {channel} does not exist")


def _read_self_describing(text, fmt: str, name, channel, dt_s) -> Record:
    if fmt == "at2":
        return parse_at2(text, name=name)
    if fmt == "knet":
        return parse_knet(text, name=name)
    if fmt == "cosmos":
        return parse_cosmos(text, name=name, channel=channel, dt_s=dt_s)
    return parse_csmip(text, name=name, channel=channel)


def read_record(path, dt_s: float | None = None, units: str | None = None, name: str | None = None,
                fmt: str | None = None, channel: int | None = None) -> Record:
    """Read any supported file; ``fmt`` forces a format (a key of ``detect.FORMATS``).

    ``units`` is needed for plain-text files whose header does not state them; where a file
    states its units, a different ``units`` is an error. ``dt_s`` is needed for one-column files
    whose header does not state it, and must otherwise agree with the file. ``channel`` (1-based)
    picks one record of a COSMOS or CSMIP file that holds several.
    """
    path = Path(path)
    text = read_text_lines(path)
    if fmt is None:
        fmt, scan = detect(text)
    elif fmt not in FORMATS:
        raise UserInputError(f"{path}: unknown record format {fmt!r} (one of: {', '.join(FORMATS)})")
    else:
        scan = None
    _check_channel(fmt, channel, path)
    if fmt == "one-column":
        return parse_one_column(text, dt_s=dt_s, units=units, name=name, scan=scan or PlainScan(text))
    if fmt == "two-column":
        record = parse_two_column(text, units=units, name=name, scan=scan or PlainScan(text))
    else:
        record = _read_self_describing(text, fmt, name, channel, dt_s)
        if units is not None and canonical_units(units, str(path)) != record.units:
            stated = record.header.get("units", record.units)
            raise UserInputError(f"{path}: the {_SHORT_NAMES[fmt]} header says units of {record.units} "
                                 f"({stated!r}), not {units}")
    if dt_s is not None and not math.isclose(dt_s, record.dt_s, rel_tol=1e-4):
        raise UserInputError(f"{path}: the file says dt = {record.dt_s:g} s, not {dt_s:g} s")
    return record


def load_record(spec, dt_s: float | None = None, units: str | None = None, channel: int | None = None) -> Record:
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
                      source=record.source, metadata={**record.metadata, **info},
                      file_format=record.file_format, header=record.header)
    path = Path(spec)
    if not path.exists():
        known = ", ".join(ground_motions.names())
        raise UserInputError(f"{spec}: no such record file and not a shipped record (shipped: {known})")
    return read_record(path, dt_s=dt_s, units=units, channel=channel)


__all__ = ["read_at2", "write_at2", "parse_at2_header", "read_two_column", "read_one_column", "read_knet",
           "read_cosmos", "read_csmip", "read_record", "load_record", "sniff_format", "FORMATS", "AT2_TITLE",
           "G_MPS2", "factor_to_mps2"]
