"""The shipped wheel and rail profiles: names, what each is built from, and the table quirks handled.

Four constructions (:mod:`kernels.profiles`: ``lma``, ``chn60``; :mod:`kernels.en_profiles`:
``s1002``, ``uic60``, the Manchester contact benchmark's pair) and the public coordinate
tables of ``fragility/profiles/data/`` (provenance and every correction in its README.md):

* ``lma`` — LMA wheel (CRH2 / CRH380A / CR400AF), the arc construction, checked against ``LMA.txt``;
* ``lmb`` — LMB = S1002CN wheel (CRH3C / CRH380B), ``LMB.txt``, its repeated row dropped;
* ``lmb10`` — LMB10 wheel (CR400BF), ``LMB_10.txt``, rows reversed in the file (sorted here) and
  its tread reference point at x = -5 (shifted to x = 0);
* ``xp55`` — XP55 wheel (CRH5), ``XP55.txt``, 2-decimal values (smoothed to 5 µm);
* ``chn60`` — CHN60 rail, the arc construction, *reconstructed* (no coordinate table is known);
* ``60n`` — Chinese 60N rail head, ``60N.txt``, upright (mounted with the track's cant);
* ``60d`` — Chinese 60D rail head, ``60D.txt``, drawn canted 1:40: turned upright and mirrored;
* ``s1002`` — S1002 wheel, built from its sections A-H (EN 13715 Annex C; :mod:`kernels.en_profiles`);
* ``uic60`` — 60E1 (UIC60) rail head, built from its R300/R80/R13 arcs (EN 13674-1), upright.

Names are case-insensitive. Tables are turned into the workbench's coordinates (x negative toward
the flange / gauge face, h toward the other body: h = z for the wheels, h = -z for the rails) and
sampled by :func:`kernels.profiles.profile_from_points`; a built profile is kept for the life of
the process (building one from a table takes 1-3 s).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources

import numpy as np

#: the table repository every shipped table comes from (commits per file in data/README.md)
TABLE_SOURCE = "Legend19960404/Wheel-Rail-Interaction-Dataset, standard_profiles/"


@dataclass(frozen=True)
class Shipped:
    """One shipped profile: its name, kind, what it is built from and what the reader corrects."""

    name: str
    kind: str                      # "wheel" or "rail"
    label: str                     # what the profile is, in words
    source: str                    # where its geometry comes from
    construction: str | None = None  # key in kernels.profiles.BUILTIN_PROFILES or kernels.en_profiles.EN_PROFILES
    table: str | None = None       # file in fragility/profiles/data/
    commit: str | None = None
    corrections: tuple = ()        # what the reader does to the table, in words
    smoothing_mm: float = 0.002    # residual rms of the smoothing spline (profile_from_points)

    def describe(self) -> dict:
        """The metadata ``fragility profiles --json`` lists (no points)."""
        out = {"name": self.name, "kind": self.kind, "label": self.label, "source": self.source,
               "built_from": "arc construction" if self.construction else "coordinate table"}
        if self.table:
            out.update(table=self.table, commit=self.commit, corrections=list(self.corrections))
            if self.construction:
                out["table_role"] = "reference the construction is checked against"
        return out


_C1 = "c33dfd2cead09181d3e7aad52722a744a6cdd976"
_C2 = "30fdeb6275b459f273a89e34de1ad24298653e7f"

SHIPPED = {s.name: s for s in (
    Shipped("lma", "wheel", "LMA wheel (CRH2, CRH380A, CR400AF)",
            "arc construction (docs/physics.md §1.2), checked against the LMA coordinate table "
            f"({TABLE_SOURCE}LMA.txt)", construction="lma", table="LMA.txt", commit=_C1),
    Shipped("lmb", "wheel", "LMB = S1002CN wheel (CRH3C, CRH380B)", f"{TABLE_SOURCE}LMB.txt",
            table="LMB.txt", commit=_C2,
            corrections=("rows 1012 and 1013 are the same point: the repeated row is dropped",)),
    Shipped("lmb10", "wheel", "LMB10 wheel (CR400BF)", f"{TABLE_SOURCE}LMB_10.txt",
            table="LMB_10.txt", commit=_C2,
            corrections=("rows run from x = +60 down to -75: sorted to increasing x",
                         "tread reference point (z = 0) at x = -5: x shifted by +5 mm",
                         "z given to 4 decimals")),
    Shipped("xp55", "wheel", "XP55 wheel (CRH5)", f"{TABLE_SOURCE}XP55.txt",
            table="XP55.txt", commit=_C1, smoothing_mm=0.005,
            corrections=("values given to 2 decimals: smoothing spline residual 5 µm instead of 2 µm",)),
    Shipped("chn60", "rail", "CHN60 (60 kg/m) rail, reconstructed from its R300/R80/R13 arcs",
            "arc construction (docs/physics.md §2); reconstructed: no CHN60 coordinate table is known",
            construction="chn60"),
    Shipped("60n", "rail", "Chinese 60N rail head, upright (mounted with the track's 1:40 cant)",
            f"{TABLE_SOURCE}60N.txt", table="60N.txt", commit=_C1,
            corrections=("rows on the 0.05 mm grid and both ends used (the table is exact arcs at 0.01 mm)",)),
    Shipped("60d", "rail", "Chinese 60D rail head (table drawn canted 1:40; shipped upright)",
            f"{TABLE_SOURCE}60D.txt", table="60D.txt", commit=_C2,
            corrections=("turned back by atan(1/40) about the crown: the table is drawn in the canted "
                         "position, the track applies the cant",
                         "mirrored: the table has its gauge face at +x")),
    Shipped("s1002", "wheel", "S1002 wheel (EN 13715; the Manchester contact benchmark's wheel)",
            "sections A-H of EN 13715:2006+A1:2010 Annex C (UIC 510-2), checked against the LMB (S1002CN) "
            f"table ({TABLE_SOURCE}LMB.txt)", construction="s1002", table="LMB.txt", commit=_C2),
    Shipped("uic60", "rail", "60E1 (UIC60) rail head, upright (mounted with the track's 1:40 cant)",
            "arc construction from EN 13674-1:2011 60E1 (R300 / R80 / R13, widths 20.456 / 52.053 / 72 mm, "
            "1:20 sides)", construction="uic60"),
)}


def names() -> list[str]:
    return list(SHIPPED)


def find(name: str) -> Shipped | None:
    """The shipped profile called ``name`` (any case; ``LMA``/``CHN60`` as before), or None."""
    return SHIPPED.get(name.strip().lower())


def read_table(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(x_mm, z_mm) of a shipped table exactly as the file holds them, in file order."""
    entry = SHIPPED[name]
    text = resources.files("fragility.profiles").joinpath("data", entry.table).read_text(encoding="utf-8")
    data = np.array([[float(v) for v in line.split()] for line in text.splitlines() if line.strip()])
    return data[:, 0], data[:, 1]


