"""The simulations of ``fragility validate``: one batch holding the three validation cases.

a. ordinary running: 300 km/h, irregularities only, Models 1–4 (seed §4.1, Fig. 13);
b. El Centro NS scaled to PGA 0.3 g, 300 km/h, Models 1–4, several irregularity samples
   (seed §4.2, Figs. 14–18, Table 3);
c. the Nishimura et al. (2009) sine cases of seed §5: five cycles of lateral track excitation,
   Model 4, no irregularities (a shaking-table set-up; :mod:`fragility.records.sine`).

Cases a and b also run Model 5 (Kik–Piotrowski, docs/physics.md §13), the non-Hertzian reference
that Models 1–4 are measured against beside the seed (:mod:`fragility.validation.model5_rows`);
``ValidationPlan.models`` picks the models of cases a and b (case c is the seed's Model 4 set-up).

All cases go through :func:`fragility.campaign.simulation.run_cases` in one batch (the kernel runs the
cases in parallel; shorter cases stop early). The sine records are written as PEER AT2 files into
a temporary folder, because ``run_cases`` takes record names or record files.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from fragility.errors import UserInputError

ELCENTRO = "elcentro_1940_ns"
#: every contact model the simulator has (seed Table 1; 5: docs/physics.md §13)
ALL_MODELS = (1, 2, 3, 4, 5)
#: the seed's models, one of which a plan must hold (the seed rows)
SEED_MODELS = (1, 2, 3, 4)


def parse_models(text: str) -> tuple[int, ...]:
    """``--models``: a comma list among 1–5 holding at least one of the seed's Models 1–4, as a sorted tuple."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    bad = [p for p in parts if p not in {str(m) for m in ALL_MODELS}]
    if bad:
        raise UserInputError(f"--models: unknown contact model {bad[0]!r} (choose among 1, 2, 3, 4, 5)")
    models = tuple(sorted({int(p) for p in parts}))
    if not set(models) & set(SEED_MODELS):
        raise UserInputError("--models: give at least one of the seed's Models 1-4 (Model 5 is compared against them)")
    return models


@dataclass(frozen=True)
class ValidationPlan:
    """What to simulate. The default costs 286 simulated case-seconds, 68 of them Model 5 (README, Validation:
    about 6 min on 2 cores shared with another job; 218 and under 3 min with ``models=(1, 2, 3, 4)``)."""

    speed_kmh: float = 300.0
    pga_g: float = 0.3
    ordinary_duration_s: float = 4.0
    #: El Centro's strong shaking is 1.5–10 s (PGA at 2.02 s); the seed's Fig. 17f differs after 8 s
    seismic_duration_s: float = 12.0
    seismic_seeds: tuple = (0, 1, 2, 3)
    ordinary_seed: int = 0
    #: the seed's §5 cases: (frequency Hz, displacement amplitude m)
    sine_cases: tuple = ((0.5, 0.320), (0.8, 0.105), (1.5, 0.100))
    sine_cycles: float = 5.0
    #: cosine ramp at each end, in periods (fragility/records/sine.py: why one period)
    sine_ramp_cycles: float = 1.0
    sine_tail_s: float = 2.0
    #: a shaking-table vehicle stands still: speed 0, under the standstill tangential law
    #: (kernels.tangential, docs/physics.md §7.5; until it existed these cases rolled at 36 km/h)
    sine_speed_kmh: float = 0.0
    dt_s: float = 1e-4
    history_decimation: int = 10
    threads: int | None = None
    #: which of the cases a, b, c to run (the slow tests run b alone)
    groups: tuple = ("a", "b", "c")
    #: contact models of cases a and b: the seed's 1–4 and Model 5, the non-Hertzian reference
    models: tuple = ALL_MODELS
    #: irregularity samples Model 5 runs in case b (None: every one of ``seismic_seeds``). Model 5
    #: costs about 2.3 times Model 4 per case-step (README, Performance); the slow tests run it on fewer
    model5_seeds: tuple | None = None

    def validate(self) -> None:
        if not self.groups or not set(self.groups) <= {"a", "b", "c"}:
            raise UserInputError("validation plan: groups must be a non-empty subset of a, b, c")
        if not self.seismic_seeds:
            raise UserInputError("the validation needs at least one irregularity sample")
        if not set(self.models) <= set(ALL_MODELS) or not set(self.models) & set(SEED_MODELS):
            raise UserInputError("validation plan: models must lie among 1-5 and hold one of the seed's Models 1-4")
        m5 = self.model5_seeds
        if m5 is not None and not (m5 and set(m5) <= set(self.seismic_seeds)):
            raise UserInputError("validation plan: model5_seeds must be a non-empty subset of seismic_seeds")
        for name in ("speed_kmh", "pga_g", "ordinary_duration_s", "seismic_duration_s", "sine_cycles", "dt_s"):
            if not getattr(self, name) > 0:
                raise UserInputError(f"validation plan: {name} must be positive")
        if not 0 < self.sine_ramp_cycles <= self.sine_cycles / 2:
            raise UserInputError("validation plan: the sine ramp must lie in (0, cycles/2]")
        if self.sine_tail_s < 0 or self.sine_speed_kmh < 0 or self.history_decimation < 1:
            raise UserInputError("validation plan: tail, sine speed and decimation out of range")

    def seismic_runs(self) -> list[tuple[int, int]]:
        """(irregularity seed, model) of every case-b simulation, seed-major."""
        m5 = self.seismic_seeds if self.model5_seeds is None else self.model5_seeds
        return [(int(seed), m) for seed in self.seismic_seeds for m in sorted(self.models) if m != 5 or seed in m5]

    @property
    def case_seconds(self) -> float:
        """Simulated case-seconds of the whole plan (the cost; a Model 5 case-second costs about 2.3 of
        Model 4's)."""
        cost = {"a": len(self.models) * self.ordinary_duration_s,
                "b": len(self.seismic_runs()) * self.seismic_duration_s,
                "c": sum(self.sine_cycles / f + self.sine_tail_s for f, _ in self.sine_cases)}
        return sum(cost[g] for g in self.groups)


