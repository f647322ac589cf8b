"""Wheel and rail profiles by name or from files: shipped profiles, plain coordinate files, SIMPACK .prw/.prr.

* Shipped names (case-insensitive; :mod:`fragility.profiles.shipped`): wheels ``lma``, ``lmb``,
  ``lmb10``, ``xp55``, ``s1002``; rails ``chn60``, ``60n``, ``60d``, ``uic60``.
* Plain files: two whitespace- or comma-separated columns, lateral position and height in mm;
  ``#`` starts a comment; a non-numeric first line is taken as a header.
* SIMPACK profile files (``.prw`` wheel, ``.prr`` rail): read as SIMPACK defines them, kind from
  the header's ``type``, every spline modification (mirror, inversion, shift, rotate, bounds,
  units) applied in SIMPACK's order (:mod:`fragility.profiles.simpack`). SIMPACK's z points downward.

Orientation: the workbench's profile coordinates have x negative toward the flange / gauge
face and h pointing at the other body (:mod:`kernels.profiles`). A file's vertical sense is
detected from its shape — a wheel's flange is its highest point above the tread, a rail's top
is its highest point — and flipped when needed; its lateral sense must already put the flange
(or the gauge face) at negative y, as SIMPACK (after its mirror.y) and the LMA tables do: a wheel
whose flange sits at positive y is refused, naming the mirror flag.

Malformed points are refused with one line (:class:`fragility.errors.UserInputError`): a
non-number or NaN, and points that are not monotonic in lateral position (a profile must be a
single-valued function of y, given in increasing or decreasing order; a row repeated exactly is
dropped).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from fragility.errors import UserInputError


def builtin_names() -> list[str]:
    """Every shipped profile name (lower case)."""
    from fragility.profiles import shipped

    return shipped.names()


def float_pair(line: str, path: Path, lineno: int) -> tuple[float, float]:
    """Two numbers (y, z or x, h) from one line of a profile file; bad input as one UserInputError line."""
    parts = [p for p in re.split(r"[\s,;]+", line.strip()) if p]
    if len(parts) < 2:
        raise UserInputError(f"{path}: line {lineno}: expected two numbers (y z), got {line.strip()!r}")
    try:
        a, b = float(parts[0]), float(parts[1])
    except ValueError:
        raise UserInputError(f"{path}: line {lineno}: not a number in {line.strip()!r}") from None
    if not (np.isfinite(a) and np.isfinite(b)):
        raise UserInputError(f"{path}: line {lineno}: non-finite coordinate in {line.strip()!r}")
    return a, b


def read_simpack(path: Path) -> tuple[str, np.ndarray, np.ndarray]:
    """(kind, y_mm, z_mm) from a SIMPACK .prw/.prr file, modifications applied, z downward
    (:func:`fragility.profiles.simpack.read_simpack`)."""
    from fragility.profiles import simpack

    return simpack.read_simpack(Path(path))


def read_columns(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(x_mm, h_mm) from a plain two-column file."""
    text = _read_text(path)
    xs, hs = [], []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#")[0].strip()
        if not line:
            continue
        if not xs and not re.match(r"^[-+0-9.]", line):
            continue  # a header line
        x, h = float_pair(line, path, lineno)
        xs.append(x)
        hs.append(h)
    return np.array(xs), np.array(hs)


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise UserInputError(f"{path}: no such profile file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserInputError(f"{path}: cannot read profile file ({exc.__class__.__name__})") from None


def _orient(kind: str, x: np.ndarray, h: np.ndarray, path: Path, simpack: bool = False) -> np.ndarray:
    """Flip the vertical sense when needed so that h points at the other body; refuse a wheel
    whose flange lies at positive lateral position."""
    if kind == "wheel":
        # the flange: the largest excursion from the height at the rolling circle (x nearest 0)
        h0 = h[np.argmin(np.abs(x))]
        if (h0 - h.min()) > (h.max() - h0):
            h = -h
        if x[np.argmax(h)] > 0:
            fix = "set mirror.y = 1 in its spline block" if simpack else "mirror the file (y -> -y)"
            raise UserInputError(f"{path}: the flange lies at positive lateral position "
                                 f"(y = {x[np.argmax(h)]:.2f} mm); it must lie at negative y: {fix}")
    else:
        mid = (x > x.min() + 0.25 * np.ptp(x)) & (x < x.max() - 0.25 * np.ptp(x))
        if mid.any() and np.mean(h[~mid]) > np.mean(h[mid]):
            h = -h
        h = h - h.max()
    return h


def monotonic_points(x, h, path) -> tuple[np.ndarray, np.ndarray]:
    """The points in increasing x; refuses points that turn back in x (not a single-valued
    profile). A row repeated exactly (same x and h as the one before) is dropped."""
    x = np.asarray(x, float)
    h = np.asarray(h, float)
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(h))):
        raise UserInputError(f"{path}: profile points must be finite numbers (NaN or inf found)")
    repeat = np.concatenate([[False], (np.diff(x) == 0) & (np.diff(h) == 0)])
    x, h = x[~repeat], h[~repeat]
    d = np.diff(x)
    if x.size > 1 and not (np.all(d > 0) or np.all(d < 0)):
        sense = 1.0 if np.sum(d > 0) >= np.sum(d < 0) else -1.0
        i = int(np.nonzero(sense * d <= 0)[0][0]) + 1
        raise UserInputError(f"{path}: points are not monotonic in lateral position (point {i + 1}: "
                             f"y = {x[i]:g} after {x[i - 1]:g}); a profile must be a single-valued "
                             "function of y, in increasing or decreasing order")
    if x.size > 1 and d[0] < 0:
        x, h = x[::-1], h[::-1]
    return x, h


