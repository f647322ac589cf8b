"""A standing train: the transient tangential law of kernels.tangential (docs/physics.md §7.5)
against closed forms, and the simulator at speed 0."""

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import taichi as ti

from fragility.units import G_MPS2
from kernels import creep_law, tangential

#: a loaded tread patch (docs/physics.md §7.2, sanity numbers: N = 70 kN, a/b = 0.61)
A, F11, F22, F23, F33 = 5.13e-3, 1.34e7, 1.09e7, 2.39e4, 2.47e2
MU = 0.3
DT = 1e-4
V_SPIN = 10.0


@ti.kernel
def _block_on_plane(alpha: ti.f64, mass: ti.f64, V: ti.f64, n_steps: ti.i32, out: ti.types.ndarray(dtype=ti.f64,
                                                                                                    ndim=2)):
    """A point mass on a plane tilted by alpha, held only by the law: symplectic Euler,
    m dv/dt = m g sin(alpha) + F_t, the slip velocity being the block's own velocity."""
    for _ in range(1):
        g = out[0, 0]
        N = mass * g * ti.cos(alpha)
        y = 0.0
        v = 0.0
        ux = 0.0
        uy = 0.0
        for n in range(n_steps):
            ux, uy, fx, fy, mz = tangential.transient_patch(ux, uy, 0.0, v, 0.0, V, N, MU,
                                                            creep_law.kalker_law(A, F11, F22, F23, F33), V_SPIN, DT)
            v += DT * (g * ti.sin(alpha) + fy / mass)
            y += DT * v
            out[n, 1] = y
            out[n, 2] = v
            out[n, 3] = fy


def block(alpha, mass=1000.0, V=0.0, t_end=1.0):
    n = int(round(t_end / DT))
    out = np.zeros((n, 4))
    out[0, 0] = G_MPS2
    _block_on_plane(alpha, mass, V, n, out)
    return out[:, 1], out[:, 2], out[:, 3]