@dataclass
class ValidationRuns:
    """The case table (with ``group`` a/b/c and the sine frequency/amplitude), peaks and histories."""

    cases: pd.DataFrame
    table: pd.DataFrame                       # cases joined to the simulator's peaks, one row per case
    histories: dict = field(default_factory=dict)   # case_id -> DataFrame of batch.HIST_CHANNELS
    wall_s: float = 0.0


def case_ids(table: pd.DataFrame, group: str, model: int | None = None, seed: int | None = None) -> list:
    """The case ids of validation case ``group`` (a, b or c), of one model and one irregularity
    sample where given."""
    sel = table["group"] == group
    if model is not None:
        sel &= table["model"] == model
    if seed is not None:
        sel &= table["irregularity_seed"] == seed
    return list(table.loc[sel, "case_id"])


def case_table(plan: ValidationPlan, sine_files: dict) -> pd.DataFrame:
    """One row per simulation. ``sine_files``: (freq, amplitude) -> record file path."""
    from fragility.records.io import load_record

    pga = load_record(ELCENTRO).pga_g
    common = {"speed_kmh": plan.speed_kmh}
    rows = [{"group": "a", "model": m, "record": "none", "scale_factor": 0.0, "irregularity_seed": plan.ordinary_seed,
             "duration_s": plan.ordinary_duration_s, **common} for m in sorted(plan.models)]
    rows += [{"group": "b", "model": m, "record": ELCENTRO, "scale_factor": plan.pga_g / pga,
              "irregularity_seed": seed, "duration_s": plan.seismic_duration_s, **common}
             for seed, m in plan.seismic_runs()]
    rows += [{"group": "c", "model": 4, "record": str(sine_files[(f, amp)]), "scale_factor": 1.0,
              "irregularity_seed": -1, "speed_kmh": plan.sine_speed_kmh,
              "duration_s": plan.sine_cycles / f + plan.sine_tail_s, "freq_hz": f, "amplitude_m": amp,
              "sine_cycles": plan.sine_cycles, "sine_ramp_cycles": plan.sine_ramp_cycles}
             for f, amp in (plan.sine_cases if "c" in plan.groups else ())]
    cases = pd.DataFrame(rows)
    cases = cases[cases["group"].isin(plan.groups)].reset_index(drop=True)
    cases.insert(0, "case_id", range(len(cases)))
    return cases


def write_sine_records(plan: ValidationPlan, folder: Path) -> dict:
    """Write each sine excitation as an AT2 file in ``folder``; (freq, amplitude) -> path."""
    from fragility.records.io import write_at2
    from fragility.records.sine import sine_record

    files = {}
    for f, amp in plan.sine_cases if "c" in plan.groups else ():
        rec = sine_record(f, amp, cycles=plan.sine_cycles, ramp_cycles=plan.sine_ramp_cycles, tail_s=plan.sine_tail_s)
        files[(f, amp)] = write_at2(rec, Path(folder) / f"{rec.name}.AT2", units="m/s2")
    return files


def run_validation(plan: ValidationPlan | None = None, progress=None) -> ValidationRuns:
    """Simulate every case of ``plan`` (default :class:`ValidationPlan`) in one batch, with time histories."""
    import time

    from fragility.campaign.simulation import SimulationSettings, run_cases

    plan = plan if plan is not None else ValidationPlan()
    plan.validate()
    settings = SimulationSettings(dt_s=plan.dt_s, threads=plan.threads)
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="fragility-validate-") as tmp:
        cases = case_table(plan, write_sine_records(plan, Path(tmp)))
        sim_cols = ["case_id", "model", "record", "scale_factor", "irregularity_seed", "speed_kmh", "duration_s"]
        res = run_cases(cases[sim_cols], settings, progress=progress, history_case_ids=list(cases["case_id"]),
                        history_decimation=plan.history_decimation)
    table = cases.merge(res.table, on="case_id", how="left")
    return ValidationRuns(cases=cases, table=table, histories=res.histories, wall_s=time.time() - t0)