def load_profile(spec: str, kind: str | None = None, step_mm: float = 0.1):
    """A profile from a shipped name or a file; ``kind`` ("wheel"/"rail") checks what the caller expects.

    Returns an analytic profile for the arc constructions (``lma``, ``chn60``), a sampled one
    for the shipped tables and for files.
    """
    from fragility.profiles import shipped

    entry = shipped.find(spec)
    if entry is not None:
        if kind is not None and entry.kind != kind:
            raise UserInputError(f"{spec} is a {entry.kind} profile, not a {kind} profile")
        return shipped.build(entry.name, step_mm)
    path = Path(spec)
    if not path.exists():
        raise UserInputError(f"{spec}: neither a built-in profile ({', '.join(builtin_names())}) nor an existing file")
    is_simpack = path.suffix.lower() in (".prw", ".prr")
    if is_simpack:
        file_kind, x, h = read_simpack(path)
        h = h if file_kind == "wheel" else -h          # SIMPACK z downward; h toward the other body
    else:
        x, h = read_columns(path)
        file_kind = kind
        if file_kind is None:
            # a wheel's highest point (its flange) is near one end, a rail's (its top) in the middle
            rel = (x[np.argmax(h)] - x.min()) / max(np.ptp(x), 1e-12) if x.size else 0.5
            file_kind = "wheel" if rel < 0.25 else "rail"
    if kind is not None and file_kind != kind:
        raise UserInputError(f"{path}: is a {file_kind} profile, expected a {kind} profile")
    if x.size < 8:
        raise UserInputError(f"{path}: a profile needs at least 8 points, found {x.size}")
    x, h = monotonic_points(x, h, path)
    h = _orient(file_kind, x, h, path, simpack=is_simpack)
    from kernels import profiles

    try:
        return profiles.profile_from_points(path.stem, file_kind, x, h, step_mm=step_mm)
    except ValueError as exc:
        raise UserInputError(f"{path}: {exc}") from None


def write_simpack(path: Path, kind: str, x_mm, h_mm, comment: str = "") -> None:
    """Write a profile as a SIMPACK .prw/.prr file (z downward, mm), e.g. for exchange or tests."""
    z = -np.asarray(h_mm, float) if kind == "rail" else np.asarray(h_mm, float)
    lines = ["header.begin", "  version  = 1", f"  type     = {1 if kind == 'wheel' else 0}", "header.end",
             "spline.begin", "  approx.smooth = 0.000000", f"  comment       = '{comment}'",
             "  units.len.f   = 1000.", "  units.ang.f   =    1.", "  point.begin"]
    lines += [f"   {a:11.6f} {b:11.6f}" for a, b in zip(np.asarray(x_mm, float), z)]
    lines += ["  point.end", "spline.end", ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
