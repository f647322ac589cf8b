"""Plain text records: (time, acceleration) rows, or acceleration values only.

The layout of the many hand-made and exported record files (Excel/CSV, SeismoSignal, MATLAB
``save -ascii``, NumPy ``savetxt``, the one-column records of Chinese seismic studies):

- header lines: any lines before the first line of numbers (titles, ``Time[s] Accel[g]``);
- comment lines anywhere: first character ``#``, ``$``, ``%``, ``!``, ``;`` or ``//``;
- two-column: every data line holds ``t a`` (whitespace, comma or semicolon separated) on a
  uniform time step;
- one-column: acceleration values only, the same number on every line except a shorter last
  one (one per line, or 5 or 8 per line as Fortran writes), sampled at a known time step;
- an optional first numeric line ``NPTS DT`` or ``NPTS`` that counts the samples after it.

Units and time step come from the caller or from what the header states
(:mod:`~fragility.records.header_hints`); when both give them they must agree.
"""

from __future__ import annotations

import math

import numpy as np

from fragility.errors import UserInputError
from fragility.records import header_hints
from fragility.records.numeric import parse_numbers, tokens_of
from fragility.records.record import Record
from fragility.records.textfile import TextLines, read_text_lines
from fragility.units import TO_MPS2, canonical_units

COMMENT_PREFIXES = ("#", "$", "%", "!", ";", "//")


class PlainScan:
    """Header/comment lines and numeric data rows of a plain file, with the NPTS line taken off."""

    def __init__(self, text: TextLines):
        self.text = text
        self.header: list[tuple[int, str]] = []
        self.rows: list[tuple[int, list[float]]] = []
        self.npts_line: tuple[int, int, float | None] | None = None
        for i_line, line in enumerate(text.lines, start=1):
            self._add(i_line, line)
        if not self.rows:
            raise UserInputError(f"{text.path}: no data lines (no line holds only numbers)")
        self._take_npts_line()

    def _add(self, i_line: int, line: str) -> None:
        stripped = line.strip()
        if not stripped:
            return
        if stripped.startswith(COMMENT_PREFIXES):
            self.header.append((i_line, stripped.lstrip("#$%!;/").strip()))
        elif not self.rows and tokens_of(stripped) is None:
            self.header.append((i_line, stripped))
        else:
            self.rows.append((i_line, parse_numbers(stripped, self.text.at(i_line))))

    def _take_npts_line(self) -> None:
        """Drop a first row ``N`` or ``N DT`` when N counts the values (or rows) after it."""
        if len(self.rows) < 3:
            return
        i_line, first = self.rows[0]
        if len(first) not in (1, 2) or first[0] != int(first[0]) or first[0] < 2:
            return
        n = int(first[0])
        rest = self.rows[1:]
        n_values = sum(len(values) for _, values in rest)
        two_column = all(len(values) == 2 for _, values in rest)
        if n == n_values or (two_column and n == len(rest)):
            dt = first[1] if len(first) == 2 else None
            if dt is not None and not dt > 0:
                return
            self.npts_line = (i_line, n, dt)
            self.rows = rest

    def where(self, i_line: int | None = None) -> str:
        return self.text.where(i_line)

    @property
    def first_data_line(self) -> int:
        return self.rows[0][0]


def plain_layout(scan: PlainScan) -> str:
    """``"two-column"`` or ``"one-column"``; a time column with several acceleration columns is refused."""
    widths = {len(values) for _, values in scan.rows}
    first = np.array([values[0] for _, values in scan.rows])
    increasing = np.diff(first) > 0
    if widths == {2} and increasing.size and increasing.mean() >= 0.9:
        return "two-column"
    if len(widths) == 1 and widths.pop() >= 3 and increasing.size and increasing.all():
        n = len(scan.rows[0][1])
        raise UserInputError(f"{scan.where(scan.first_data_line)}: {n} columns, the first one a time axis: a "
                             "record file holds (time, acceleration) or acceleration values only; save one "
                             "component per file")
    return "one-column"


def _resolve_units(given: str | None, scan: PlainScan) -> tuple[str, dict]:
    stated = header_hints.stated_units(scan.header, scan.where)
    facts = {"units": stated.text, "units_line": stated.line} if stated else {}
    if given is not None:
        units = canonical_units(given, str(scan.text.path))
        if stated and stated.value != units:
            raise UserInputError(f"{scan.where(stated.line)}: the header states units {stated.text!r} "
                                 f"({stated.value}), not {units}")
        return units, facts
    if stated:
        return stated.value, facts
    raise UserInputError(f"{scan.where(scan.first_data_line)}: acceleration units unknown (no header line "
                         "states them); pass units (--units g, m/s2 or cm/s2) or add a line '# units: g'")


def _stated_dt(scan: PlainScan) -> header_hints.Stated | None:
    stated = header_hints.stated_dt(scan.header, scan.where)
    if scan.npts_line and scan.npts_line[2] is not None:
        i_line, _, dt = scan.npts_line
        from_line = header_hints.Stated(dt, i_line, f"NPTS DT line: {dt:g}")
        if stated and not math.isclose(stated.value, dt, rel_tol=1e-4):
            raise UserInputError(f"{scan.where(i_line)}: this NPTS DT line gives dt = {dt:g} s but line "
                                 f"{stated.line} states {stated.text!r}")
        stated = stated or from_line
    return stated


