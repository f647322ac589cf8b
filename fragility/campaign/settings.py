"""What a simulator is run with: time step, backend, parameter presets, contact-search options.

One dataclass for every simulator: :func:`fragility.campaign.simulation.simulate_cases` reads all
of it; a stand-in simulator (:mod:`fragility.testing`) gets the same object. Importing it loads
neither Taichi nor the kernels.
"""

from __future__ import annotations

from dataclasses import dataclass


#: the contact searches a run may choose (``fragility simulate --contact-search``), as settings:
#: plain — every wheel sample, fully converged Newton solves; scan — block skipping and pruned
#: solves (kernels.contact.scan_block_bound, normal_penetration_bound); warm — the scan, reduced to
#: the window near the last full scan's contacts while a motion bound allows (kernels.contact
#: .warm_window). These three give the same contacts, to the bit (tests/test_simulator.py).
#: fast — the warm scan, with each zone's provably penetrating blocks ranked at their
#: ends only and the zone's deepest sample found by a climb and a branch and bound
#: (kernels.contact.zone_deepest): the same contacts on every state and run compared
#: (tests/test_contact_search.py, benchmarks/contact_accuracy.py; docs/design.md, the contact searches).
#: tracked (the default) — the fast search, where a warm window's local-vertical gap is provably
#: concave, replaced by ranking the last choice's neighbours until the gap's fall bounds the rest
#: (kernels.contact.zone_track): the same contacts again (tests/test_zone_tracking.py).
_FLAGS = ("fast_contact_scan", "warm_contact_search", "coarse_contact_zones", "tracked_contact_zones")
CONTACT_SEARCHES = {name: dict(zip(_FLAGS, flags)) for name, flags in (
    ("plain", (False, False, False, False)), ("scan", (True, False, False, False)),
    ("warm", (True, True, False, False)), ("fast", (True, True, True, False)), ("tracked", (True, True, True, True)))}
#: the search SimulationSettings() runs
DEFAULT_CONTACT_SEARCH = "tracked"


@dataclass(frozen=True)
class SimulationSettings:
    dt_s: float = 1e-4
    arch: str = "cpu"
    threads: int | None = None
    #: TB/T 3352-2014 is the spectrum of Chinese ballastless high-speed track (CRTS II); the German
    #: low-interference spectrum (1.86 mm alignment RMS against 0.67 mm) makes this car run
    #: flange to flange at 300 km/h even without ground motion
    irregularity_spectrum: str = "chinese_ballastless"
    vehicle: str = "crh2"
    track: str = "crts2"
    #: wheel profile sampling of the contact search (mm); 0.5 mm with the parabolic refinement
    #: keeps penetrations exact for quadratic gaps (kernels/contact_numpy.py, step 5)
    wheel_step_mm: float = 0.5
    #: let the contact scan skip blocks of wheel samples that provably cannot touch the rail and normal
    #: solves that provably cannot win (kernels.contact.scan_block_bound, normal_penetration_bound; same
    #: contacts as the sample-by-sample scan, which False selects)
    fast_contact_scan: bool = True
    #: with the fast scan, scan only the window of wheel samples near the last full scan's contacts
    #: while a bound on the motion since proves nothing outside can touch (kernels.contact.warm_window;
    #: same contacts again)
    warm_contact_search: bool = True
    #: with the fast scan, rank the samples of a zone's provably penetrating blocks at the block
    #: ends only and find the zone's deepest sample by a branch and bound (kernels.contact.zone_deepest)
    coarse_contact_zones: bool = True
    #: with the warm search, find a provably concave window's one zone from the last search's choice
    #: (kernels.contact.zone_track)
    tracked_contact_zones: bool = True
    chunk_steps: int = 2000
    #: irregularities fade in over this distance from the start (avoids a jolt at t = 0)
    irregularity_ramp_m: float = 20.0

    @property
    def contact_search(self) -> str:
        """The name of this contact search in :data:`CONTACT_SEARCHES`."""
        warm = self.fast_contact_scan and self.warm_contact_search
        mine = {"fast_contact_scan": self.fast_contact_scan, "warm_contact_search": warm,
                "coarse_contact_zones": self.fast_contact_scan and self.coarse_contact_zones,
                "tracked_contact_zones": warm and self.tracked_contact_zones}
        return next(name for name, flags in CONTACT_SEARCHES.items() if flags == mine)
