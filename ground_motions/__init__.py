"""Shipped ground-motion records and where to find them.

The records are package data, located through :mod:`importlib.resources`, so an installed
(non-editable) workbench finds them from any working directory. Provenance: ``README.md`` here.

This package is data only: it knows file names and what is in the files, not how to parse them
(that is :mod:`fragility.records`).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from types import MappingProxyType

#: name -> what a reader needs to know about the shipped file (format, units) and its metadata.
CATALOGUE = MappingProxyType({
    "elcentro_1940_ns": MappingProxyType({
        "file": "elcentro_1940_ns_g_dt0.02.txt",
        "format": "two-column",
        "units": "g",
        "event": "Imperial Valley 1940 (18 May local / 19 May UTC; M 6.9)",
        "date": "5/19/1940",
        "station": "El Centro Array #9 (Imperial Valley Irrigation District substation)",
        "component": "NS (S00E)",
        "description": "classic textbook El Centro 1940 NS record, dt 0.02 s, units g",
    }),
})


def names() -> list[str]:
    """The names of the shipped records, sorted."""
    return sorted(CATALOGUE)


def record_info(name: str) -> dict:
    """Catalogue entry of a shipped record (a plain dict copy); ``KeyError`` if ``name`` is unknown."""
    return dict(CATALOGUE[name])


def record_path(name: str) -> Path:
    """Filesystem path of the shipped record ``name`` (e.g. ``"elcentro_1940_ns"``).

    Raises ``KeyError`` for an unknown name. The path points into the installed package; the
    workbench is installed as plain files (no zip import), so the path stays valid.
    """
    entry = CATALOGUE[name]
    resource = resources.files(__name__).joinpath(entry["file"])
    return Path(str(resource))