def table_points(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(x_mm, h_mm) of a shipped table in the workbench's coordinates, every correction applied."""
    entry = SHIPPED[name]
    x, z = read_table(name)
    order = np.argsort(x, kind="stable")      # LMB_10 runs backwards; the others are ascending
    x, z = x[order], z[order]
    repeat = np.concatenate([[False], (np.diff(x) == 0) & (np.diff(z) == 0)])
    x, z = x[~repeat], z[~repeat]             # LMB: one row written twice
    if name == "lmb10":
        x = x + 5.0                           # its z = 0 (tread reference point) lies at x = -5
    if name == "60n":                          # the 0.05 mm grid points (x = 0 among them) and both ends
        keep = np.round(x * 100.0).astype(np.int64) % 5 == 0
        keep[[0, -1]] = True
        x, z = x[keep], z[keep]
    if name == "60d":
        x, z = _upright_60d(x, z)
    h = z if entry.kind == "wheel" else -z
    return x, h


#: 60D is drawn in its canted position: rail inclined 1:40 (docs/physics.md §2)
CANT_60D = 1.0 / 40.0


def _upright_60d(x, z):
    """Turn the canted 60D head back by atan(1/40) about the centre of its crown arc, put the
    crown top at z = 0 and x = 0, and mirror it so the gauge face (at +x in the table) is at -x.

    The crown centre: the R300 arc through the table's rows -9 <= x <= 0 (circle fit).
    """
    crown = (x >= -9.0) & (x <= 0.0)
    xc, zc = _circle_centre(x[crown], z[crown])
    # the centre lies below the crown, off the vertical by atan2(xc, zc) (-0.025009 rad in 60D.txt)
    g = math.copysign(math.atan(CANT_60D), math.atan2(xc, zc))
    u, w = x - xc, z - zc
    xu = u * math.cos(g) - w * math.sin(g)    # rotate so the centre is straight below the top
    zu = u * math.sin(g) + w * math.cos(g)
    zu = zu - zu.min()                        # crown top at z = 0
    xm = -xu
    order = np.argsort(xm)
    return xm[order], zu[order]


def _circle_centre(x, z):
    """Centre of the least-squares circle through the points (algebraic fit, Kasa 1976)."""
    a = np.column_stack([x, z, np.ones_like(x)])
    c, *_ = np.linalg.lstsq(a, x * x + z * z, rcond=None)
    return 0.5 * c[0], 0.5 * c[1]


@functools.lru_cache(maxsize=None)
def build(name: str, step_mm: float = 0.1):
    """The profile of a shipped name: analytic for constructions, sampled for tables (cached)."""
    from kernels import en_profiles, profiles

    entry = SHIPPED[name]
    if entry.construction:
        return {**profiles.BUILTIN_PROFILES, **en_profiles.EN_PROFILES}[entry.construction]()
    x, h = table_points(name)
    return profiles.profile_from_points(name, entry.kind, x, h, step_mm=step_mm,
                                        smoothing_mm=entry.smoothing_mm)
