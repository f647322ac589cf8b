"""Numbers in record files: free-format tokens, Fortran fixed-width fields, and finiteness.

Strong-motion data are written by Fortran programs: values in fixed-width fields (``8F10.5``,
``5E15.7``, ``10I8``) that may touch when a value fills its field (``-1234.5678-234.56789``),
exponents with ``D`` (``1.0D-03``), and values without a leading zero (``.6300000E-02``). Every
parser here either returns finite floats or raises one UserInputError line naming the place.
"""

from __future__ import annotations

import math
import re

from fragility.errors import UserInputError

#: one number as Fortran and C write it (no sign-less exponent forms such as ``1.0-03``)
FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_RUN = re.compile(rf"(?:{FLOAT})+")
_ONE = re.compile(FLOAT)
_SEPARATORS = re.compile(r"[\s,;]+")
_FORTRAN = re.compile(r"^\s*(?:\d*P\s*,?\s*)?(\d*)\s*([FEDGI])\s*(\d+)(?:\.(\d+))?(?:[Ee]\d+)?\s*$", re.IGNORECASE)


def parse_float(token: str, where: str) -> float:
    """A finite float from one token (``D`` exponents allowed)."""
    try:
        value = float(token.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise UserInputError(f"{where}: not a number: {token!r}") from None
    if not math.isfinite(value):
        raise UserInputError(f"{where}: non-finite value {token!r} (NaN/inf are not accelerations)")
    return value


def _split_run(token: str) -> list[str] | None:
    """``"-1.5-2.25E-3"`` -> ``["-1.5", "-2.25E-3"]`` (values that touch), None if not numbers.

    Each part must have a decimal point, as Fortran F and E fields do, so that a date such as
    ``1976-07-28`` stays text.
    """
    if not _RUN.fullmatch(token):
        return None
    parts = _ONE.findall(token)
    return parts if all("." in part for part in parts) else None


def tokens_of(line: str) -> list[str] | None:
    """The number tokens of a line (whitespace, comma or semicolon separated, touching values
    split), or None when anything on it is not a number. ``nan``/``inf`` count as numbers here
    (so that they are refused as non-finite data, not skipped as text)."""
    out: list[str] = []
    for token in _SEPARATORS.split(line.strip()):
        if not token:
            continue
        try:
            float(token.replace("D", "E").replace("d", "e"))
            out.append(token)
            continue
        except ValueError:
            pass
        parts = _split_run(token)
        if parts is None:
            return None
        out.extend(parts)
    return out


def _plain_floats(line: str) -> list[float] | None:
    """The fast path: whitespace-separated finite floats, or None (then the careful path decides)."""
    try:
        values = [float(token) for token in line.split()]
    except ValueError:
        return None
    return values if all(map(math.isfinite, values)) else None


def parse_numbers(line: str, where) -> list[float]:
    """Every number on a data line; text on it is an error naming ``where`` (a string, or a
    function giving it, called only on error)."""
    if "," not in line and ";" not in line:
        values = _plain_floats(line)
        if values is not None:
            return values
    where = where() if callable(where) else where
    tokens = tokens_of(line)
    if tokens is None:
        bad = next(t for t in _SEPARATORS.split(line.strip())
                   if t and _split_run(t) is None and not _is_float(t))
        raise UserInputError(f"{where}: not a number: {bad!r}")
    return [parse_float(t, where) for t in tokens]


def _is_float(token: str) -> bool:
    try:
        float(token.replace("D", "E").replace("d", "e"))
        return True
    except ValueError:
        return False


def fortran_format(spec: str, where: str) -> tuple[int, int, int]:
    """(values per line, field width, implied decimals) of a Fortran format such as ``(8F10.5)``.

    The implied decimals apply only to a field written without a decimal point (Fortran 77
    §13.5.9: ``F10.5`` reading ``123`` gives 0.00123).
    """
    body = spec.strip().strip("()").strip()
    match = _FORTRAN.match(body)
    if not match:
        raise UserInputError(f"{where}: unsupported Fortran data format {spec!r} (expected e.g. (8F10.5))")
    count = int(match.group(1) or 1)
    width = int(match.group(3))
    decimals = int(match.group(4) or 0) if match.group(2).upper() != "I" else 0
    if width < 1 or count < 1:
        raise UserInputError(f"{where}: unusable Fortran data format {spec!r}")
    return count, width, decimals


def parse_fixed(line: str, per_line: int, width: int, decimals: int, where: str) -> list[float]:
    """The values of one fixed-width line; trailing empty fields are absent values.

    When the fields do not hold numbers (a writer that ignored its own format), the line is read
    free-format instead; if that fails too, the error names the line.
    """
    fields = [line[i * width:(i + 1) * width] for i in range(per_line)]
    while fields and not fields[-1].strip():
        fields.pop()
    values = []
    for field in fields:
        text = field.strip()
        if not text or not _is_float(text):
            return parse_numbers(line, where)
        value = parse_float(text, where)
        if decimals and not any(c in text for c in ".EeDd"):
            value /= 10.0 ** decimals
        values.append(value)
    return values
