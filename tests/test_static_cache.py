"""The on-disk cache of static states (fragility/campaign/static_cache.py): a cached start equals a
recomputed one bit for bit, and a change of parameters is a different key."""

import numpy as np
import pandas as pd


def _case():
    return pd.DataFrame({"case_id": [0, 1], "model": [1, 4], "record": ["elcentro_1940_ns"] * 2,
                         "scale_factor": [1.0] * 2, "irregularity_seed": [3] * 2, "speed_kmh": [300.0] * 2,
                         "duration_s": [0.003] * 2})


def test_cached_static_states_reproduce_the_computed_ones(tmp_path, monkeypatch):
    import fragility.campaign.simulation as sim
    from fragility.campaign import static_cache
    from kernels import statics

    monkeypatch.setenv(static_cache.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(sim, "_CACHE", {})
    first = sim.run_cases(_case())
    assert any(p.name.startswith("static_") for p in tmp_path.iterdir())
    assert any(p.name.startswith("spin_") for p in tmp_path.iterdir())

    def refuse(*_a, **_k):
        raise AssertionError("static state recomputed although it is cached")

    monkeypatch.setattr(sim, "_CACHE", {})
    monkeypatch.setattr(statics, "static_state", refuse)
    monkeypatch.setattr(sim, "centred_rolling_radius", refuse)
    second = sim.run_cases(_case())
    for m in (1, 4):
        for field in ("u", "z0", "roll0"):
            np.testing.assert_array_equal(first.static[m][field], second.static[m][field])
    pd.testing.assert_frame_equal(first.table, second.table)


def test_cache_key_follows_every_input():
    from fragility.campaign import static_cache

    a = np.arange(5.0)
    b = a.copy()
    b[2] += 1e-12
    assert static_cache.key(a) == static_cache.key(a.copy())
    assert static_cache.key(a) != static_cache.key(b)
    assert static_cache.key(a, label="x") != static_cache.key(a, label="y")