def _check_npts(scan: PlainScan, n_samples: int) -> dict:
    stated = header_hints.stated_npts(scan.header, scan.where)
    if stated is None and scan.npts_line:
        stated = header_hints.Stated(scan.npts_line[1], scan.npts_line[0], str(scan.npts_line[1]))
    if stated is None:
        return {}
    if stated.value != n_samples:
        raise UserInputError(f"{scan.where(stated.line)}: the header says {stated.value} samples "
                             f"({stated.text!r}) but the file holds {n_samples}")
    return {"npts": stated.value}


def _header_count(scan: PlainScan) -> dict:
    return {"header_lines": len(scan.header)} if scan.header else {}


def _metadata(scan: PlainScan, extra: dict | None = None) -> dict:
    meta = dict(scan.text.file_metadata())
    if scan.header:
        meta["title"] = scan.header[0][1]
    meta.update(extra or {})
    return meta


def parse_two_column(text: TextLines, units: str | None = None, name: str | None = None,
                     rel_tol_dt: float = 1e-4, scan: PlainScan | None = None) -> Record:
    """(time s, acceleration) rows on a uniform time step."""
    scan = scan or PlainScan(text)
    units, facts = _resolve_units(units, scan)
    for i_line, values in scan.rows:
        if len(values) != 2:
            raise UserInputError(f"{scan.where(i_line)}: expected 2 columns (time, acceleration), found {len(values)}")
    t = np.array([values[0] for _, values in scan.rows])
    a = np.array([values[1] for _, values in scan.rows])
    if t.size < 2:
        raise UserInputError(f"{scan.where()}: a record needs at least 2 samples")
    dt_s = (t[-1] - t[0]) / (t.size - 1)
    bad = np.flatnonzero(np.abs(np.diff(t) - dt_s) > rel_tol_dt * abs(dt_s))
    if dt_s <= 0 or bad.size:
        i_line = scan.rows[int(bad[0]) + 1][0] if bad.size else scan.rows[1][0]
        raise UserInputError(f"{scan.where(i_line)}: time column is not uniformly increasing "
                             f"(mean step {dt_s:g} s); resample the record first")
    stated = _stated_dt(scan)
    if stated is not None:
        if not math.isclose(stated.value, dt_s, rel_tol=1e-3):
            raise UserInputError(f"{scan.where(stated.line)}: the header states dt {stated.text!r} but the "
                                 f"time column steps {dt_s:g} s")
        facts.update(dt_s=stated.value, dt_line=stated.line)
    facts.update(_check_npts(scan, t.size))
    extra = {"t0_s": f"{t[0]:g}"} if t[0] != 0.0 else {}
    return Record(name=name or text.path.stem, dt_s=float(dt_s), acc_mps2=a * TO_MPS2[units], units=units,
                  source=str(text.path), metadata=_metadata(scan, extra), file_format="two-column",
                  header={**facts, **_header_count(scan)})


def _check_line_widths(scan: PlainScan) -> None:
    """Every line but the last holds as many values as the first (nothing silently skipped)."""
    ref_line, ref = scan.rows[0]
    for i_row, (i_line, values) in enumerate(scan.rows):
        last = i_row == len(scan.rows) - 1
        if len(values) != len(ref) and not (last and len(values) < len(ref)):
            raise UserInputError(f"{scan.where(i_line)}: {len(values)} values where line {ref_line} holds "
                                 f"{len(ref)}; only the last line may be shorter (a header line? start it with #)")


def parse_one_column(text: TextLines, dt_s: float | None = None, units: str | None = None,
                     name: str | None = None, scan: PlainScan | None = None) -> Record:
    """Acceleration values (any fixed number per line) sampled at ``dt_s`` or the header's dt."""
    scan = scan or PlainScan(text)
    units, facts = _resolve_units(units, scan)
    stated = _stated_dt(scan)
    if stated is not None:
        if dt_s is not None and not math.isclose(dt_s, stated.value, rel_tol=1e-4):
            raise UserInputError(f"{scan.where(stated.line)}: the header states dt {stated.text!r}, "
                                 f"not {dt_s:g} s")
        facts.update(dt_s=stated.value, dt_line=stated.line)
        dt_s = stated.value if dt_s is None else dt_s
    if dt_s is None:
        raise UserInputError(f"{scan.where()}: a one-column record needs its time step (dt) in s and no header "
                             "line states it; pass --dt S (dt_s in a campaign) or add a line '# dt: 0.01'")
    if not (dt_s > 0 and math.isfinite(dt_s)):
        raise UserInputError(f"{scan.where()}: time step must be positive, got {dt_s}")
    _check_line_widths(scan)
    values = np.array([v for _, row in scan.rows for v in row])
    facts.update(_check_npts(scan, values.size))
    return Record(name=name or text.path.stem, dt_s=float(dt_s), acc_mps2=values * TO_MPS2[units], units=units,
                  source=str(text.path), metadata=_metadata(scan), file_format="one-column",
                  header={**facts, **_header_count(scan)})


def read_two_column(path, units: str | None = None, name: str | None = None, rel_tol_dt: float = 1e-4) -> Record:
    """Read a text file of (time s, acceleration) rows with a uniform time step."""
    return parse_two_column(read_text_lines(path), units=units, name=name, rel_tol_dt=rel_tol_dt)


def read_one_column(path, dt_s: float | None = None, units: str | None = None, name: str | None = None) -> Record:
    """Read acceleration values (whitespace separated, a fixed number per line) sampled at ``dt_s``."""
    return parse_one_column(read_text_lines(path), dt_s=dt_s, units=units, name=name)


__all__ = ["PlainScan", "plain_layout", "parse_two_column", "parse_one_column", "read_two_column",
           "read_one_column", "COMMENT_PREFIXES"]
