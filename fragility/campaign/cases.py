"""Campaign → records → case table → batches (docs/design.md §4).

The case table has one row per simulation. Common random numbers: the cases are built from
*input groups* — one (record, intensity level, irregularity sample, speed) each — and every
group is run once under every chosen profile pair and model, so Models 1–4 (and the wheel/rail
profile pairs of ``[[profiles]]``) see exactly the same record, scale factor, track sample and
speed and can be compared case by case. All randomness is drawn here,
on the host, from the campaign's master seed (numpy ``SeedSequence``), and stored in the row:

* ``irregularity_seed`` of sample i: ``SeedSequence(master_seed, spawn_key=(0, i))`` — the same
  track for every record, level, speed and model, so sample i is one physical track;
* synthetic set j without its own seed: ``SeedSequence(master_seed, spawn_key=(1, j))``.

Rows are sorted pair by pair, then group by group (record, level, irregularity sample, speed;
then model), and a batch holds ``batch_size // n_models`` whole groups of one pair, so no group
is ever split across batches and a batch needs one set of contact tables.

Columns of the case table (the :data:`CASE_COLUMNS`): the input columns of
:mod:`fragility.campaign.schema` (``case_id`` … ``duration_s``) plus ``group_id`` (the input
group, the same under every pair), ``record_spec`` (what the simulator loads: a shipped name, or
``records/<name>.AT2`` relative to the results directory), ``record_im`` (the unscaled record's
PGA or Sa(T1), g) and ``wheel_profile_spec`` / ``rail_profile_spec`` (a shipped name, or
``profiles/<file name>`` relative to the results directory).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from fragility.campaign.config import SA_DAMPING, Campaign
from fragility.errors import UserInputError
from fragility.records.record import Record
from fragility.units import G_MPS2
from fragility.campaign.schema import INPUT_COLUMNS

#: SeedSequence spawn-key streams under the master seed
IRREGULARITY_STREAM = 0
SYNTHETIC_STREAM = 1

#: folder of the results directory where non-shipped records are written (AT2)
RECORDS_DIR = "records"

CASE_COLUMNS = INPUT_COLUMNS + ("group_id", "record_spec", "record_im", "wheel_profile_spec", "rail_profile_spec")


@dataclass(frozen=True)
class CampaignRecord:
    """A record of the campaign: its name, where the simulator finds it, and the record itself.

    ``spec`` is the shipped name for shipped records, else ``records/<name>.AT2`` (a copy the
    store writes into the results directory, so the store is self-contained).
    """

    name: str
    kind: str  # "shipped" | "file" | "synthetic"
    spec: str
    record: Record

    @property
    def needs_copy(self) -> bool:
        return self.kind != "shipped"


def irregularity_seeds(master_seed: int, n: int) -> np.ndarray:
    """The seeds of irregularity samples 0 … n−1 (63-bit, non-negative) from the master seed."""
    seeds = [np.random.SeedSequence(master_seed, spawn_key=(IRREGULARITY_STREAM, i)).generate_state(1, np.uint64)[0]
             for i in range(n)]
    return (np.array(seeds, dtype=np.uint64) >> np.uint64(1)).astype(np.int64)


def _synthetic_records(campaign: Campaign) -> list[CampaignRecord]:
    from fragility.records.synthetic import clough_penzien_record, spectrum_compatible_record

    out = []
    for i_set, s in enumerate(campaign.ground_motions.synthetic):
        if s.seed is None:
            seq = np.random.SeedSequence(campaign.master_seed, spawn_key=(SYNTHETIC_STREAM, i_set))
            label = f"set{i_set}"
        else:
            seq = np.random.SeedSequence(s.seed)
            label = f"seed{s.seed}"
        for i_rec, child in enumerate(seq.spawn(s.count)):
            rng = np.random.default_rng(child)
            if s.kind == "clough_penzien":
                rec = clough_penzien_record(duration_s=s.duration_s, dt_s=s.dt_s, site=s.site, pga_g=0.1, seed=rng)
                name = f"cp_{s.site}_{label}_{i_rec:02d}"
            else:
                rec = spectrum_compatible_record(0.1, site_class=s.site, zone=s.zone, duration_s=s.duration_s,
                                                 dt_s=s.dt_s, seed=rng)
                name = f"gb50111_{s.site}_z{s.zone}_{label}_{i_rec:02d}"
            meta = dict(rec.metadata, generator=s.kind, set_index=str(i_set), member=str(i_rec),
                        seed=str(s.seed) if s.seed is not None else f"master_seed {campaign.master_seed}, set {i_set}")
            rec = Record(name=name, dt_s=rec.dt_s, acc_mps2=rec.acc_mps2, units="g", source=rec.source, metadata=meta)
            out.append(CampaignRecord(name, "synthetic", f"{RECORDS_DIR}/{name}.AT2", rec))
    return out


def load_records(campaign: Campaign) -> list[CampaignRecord]:
    """Every record of the campaign, in campaign order: shipped, files, synthetic sets.

    Raises :class:`UserInputError` (one line) for a record file that cannot be read.
    """
    from fragility.records.io import load_record, read_record

    out = [CampaignRecord(name, "shipped", name, load_record(name)) for name in campaign.ground_motions.records]
    for f in campaign.ground_motions.files:
        rec = read_record(f.path, dt_s=f.dt_s, units=f.units, name=f.name)
        out.append(CampaignRecord(f.name, "file", f"{RECORDS_DIR}/{f.name}.AT2", rec))
    out += _synthetic_records(campaign)
    names = [r.name for r in out]
    duplicated = sorted({n for n in names if names.count(n) > 1})
    if duplicated:
        raise UserInputError(f"{campaign.origin}: two records are named {duplicated[0]!r}")
    return out


def record_intensity(record: Record, measure: str, period_s: float | None = None) -> float:
    """The unscaled record's intensity in g: PGA, or Sa(T1, 5 %) by Nigam–Jennings."""
    if measure == "pga_g":
        value = record.pga_g
    else:
        from fragility.records.spectra import calc_psa

        value = calc_psa(record.acc_mps2, record.dt_s, period_s, SA_DAMPING) / G_MPS2
    if not value > 0:
        raise UserInputError(f"record {record.name}: its {measure} is zero, it cannot be scaled")
    return float(value)