@pytest.mark.parametrize("tan_alpha", [0.1, 0.25, 0.29])
def test_block_below_the_friction_angle_sticks(taichi_ready, tan_alpha):
    """Coulomb: a block on a plane with tan(alpha) < mu does not slide. Closed form of the stuck
    state: the law's spring carries m g sin(alpha), so the block rests at the elastic shift
    y = m g sin(alpha) / k_y (k_y = f22 / L, L = 8 a / (3 pi)), at most the full-slip displacement
    3 mu N / k_y; its velocity decays to zero (it does not creep like a viscous law)."""
    alpha = np.arctan(tan_alpha)
    y, v, fy = block(alpha)
    k = F22 / (creep_law.RELAXATION_PER_SEMI_AXIS * A)
    N = 1000.0 * G_MPS2 * np.cos(alpha)
    # bounded: micrometres (set down unstrained, the undamped contact spring overshoots and may slip
    # a few full-slip displacements 3 mu N / k_y in the first cycles), not the centimetres of sliding
    assert np.abs(y).max() < 10.0 * 3.0 * MU * N / k
    late = slice(len(y) // 2, None)
    # then it oscillates about a fixed rest position and does not drift (a viscous law would creep)
    n = len(y)
    assert abs(y[n // 2: 3 * n // 4].mean() - y[3 * n // 4:].mean()) < 0.01 * 3.0 * MU * N / k
    assert np.abs(v[late]).max() < 5e-3            # sliding at tan(alpha) = 0.32 reaches 0.2 m/s
    # the holding force, time-averaged over the second half, is the downhill gravity force
    assert fy[late].mean() == pytest.approx(-1000.0 * G_MPS2 * np.sin(alpha), rel=1e-2)


@pytest.mark.parametrize("tan_alpha", [0.32, 0.4, 0.6])
def test_block_above_the_friction_angle_slides_at_coulomb_acceleration(taichi_ready, tan_alpha):
    """Coulomb: for tan(alpha) > mu the block slides with a = g (sin(alpha) - mu cos(alpha))
    (the force is exactly mu N once the shift sits at the full-slip displacement)."""
    alpha = np.arctan(tan_alpha)
    y, v, _ = block(alpha)
    a_closed = G_MPS2 * (np.sin(alpha) - MU * np.cos(alpha))
    n = len(v)
    a_sim = (v[-1] - v[n // 2]) / ((n - 1 - n // 2) * DT)
    assert a_sim == pytest.approx(a_closed, rel=1e-3)
    assert v[-1] > 0.9 * a_closed * 1.0


@pytest.mark.parametrize("V", [3.0, 83.3])
def test_steady_rolling_gives_kalker_linear_creep(taichi_ready, V):
    """At a slow and at the 300 km/h running speed the law's steady state for a constant slip
    velocity is Kalker's linear law (docs/physics.md §7.2): u -> L dv / V, F_y -> -f22 dv / V
    (here far from saturation: SHE departs by its own cubic, applied to both alike)."""
    dv = 1e-4 * V / 3.0
    N = 70e3
    out = np.zeros(1)
    _steady_kernel(V, dv, N, out)
    fy = out[0]
    lin = -F22 * dv / V
    assert fy == pytest.approx(lin * _she(abs(lin), MU * N), rel=1e-9)


@ti.kernel
def _steady_kernel(V: ti.f64, dv: ti.f64, N: ti.f64, out: ti.types.ndarray(dtype=ti.f64, ndim=1)):
    for _ in range(1):
        ux = 0.0
        uy = 0.0
        fy = 0.0
        for n in range(20000):
            ux, uy, fx, fy, mz = tangential.transient_patch(ux, uy, 0.0, dv, 0.0, V, N, MU,
                                                            creep_law.kalker_law(A, F11, F22, F23, F33), V_SPIN, DT)
        out[0] = fy


def _she(f, mu_n):
    """Shen–Hedrick–Elkins ratio, saturated over linear force (docs/physics.md §7.3)."""
    b = f / mu_n
    return (b - b * b / 3 + b**3 / 27) * mu_n / f if b <= 3 else mu_n / f


def test_wheelset_on_a_shaken_rail_at_speed_0_follows_the_rail(taichi_ready):
    """A standing car on a track shaken laterally below the friction limit (10 Hz, 0.5 mm, three
    tapered cycles: peak 0.2 g < mu g) is carried by friction: every wheelset follows its rails
    (the sliding alternative, as with Kalker's creep at V = 0, leaves the wheelset behind by about
    the amplitude, 0.56 mm). Closed form: rigid following, relative displacement 0, up to the
    contact's elastic shift and the rail head's roll (tens of micrometres)."""
    from fragility.campaign.simulation import SimulationSettings, run_cases
    from fragility.records.io import write_at2
    from fragility.records.sine import sine_record

    amp, f, cycles = 0.5e-3, 10.0, 3.0
    with tempfile.TemporaryDirectory() as tmp:
        path = write_at2(sine_record(f, amp, cycles=cycles, tail_s=0.0), Path(tmp) / "sine.AT2", units="m/s2")
        cases = pd.DataFrame({"case_id": [0], "model": [4], "record": [str(path)], "scale_factor": [1.0],
                              "irregularity_seed": [-1], "speed_kmh": [0.0], "duration_s": [cycles / f]})
        res = run_cases(cases, SimulationSettings(), history_case_ids=[0])
    h = res.histories[0]
    rel = h[[f"y_rel_ws{k}" for k in range(1, 5)]].to_numpy()
    assert np.abs(rel).max() < 0.15 * amp
    row = res.table.iloc[0]
    assert not row["derailed"] and not row["diverged"]
    assert row["max_qp"] < MU          # below the friction limit: nothing slid


def test_creep_force_does_not_chatter_at_200_kmh(taichi_ready):
    """Kalker's quasi-static creep, a damper f22 / V integrated explicitly against the light rail
    nodes, flipped the lateral wheel force every step below about 250 km/h (measured at 200 km/h
    under El Centro 0.3 g: the step-to-step change of F_y reversed sign at every step, 18 kN each).
    The law with a relaxation length has a finite stiffness: a physical force that varies over
    many steps reverses its step-to-step change at a small fraction of the steps."""
    from fragility.campaign.simulation import SimulationSettings, run_cases
    from fragility.records.io import load_record

    scale = 0.3 / load_record("elcentro_1940_ns").pga_g
    cases = pd.DataFrame({"case_id": [0], "model": [4], "record": ["elcentro_1940_ns"], "scale_factor": [scale],
                          "irregularity_seed": [3], "speed_kmh": [200.0], "duration_s": [0.3]})
    res = run_cases(cases, SimulationSettings(), history_case_ids=[0], history_decimation=1)
    d = np.diff(res.histories[0]["fy_w1l"].to_numpy())
    reversals = np.mean(np.sign(d[1:]) != np.sign(d[:-1]))
    assert reversals < 0.3
    assert np.median(np.abs(d)) < 100.0        # newtons per step, against 18 kN of chatter
