"""Standard gravity and acceleration units: the one home of g for the whole project.

Gravity is the standard acceleration of gravity, 9.80665 m/s² (3rd CGPM, 1901), everywhere: PGA
in g, the static wheel load and the gravity load of the vehicle model all use :data:`G_MPS2`, so a
record scaled to 0.30 g loads the car exactly as much as 0.30 of its weight. The names of
acceleration units as they appear in files and on the command line map to their SI factor.
Everything inside :mod:`fragility.records` is in m/s²; units are converted once, at the edge
(reading, writing, printing).
"""

from __future__ import annotations

from fragility.errors import UserInputError

#: standard acceleration of gravity, m/s² (3rd CGPM, 1901; exact by definition)
G_MPS2 = 9.80665

#: canonical unit name -> metres per second squared per unit
TO_MPS2 = {"g": G_MPS2, "m/s2": 1.0, "cm/s2": 0.01}

#: accepted spellings (lower case, spaces removed) -> canonical name
_ALIASES = {
    "g": "g", "gs": "g", "ofg": "g",
    "m/s2": "m/s2", "m/s^2": "m/s2", "m/s²": "m/s2", "m/sec2": "m/s2", "m/sec^2": "m/s2", "mps2": "m/s2",
    "cm/s2": "cm/s2", "cm/s^2": "cm/s2", "cm/s²": "cm/s2", "cm/sec2": "cm/s2", "cm/sec^2": "cm/s2",
    "cm/s/s": "cm/s2", "cm/sec/sec": "cm/s2", "m/s/s": "m/s2", "m/sec/sec": "m/s2",
    "gal": "cm/s2", "gals": "cm/s2", "galileo": "cm/s2",
    "m/s**2": "m/s2", "m/sec**2": "m/s2", "ms-2": "m/s2", "ms^-2": "m/s2", "m·s-2": "m/s2", "m·s^-2": "m/s2",
    "cm/s**2": "cm/s2", "cm/sec**2": "cm/s2", "cms-2": "cm/s2", "cms^-2": "cm/s2", "cm·s-2": "cm/s2",
    "cm·s^-2": "cm/s2", "cms2": "cm/s2", "cmps2": "cm/s2",
}


def canonical_units(units: str, where: str = "") -> str:
    """Canonical unit name (``"g"``, ``"m/s2"`` or ``"cm/s2"``) for a spelling such as ``"m/s^2"``.

    ``where`` (e.g. ``"record.AT2 line 3"``) prefixes the one-line UserInputError for unknown units.
    """
    key = str(units).strip().lower().replace(" ", "")
    if key not in _ALIASES:
        prefix = f"{where}: " if where else ""
        raise UserInputError(
            f"{prefix}unknown acceleration units {units!r} (use g, m/s2 or cm/s2)")
    return _ALIASES[key]


def factor_to_mps2(units: str, where: str = "") -> float:
    """Multiply values in ``units`` by this to get m/s²."""
    return TO_MPS2[canonical_units(units, where)]
