"""Ground-motion records: read/write, process, response spectra, synthesize (SI inside: m/s², s).

Modules, in the order data flows through them:

- :mod:`~fragility.units`            g, m/s², cm/s² ↔ SI
- :mod:`~fragility.records.record`           :class:`Record`, the frozen in-memory record
- :mod:`~fragility.records.textfile`         bytes -> lines: any encoding, any line ending
- :mod:`~fragility.records.numeric`          free-format and Fortran fixed-width numbers
- :mod:`~fragility.records.header_hints`     units / dt / NPTS stated in a free-text header
- :mod:`~fragility.records.peer`             PEER .AT2 (NGA-West2, NGA-West1, Pacific Engineering), AT2 writer
- :mod:`~fragility.records.knet`             K-NET / KiK-net ASCII (NIED)
- :mod:`~fragility.records.cosmos`           COSMOS Volume 2 (format v1.20)
- :mod:`~fragility.records.csmip`            CSMIP / CDMG corrected .V2
- :mod:`~fragility.records.plain`            two-column (time, acc) and one-column text
- :mod:`~fragility.records.detect`           format detection by content
- :mod:`~fragility.records.io`               :func:`read_record` (any format), :func:`load_record`
                                             (shipped name or file)
- :mod:`~fragility.records.processing`       baseline correction, band-pass, scaling, resampling, PGA/PGV
- :mod:`~fragility.records.spectra`          Nigam–Jennings SDOF response and response spectra
- :mod:`~fragility.records.design_spectrum`  GB 50111-2006 design spectrum (tables in ``data/``)
- :mod:`~fragility.records.synthetic`        Clough–Penzien records, spectrum-compatible records
"""

from fragility.records.io import load_record, read_at2, read_one_column, read_record, read_two_column, write_at2
from fragility.records.processing import (bandpass, baseline_correct, calc_arias_intensity, calc_pga, calc_pgv,
                                          calc_velocity, resample, scale_to_pga, scale_to_sa)
from fragility.records.record import Record
from fragility.records.spectra import ResponseSpectrum, calc_psa, calc_response_spectrum, calc_sdof_response
from fragility.units import G_MPS2

__all__ = [
    "Record", "G_MPS2", "load_record", "read_record", "read_at2", "read_two_column", "read_one_column",
    "write_at2", "baseline_correct", "bandpass", "scale_to_pga", "scale_to_sa", "resample", "calc_pga",
    "calc_pgv", "calc_velocity", "calc_arias_intensity", "calc_sdof_response", "calc_response_spectrum",
    "calc_psa", "ResponseSpectrum",
]
