"""One short batch (Models 1-4, El Centro NS at 0.3 g, 300 km/h) on one Taichi backend, written as JSON.

Run by tests/test_cuda.py in a fresh process per backend (Taichi cannot switch arch in one):

    python tests/_arch_case.py cpu|cuda OUT.json

OUT.json: the peaks table (column -> list) and every case's time histories (channel -> list),
floats written exactly (JSON keeps the shortest repr that round-trips a float64).
"""

import json
import sys

DURATION_S = 0.02


def main(arch: str, out_path: str) -> int:
    import pandas as pd

    from fragility.records.io import load_record
    from fragility.campaign.simulation import SimulationSettings, run_cases

    scale = 0.3 / load_record("elcentro_1940_ns").pga_g
    cases = pd.DataFrame({"case_id": range(4), "model": [1, 2, 3, 4], "record": ["elcentro_1940_ns"] * 4,
                          "scale_factor": [scale] * 4, "irregularity_seed": [3] * 4, "speed_kmh": [300.0] * 4,
                          "duration_s": [DURATION_S] * 4})
    res = run_cases(cases, SimulationSettings(arch=arch), history_case_ids=[0, 1, 2, 3], history_decimation=5)
    out = {"table": res.table.astype({c: float for c in res.table.columns}).to_dict("list"),
           "histories": {str(k): h.to_dict("list") for k, h in res.histories.items()}}
    with open(out_path, "w", encoding="utf-8") as fh:
        json.dump(out, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
