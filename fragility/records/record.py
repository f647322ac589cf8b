"""The in-memory ground-motion record: one small frozen dataclass, SI inside."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from fragility.errors import UserInputError
from fragility.units import G_MPS2, canonical_units


def _frozen_array(values) -> np.ndarray:
    arr = np.array(values, dtype=float)  # a private copy
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Record:
    """A uniformly sampled ground-acceleration history.

    Attributes
    ----------
    name : str        short name (shipped name or file stem)
    dt_s : float      sample interval, s
    acc_mps2 : array  acceleration, m/s², shape (npts,), read-only; sample i is at t = i·dt_s
    units : str       the units the values were given in ("g", "m/s2", "cm/s2")
    source : str      file path (or "synthetic: ...") the record came from
    metadata : dict   event, station, component, ... where known (read-only mapping)
    file_format : str the file format it was read from ("at2", "knet", "cosmos", "csmip",
                      "two-column", "one-column"; "" when not read from a file)
    header : dict     what the reader took from the file's header: units as written, dt_s,
                      npts, station, component, event, layout, ... (read-only, JSON-ready)
    """

    name: str
    dt_s: float
    acc_mps2: np.ndarray
    units: str = "m/s2"
    source: str = ""
    metadata: Mapping[str, str] = field(default_factory=dict)
    file_format: str = ""
    header: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self):
        acc = _frozen_array(self.acc_mps2)
        if acc.ndim != 1 or acc.size < 2:
            raise UserInputError(f"{self.source or self.name}: a record needs at least 2 samples in one column")
        if not np.all(np.isfinite(acc)):
            i_bad = int(np.flatnonzero(~np.isfinite(acc))[0])
            raise UserInputError(f"{self.source or self.name}: non-finite acceleration at sample {i_bad}")
        dt = float(self.dt_s)
        if not (np.isfinite(dt) and dt > 0.0):
            raise UserInputError(f"{self.source or self.name}: time step must be positive, got {self.dt_s!r}")
        object.__setattr__(self, "acc_mps2", acc)
        object.__setattr__(self, "dt_s", dt)
        object.__setattr__(self, "units", canonical_units(self.units, self.source or self.name))
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))
        object.__setattr__(self, "header", MappingProxyType(dict(self.header)))

    # -- derived quantities (cheap, computed on demand) ------------------------------------
    @property
    def npts(self) -> int:
        return int(self.acc_mps2.size)

    @property
    def duration_s(self) -> float:
        """Time of the last sample, (npts − 1)·dt."""
        return (self.npts - 1) * self.dt_s

    @property
    def time_s(self) -> np.ndarray:
        return np.arange(self.npts) * self.dt_s

    @property
    def acc_g(self) -> np.ndarray:
        return self.acc_mps2 / G_MPS2

    @property
    def pga_mps2(self) -> float:
        """Peak ground acceleration: max |a| over the samples, m/s²."""
        return float(np.max(np.abs(self.acc_mps2)))

    @property
    def pga_g(self) -> float:
        return self.pga_mps2 / G_MPS2

    @property
    def t_pga_s(self) -> float:
        """Time of the (first) sample where |a| is largest."""
        return float(np.argmax(np.abs(self.acc_mps2)) * self.dt_s)

    def with_acc(self, acc_mps2, dt_s: float | None = None, note: str = "") -> "Record":
        """A new record with other samples (processing result); ``note`` is appended to the name."""
        return Record(
            name=self.name + (f" [{note}]" if note else ""),
            dt_s=self.dt_s if dt_s is None else dt_s,
            acc_mps2=acc_mps2, units=self.units, source=self.source, metadata=self.metadata,
            file_format=self.file_format, header=self.header,
        )

    def summary(self) -> dict:
        """The facts ``fragility records show`` prints, JSON-ready."""
        return {
            "name": self.name, "npts": self.npts, "dt_s": self.dt_s, "duration_s": self.duration_s,
            "pga_g": self.pga_g, "pga_mps2": self.pga_mps2, "t_pga_s": self.t_pga_s,
            "units": self.units, "source": self.source, "format": self.file_format or None,
            "header": dict(self.header), "metadata": dict(self.metadata),
        }
