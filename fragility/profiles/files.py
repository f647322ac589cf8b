"""Wheel and rail profiles by name or from files: built-ins, plain coordinate files, SIMPACK .prw/.prr.

* Built-in names: ``LMA`` (wheel) and ``CHN60`` (rail), case-insensitive
  (:mod:`kernels.profiles`).
* Plain files: two whitespace- or comma-separated columns, lateral position and height in mm;
  ``#`` starts a comment; a non-numeric first line is taken as a header.
* SIMPACK profile files (``.prw`` wheel, ``.prr`` rail): ``header.begin … header.end``
  (``type = 1`` wheel, ``0`` rail), a ``spline.begin … spline.end`` block whose
  ``point.begin … point.end`` holds y/z pairs; lengths in mm unless ``units.len.f`` says
  otherwise (the factor per metre, 1000 for mm). SIMPACK's z points downward.

Orientation: the workbench's profile coordinates have x negative toward the flange / gauge
face and h pointing at the other body (:mod:`kernels.profiles`). A file's vertical sense is
detected from its shape — a wheel's flange is its highest point above the tread, a rail's top
is its highest point — and flipped when needed; its lateral sense must already put the flange
(or the gauge face) at negative y, as SIMPACK and the LMA tables do (checked: a wheel whose
flange sits at positive y is refused).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from fragility.errors import UserInputError


def _builtin(name: str):
    from kernels import profiles

    for key, factory in profiles.BUILTIN_PROFILES.items():
        if key.lower() == name.lower():
            return factory()
    return None


def builtin_names() -> list[str]:
    from kernels import profiles

    return list(profiles.BUILTIN_PROFILES)


def _float_pair(line: str, path: Path, lineno: int):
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
    """(kind, y_mm, z_mm) from a SIMPACK .prw/.prr file, z as in the file (downward)."""
    text = _read_text(path)
    kind = {".prw": "wheel", ".prr": "rail"}.get(path.suffix.lower())
    factor = 1.0
    in_points = False
    seen_points = False
    ys, zs = [], []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("!")[0].split("%")[0].strip()
        if not line:
            continue
        low = line.lower()
        if low.startswith("point.begin"):
            in_points, seen_points = True, True
            continue
        if low.startswith("point.end"):
            in_points = False
            continue
        if in_points:
            y, z = _float_pair(line, path, lineno)
            ys.append(y)
            zs.append(z)
            continue
        m = re.match(r"type\s*=\s*(-?\d+)", low)
        if m:
            kind = {"1": "wheel", "0": "rail"}.get(m.group(1), kind)
        m = re.match(r"units\.len\.f\s*=\s*([-+0-9.eE]+)", low)
        if m:
            try:
                f = float(m.group(1))
            except ValueError:
                raise UserInputError(f"{path}: line {lineno}: bad units.len.f value") from None
            if not f > 0:
                raise UserInputError(f"{path}: line {lineno}: units.len.f must be positive")
            factor = 1000.0 / f
    if not seen_points:
        raise UserInputError(f"{path}: no point.begin … point.end block (not a SIMPACK profile file?)")
    if in_points:
        raise UserInputError(f"{path}: point.begin without point.end (truncated file?)")
    if kind is None:
        raise UserInputError(f"{path}: cannot tell wheel from rail (use .prw or .prr, or 'type = 1|0')")
    return kind, np.array(ys) * factor, np.array(zs) * factor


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
        x, h = _float_pair(line, path, lineno)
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


def _orient(kind: str, x: np.ndarray, h: np.ndarray, path: Path) -> np.ndarray:
    """Flip the vertical sense when needed so that h points at the other body."""
    if kind == "wheel":
        # the flange: the largest excursion from the height at the rolling circle (x nearest 0)
        h0 = h[np.argmin(np.abs(x))]
        if (h0 - h.min()) > (h.max() - h0):
            h = -h
        if x[np.argmax(h)] > 0:
            raise UserInputError(f"{path}: the flange must lie at negative lateral position (mirror the file)")
    else:
        mid = (x > x.min() + 0.25 * np.ptp(x)) & (x < x.max() - 0.25 * np.ptp(x))
        if mid.any() and np.mean(h[~mid]) > np.mean(h[mid]):
            h = -h
        h = h - h.max()
    return h


def load_profile(spec: str, kind: str | None = None, step_mm: float = 0.1):
    """A profile from a built-in name or a file; ``kind`` ("wheel"/"rail") checks what the caller expects.

    Returns an analytic profile for built-ins, a sampled one for files.
    """
    builtin = _builtin(spec)
    if builtin is not None:
        if kind is not None and builtin.kind != kind:
            raise UserInputError(f"{spec} is a {builtin.kind} profile, not a {kind} profile")
        return builtin
    path = Path(spec)
    if not path.exists():
        raise UserInputError(f"{spec}: neither a built-in profile ({', '.join(builtin_names())}) nor an existing file")
    if path.suffix.lower() in (".prw", ".prr"):
        file_kind, x, h = read_simpack(path)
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
    h = _orient(file_kind, x, h, path)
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
