"""SIMPACK wheel (``.prw``) and rail (``.prr``) profile files, read as SIMPACK defines them.

File layout::

    header.begin
      version = 1
      type    = 1          ! 1 wheel, 0 rail: the profile's kind
    header.end
    spline.begin
      type        = 0      ! the type of the original data file: NOT the profile's kind
      units.len.f = 1000.  ! file length unit per metre (1000: mm)
      units.ang.f = 1.     ! file angle unit per radian
      mirror.y = 1   mirror.z = 0   inversion = 1
      shift.y = ...  shift.z = ...  rotate = ...
      bound.y.min = ...  bound.y.max = ...  bound.z.min = ...  bound.z.max = ...
      point.dist.min = ...
      point.begin
        y z [weight]        ! one point per line; '!' starts a comment (a whole commented line is skipped)
      point.end
    spline.end

* **Kind** comes from ``type`` in the header block only; a ``type`` inside ``spline.begin`` is
  the original data file's type and is ignored for the kind (the public Manchester-benchmark
  wheel file ``MBench_S1002_v3.prw`` holds ``type = 1`` in its header and ``type = 0`` in its
  spline block). Without a header ``type`` the extension decides (``.prw`` wheel, ``.prr`` rail).
* **Modifications** of the points, applied in this order (the order the CONTACT program of
  E.A.H. Vollebregt — Vtech CMCC, Apache-2.0, MATLAB routine ``read_simpack`` — numbers SIMPACK's
  spline modifications; SIMPACK's own manual was not available to check it):

  1. ``point.dist.min``: a point closer than this in y to the last kept point is dropped;
  2. ``shift.y``: y += shift.y;
  3. ``shift.z``: z += shift.z;
  4. ``rotate``: the points turn about the profile origin by rotate / units.ang.f (rad),
     y' = y cos a - z sin a, z' = y sin a + z cos a;
  5. ``bound.y.min`` / ``bound.y.max`` (both given, min < max): points outside are dropped;
  6. ``bound.z.min`` / ``bound.z.max`` (both given, min < max): z is clipped to the range;
  7. ``mirror.y = 1``: y -> -y;
  8. ``mirror.z = 1``: z -> -z;
  9. ``inversion = 1``: the order of the points is reversed;
  10. ``units.len.f``: lengths converted to mm, y_mm = 1000 y / units.len.f.

  Shifts and bounds are therefore in the file's length unit, before the conversion.
* SIMPACK's z points downward (into the rail, out of the wheel tread toward the flange tip).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fragility.errors import UserInputError

#: keys of the spline block that take a number, and their value when absent
NUMERIC_KEYS = {
    "type": None, "units.len.f": 1000.0, "units.ang.f": 1.0, "approx.smooth": 0.0,
    "point.dist.min": 0.0, "shift.y": 0.0, "shift.z": 0.0, "rotate": 0.0,
    "bound.y.min": None, "bound.y.max": None, "bound.z.min": None, "bound.z.max": None,
    "mirror.y": 0.0, "mirror.z": 0.0, "inversion": 0.0, "file.mtime": None,
}
KIND_OF_TYPE = {1: "wheel", 0: "rail"}


@dataclass
class SimpackFile:
    """What a SIMPACK profile file says: header keys, spline keys, raw points (file order and units)."""

    header: dict = field(default_factory=dict)
    spline: dict = field(default_factory=dict)
    y: list = field(default_factory=list)
    z: list = field(default_factory=list)


def _strip_comment(raw: str) -> str:
    return raw.split("!")[0].split("%")[0].strip()


def _number(value: str, key: str, path: Path, lineno: int) -> float:
    try:
        v = float(value.strip().strip("'\""))
    except ValueError:
        raise UserInputError(f"{path}: line {lineno}: {key} needs a number, got {value.strip()!r}") from None
    if not math.isfinite(v):
        raise UserInputError(f"{path}: line {lineno}: {key} must be finite")
    return v


def parse(path: Path, text: str) -> SimpackFile:
    """Split a SIMPACK profile file into its header keys, spline keys and points."""
    out = SimpackFile()
    block = None            # "header", "spline" or None
    in_points = seen_points = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw)
        if not line:
            continue
        low = line.lower()
        m = re.match(r"^(header|spline|point)\.(begin|end)\b", low)
        if m:
            name, edge = m.groups()
            if name == "point":
                in_points, seen_points = edge == "begin", True
            else:
                block = name if edge == "begin" else None
            continue
        if in_points:
            y, z = _point(line, path, lineno)
            out.y.append(y)
            out.z.append(z)
            continue
        m = re.match(r"^([a-z][a-z0-9_.]*)\s*=\s*(.*)$", low)
        if not m:
            continue
        key, value = m.groups()
        target = out.header if block == "header" else out.spline
        if block == "header" and key == "type":
            target[key] = int(round(_number(value, key, path, lineno)))
        elif block != "header" and key in NUMERIC_KEYS:
            target[key] = _number(value, key, path, lineno)
        else:
            target[key] = value.strip()
    if not seen_points:
        raise UserInputError(f"{path}: no point.begin … point.end block (not a SIMPACK profile file?)")
    if in_points:
        raise UserInputError(f"{path}: point.begin without point.end (truncated file?)")
    return out


def _point(line: str, path: Path, lineno: int) -> tuple[float, float]:
    """One ``y z`` point line (the plain-file parser: :func:`fragility.profiles.files.float_pair`)."""
    from fragility.profiles.files import float_pair

    return float_pair(line, path, lineno)


def kind_of(parsed: SimpackFile, path: Path) -> str:
    """The profile's kind: the header's ``type``, else the extension."""
    if "type" in parsed.header:
        kind = KIND_OF_TYPE.get(parsed.header["type"])
        if kind is None:
            raise UserInputError(f"{path}: header type = {parsed.header['type']} (expected 1 wheel or 0 rail)")
        return kind
    kind = {".prw": "wheel", ".prr": "rail"}.get(path.suffix.lower())
    if kind is None:
        raise UserInputError(f"{path}: cannot tell wheel from rail (use .prw or .prr, or 'type = 1|0' in the header)")
    return kind


def modify(y, z, spline: dict, path: Path | str = "profile") -> tuple[np.ndarray, np.ndarray]:
    """Apply the spline block's modifications 1-10 (module docstring) to points y, z; returns mm."""
    opt = {k: spline.get(k, default) for k, default in NUMERIC_KEYS.items()}
    y = np.asarray(y, float).copy()
    z = np.asarray(z, float).copy()
    if opt["point.dist.min"] > 0 and y.size:                          # 1
        keep = [0]
        for i in range(1, y.size):
            if abs(y[i] - y[keep[-1]]) > opt["point.dist.min"]:
                keep.append(i)
        y, z = y[keep], z[keep]
    y = y + opt["shift.y"]                                            # 2
    z = z + opt["shift.z"]                                            # 3
    if opt["units.ang.f"] <= 0:
        raise UserInputError(f"{path}: units.ang.f must be positive")
    a = opt["rotate"] / opt["units.ang.f"]                            # 4
    if a:
        y, z = y * math.cos(a) - z * math.sin(a), y * math.sin(a) + z * math.cos(a)
    lo, hi = opt["bound.y.min"], opt["bound.y.max"]                   # 5
    if lo is not None and hi is not None and lo < hi:
        inside = (y >= lo) & (y <= hi)
        y, z = y[inside], z[inside]
    lo, hi = opt["bound.z.min"], opt["bound.z.max"]                   # 6
    if lo is not None and hi is not None and lo < hi:
        z = np.clip(z, lo, hi)
    if int(round(opt["mirror.y"])) == 1:                              # 7
        y = -y
    if int(round(opt["mirror.z"])) == 1:                              # 8
        z = -z
    if int(round(opt["inversion"])) == 1:                             # 9
        y, z = y[::-1], z[::-1]
    if not opt["units.len.f"] > 0:                                    # 10
        raise UserInputError(f"{path}: units.len.f must be positive")
    f = 1000.0 / opt["units.len.f"]
    return y * f, z * f


def read_simpack(path: Path) -> tuple[str, np.ndarray, np.ndarray]:
    """(kind, y_mm, z_mm) from a SIMPACK .prw/.prr file, every modification applied, z downward."""
    from fragility.profiles.files import _read_text

    path = Path(path)
    parsed = parse(path, _read_text(path))
    kind = kind_of(parsed, path)
    y, z = modify(parsed.y, parsed.z, parsed.spline, path)
    return kind, y, z