def _input_groups(campaign: Campaign, records: list[CampaignRecord]) -> list[tuple]:
    """(record, its unscaled IM, level, irregularity sample, speed) of every input group, in order."""
    im = campaign.intensity
    groups = []
    for rec in records:
        rec_im = record_intensity(rec.record, im.measure, im.period_s)
        for level in im.levels:
            for i_irr in range(campaign.track.realizations):
                for speed in campaign.vehicle.speeds_kmh:
                    groups.append((rec, rec_im, level, i_irr, speed))
    return groups


def build_case_table(campaign: Campaign, records: list[CampaignRecord] | None = None) -> pd.DataFrame:
    """One row per case (see the module docstring), sorted pair by pair and group by group, with
    batch ids: a batch holds whole input groups of one profile pair."""
    records = load_records(campaign) if records is None else records
    seeds = irregularity_seeds(campaign.master_seed, campaign.track.realizations)
    models = list(campaign.models)
    groups = _input_groups(campaign, records)
    groups_per_batch = campaign.batch_size // len(models)
    batches_per_pair = -(-len(groups) // groups_per_batch)
    rows = []
    for i_pair, pair in enumerate(campaign.profiles):
        for group_id, (rec, rec_im, level, i_irr, speed) in enumerate(groups):
            for model in models:
                rows.append({
                    "case_id": len(rows),
                    "batch_id": i_pair * batches_per_pair + group_id // groups_per_batch,
                    "model": model,
                    "record": rec.name,
                    "im_name": campaign.intensity.measure,
                    "im": float(level),
                    "scale_factor": float(level) / rec_im,
                    "irregularity_sample": i_irr,
                    "irregularity_seed": int(seeds[i_irr]),
                    "speed_kmh": float(speed),
                    "duration_s": float(campaign.duration_s),
                    "wheel_profile": pair.wheel.name,
                    "rail_profile": pair.rail.name,
                    "group_id": group_id,
                    "record_spec": rec.spec,
                    "record_im": rec_im,
                    "wheel_profile_spec": pair.wheel.spec,
                    "rail_profile_spec": pair.rail.spec,
                })
    table = pd.DataFrame(rows, columns=list(CASE_COLUMNS))
    return table.astype({"case_id": "int64", "batch_id": "int64", "model": "int64", "irregularity_sample": "int64",
                         "irregularity_seed": "int64", "group_id": "int64"})


def batch_ids(cases: pd.DataFrame) -> list[int]:
    """The batch ids of a case table, ascending."""
    return sorted(int(b) for b in cases["batch_id"].unique())
