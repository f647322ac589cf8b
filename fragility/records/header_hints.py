"""Units, time step and sample count that a free-text header states.

Plain record files put what they know in header or comment lines, in many spellings:
``Time[s] Accel[g]``, ``Acc (gal)``, ``acceleration in g``, ``# units: g``, ``UNITS OF CM/SEC/SEC``, ``DT= .0050 SEC``,
``dt = 10 ms``, ``Sampling Freq(Hz) 100Hz``, ``200 SAMPLES/SEC``, ``NPTS= 4000``, and in Chinese
or Japanese (``单位：gal``, ``时间间隔 0.01 s``, ``采样频率 100 Hz``, ``サンプリング周波数``).
Each finder returns a :class:`Stated` (value, line number, text as written) or None, and refuses
a header that states two different values (one UserInputError line naming both lines).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from fragility.errors import UserInputError
from fragility.records.numeric import FLOAT
from fragility.units import canonical_units

_F = rf"({FLOAT})"
_SEP = r"\s*(?:\(\s*(?:s|sec|hz)\s*\)|\[\s*(?:s|sec|hz)\s*\]|（\s*(?:s|秒|hz)\s*）)?\s*[:=：]?\s*"

_UNITS_KEY_VALUE = re.compile(r"^\W*(?:units?|单位|単位)\s*[:=：]\s*(\S+?)\s*$", re.IGNORECASE)
_UNITS_PHRASE = re.compile(r"(?:\bunits?\b|单位|単位)\s*(?:of|are|is|in)?\s*[:=：]?\s*[\[(（]?\s*([^\s,;\])）]+)",
                           re.IGNORECASE)
_ACC_IN = re.compile(r"\bacc\w*\.?\s+in\s+(?:units\s+of\s+)?([^\s,;)\]]+)", re.IGNORECASE)
_BRACKETED = re.compile(r"[\[(（]\s*([^\[\]()（）]{1,16}?)\s*[\])）]")
_BARE_UNIT = re.compile(r"(?<![\w/])(gals?|cm/s\^?2|cm/s²|cm/s/s|cm/sec/sec|cm/sec\^?2|cm/s\*\*2|"
                        r"m/s\^?2|m/s²|m/s/s|m/sec/sec|m/sec\^?2|m/s\*\*2)(?![\w/^*²])", re.IGNORECASE)

_DT_PATTERNS = (
    re.compile(r"(?<![A-Za-z])(?:dt|dt_s|delta[ _-]?t|Δt|time[ _-]?step|time[ _-]?interval|"
               r"sampl(?:e|ing)[ _-]?(?:interval|period|spacing))" + _SEP + _F + r"\s*(ms|msec|s|sec|secs|seconds?)?\b",
               re.IGNORECASE),
    re.compile(r"(?:时间间隔|采样间隔|时间步长|采样时间间隔|時間間隔|サンプリング間隔|サンプリング時間)" + _SEP + _F
               + r"\s*(ms|s|sec|秒)?", re.IGNORECASE),
    re.compile(r"^\s*\d+\s+" + _F + r"\s+NPTS\s*,?\s*DT\b()", re.IGNORECASE),  # old PEER "n dt NPTS, DT"
)
_RATE_PATTERNS = (
    re.compile(r"(?<![A-Za-z])(?:sampling[ _-]?(?:freq\w*|rate)|sample[ _-]?rate)" + _SEP + _F
               + r"\s*(?:hz|sps|samples?/s\w*)?", re.IGNORECASE),
    re.compile(r"(?:采样频率|采样率|サンプリング周波数)" + _SEP + _F, re.IGNORECASE),
    re.compile(_F + r"\s*(?:samples?\s*/\s*sec\w*|samples?\s+per\s+second|sps)\b", re.IGNORECASE),
)
_NPTS_PATTERNS = (
    re.compile(r"\bNPTS\s*[:=]?\s*(\d+)", re.IGNORECASE),
    re.compile(r"^\s*(\d+)\s+" + FLOAT + r"\s+NPTS\b", re.IGNORECASE),
    re.compile(r"(?:number\s+of\s+(?:points|samples)|采样点数|数据点数|点数|データ数)\s*[:=：]?\s*(\d+)", re.IGNORECASE),
)


@dataclass(frozen=True)
class Stated:
    """A value a header states: the value, its 1-based line number, and the text as written."""

    value: object
    line: int
    text: str


def _unique(found: list[Stated], what: str, where, same) -> Stated | None:
    """The one stated value (several mentions must agree); ``where(line)`` starts error messages."""
    if not found:
        return None
    first = found[0]
    for other in found[1:]:
        if not same(first.value, other.value):
            raise UserInputError(f"{where(other.line)}: the header states {what} {other.text!r} here but "
                                 f"{first.text!r} on line {first.line}; pass it explicitly")
    return first


def _units_on_line(text: str, i_line: int, where) -> list[Stated]:
    key_value = _UNITS_KEY_VALUE.match(text)
    if key_value:  # "# units: furlongs" says units and gets an error if they are not acceleration units
        token = key_value.group(1)
        return [Stated(canonical_units(token, where(i_line)), i_line, token)]
    out = []
    tokens = [m.group(1) for m in _UNITS_PHRASE.finditer(text)]
    tokens += [m.group(1) for m in _ACC_IN.finditer(text)]
    tokens += [m.group(1) for m in _BRACKETED.finditer(text)]
    tokens += [m.group(1) for m in _BARE_UNIT.finditer(text)]
    for token in tokens:
        try:
            out.append(Stated(canonical_units(token), i_line, token))
        except UserInputError:
            continue  # "[s]", "(Hz)", "units of time": not acceleration units
    return out


def stated_units(header: list[tuple[int, str]], where) -> Stated | None:
    """Acceleration units stated in ``header`` ((line number, text) pairs), canonical name as value."""
    found = [s for i_line, text in header for s in _units_on_line(text, i_line, where)]
    return _unique(found, "units", where, lambda a, b: a == b)


def _seconds(value: float, unit: str | None) -> float:
    return value / 1000.0 if unit and unit.lower() in ("ms", "msec") else value


def stated_dt(header: list[tuple[int, str]], where) -> Stated | None:
    """Time step in s stated in ``header``, directly (``DT=``) or as a sampling rate (1/Hz)."""
    found = []
    for i_line, text in header:
        for pattern in _DT_PATTERNS:
            for m in pattern.finditer(text):
                dt = _seconds(float(m.group(1).replace("D", "E").replace("d", "e")), m.group(2))
                found.append(Stated(dt, i_line, m.group(0).strip()))
        for pattern in _RATE_PATTERNS:
            for m in pattern.finditer(text):
                rate = float(m.group(1).replace("D", "E").replace("d", "e"))
                if rate > 0:
                    found.append(Stated(1.0 / rate, i_line, m.group(0).strip()))
    for s in found:
        if not (math.isfinite(s.value) and s.value > 0):
            raise UserInputError(f"{where(s.line)}: the header's time step {s.text!r} is not positive")
    return _unique(found, "the time step", where, lambda a, b: math.isclose(a, b, rel_tol=1e-4))


def stated_npts(header: list[tuple[int, str]], where) -> Stated | None:
    """Number of samples stated in ``header`` (``NPTS=``, ``number of points``, ``采样点数``)."""
    found = [Stated(int(m.group(1)), i_line, m.group(0).strip())
             for i_line, text in header for pattern in _NPTS_PATTERNS for m in pattern.finditer(text)]
    return _unique(found, "the number of samples", where, lambda a, b: a == b)
