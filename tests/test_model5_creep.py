"""Model 5's creep law in the batch kernel: FASTSIM's linear theory on the Kik–Piotrowski strips
(kernels.creep_law.strip_law, docs/physics.md §13), and the transient law that carries it
(kernels.tangential).

Independent references: on an ellipse, Kalker's coefficients (Kalker 1982: the flexibilities are
built so that FASTSIM reproduces G ab C11, G ab C22, G (ab)^1.5 C23) and the closed-form
integrals of FASTSIM's linear tractions; on asymmetric patches, and on the patches of the static
states, the NumPy FASTSIM (kernels.kik_piotrowski.fastsim, a cell-by-cell traction march) at
creepages far below slip.
"""

import math

import numpy as np
import pytest

pytest.importorskip("taichi")

import taichi as ti  # noqa: E402

from _model5_states import placed_states  # noqa: E402
from kernels import contact, creep_law, hertz, kik_piotrowski as kp, profiles, tangential  # noqa: E402
from kernels.contact_tables import C, CREEP_LAW_FIELDS, Assembly, build_tables  # noqa: E402

ASM = Assembly()
G = ASM.young_Pa / (2.0 * (1.0 + ASM.poisson))
#: creepage far below slip (FASTSIM's traction march stays linear: the bound mu p is never reached)
TINY = 1e-7


@ti.kernel
def _strip_law(sums: ti.types.ndarray(dtype=ti.f64, ndim=1), flex: ti.types.ndarray(dtype=ti.f64, ndim=1),
               out: ti.types.ndarray(dtype=ti.f64, ndim=1)):
    for _ in range(1):
        L1, L2, L3 = creep_law.flexibilities(flex[0], flex[1], flex[2], flex[3], flex[4], flex[5])
        law = creep_law.strip_law(L1, L2, L3, sums[0], sums[1], sums[2], sums[3], sums[4])
        for q in ti.static(range(creep_law.N_LAW)):
            out[q] = law[q]


def strip_law(y, a, ds, a_e, b_e):
    """The Taichi law of strips (y, a, width ds), flexibilities on the ellipse (a_e, b_e)."""
    c11, c22, c23, _ = (float(v) for v in hertz.lookup_kalker(hertz.build_kalker_table(ASM.poisson), a_e / b_e))
    sums = np.array([np.sum(a * ds), np.sum(a**2 * ds), np.sum(a**3 * ds), np.sum(a**2 * y * ds),
                     np.sum(a**2 * y**2 * ds)])
    out = np.zeros(creep_law.N_LAW)
    _strip_law(sums, np.array([G, a_e, b_e, c11, c22, c23]), out)
    return dict(zip(CREEP_LAW_FIELDS, out)), kp.flexibilities(a_e, b_e, G, c11, c22, c23), (c11, c22, c23)


def ellipse_strips(a, b, n=4000):
    y = -b + (np.arange(n) + 0.5) * (2.0 * b / n)
    return y, a * np.sqrt(1.0 - (y / b) ** 2), 2.0 * b / n


@pytest.mark.parametrize("a, b", [(5.13e-3, 8.4e-3), (6e-3, 4e-3), (2.0e-3, 1.5e-2)])
def test_strip_law_on_an_ellipse_is_kalkers(taichi_ready, a, b):
    """Kalker 1982: FASTSIM's flexibilities L1 = 8a/(3G C11), L2 = 8a/(3G C22), L3 = pi a sqrt(a/b) /
    (4G C23) make its linear forces on the ellipse G ab C11, G ab C22 and G (ab)^1.5 C23; the
    closed-form integrals of its tractions give the rest: spin moment 8 a^2 b^3 / (15 L3), moment
    of lateral creep 3 pi G a^2 b C22 / 32, no coupling of the symmetric patch (f13 = f31 = 0), and
    the relaxation length 8a / (3 pi) of the Hertz patches' law (kernels.tangential)."""
    y, s, ds = ellipse_strips(a, b)
    law, (L1, L2, L3), (c11, c22, c23) = strip_law(y, s, ds, a, b)
    rel = 2e-6
    assert law["creep_f11"] == pytest.approx(G * a * b * c11, rel=rel)
    assert law["creep_f22"] == pytest.approx(G * a * b * c22, rel=rel)
    assert law["creep_f23"] == pytest.approx(G * (a * b) ** 1.5 * c23, rel=1e-5)
    assert law["creep_f33"] == pytest.approx(8.0 * a * a * b**3 / (15.0 * L3), rel=rel)
    assert law["creep_f32"] == pytest.approx(3.0 * math.pi * G * a * a * b * c22 / 32.0, rel=1e-5)
    assert abs(law["creep_f13"]) < 1e-12 * law["creep_f11"] * b
    assert abs(law["creep_f31"]) < 1e-12 * law["creep_f11"] * b
    assert law["relaxation_length"] == pytest.approx(creep_law.RELAXATION_PER_SEMI_AXIS * a, rel=rel)


def fastsim_law(y, a, ds, L):
    """The linear law by the NumPy FASTSIM: one pure creepage at a time, far below slip (each with
    its own flexibility, as Kalker's weighted L reduces to for a pure creepage)."""
    force = np.full_like(a, 1e9)                       # a bound mu p far above the tractions
    lon = kp.fastsim(y, a, ds, force, (TINY, 0.0, 0.0), 0.3, L[0])
    lat = kp.fastsim(y, a, ds, force, (0.0, TINY, 0.0), 0.3, L[1])
    spin = kp.fastsim(y, a, ds, force, (0.0, 0.0, TINY), 0.3, L[2])
    assert lon["slip_share"] == lat["slip_share"] == spin["slip_share"] == 0.0
    return {"creep_f11": -lon["fx"] / TINY, "creep_f31": lon["mz"] / TINY, "creep_f22": -lat["fy"] / TINY,
            "creep_f32": lat["mz"] / TINY, "creep_f13": spin["fx"] / TINY, "creep_f23": -spin["fy"] / TINY,
            "creep_f33": -spin["mz"] / TINY, "lon_fy": lon["fy"], "lat_fx": lat["fx"]}


@pytest.mark.parametrize("shape", ["lopsided", "two lobes"])
def test_strip_law_equals_the_numpy_fastsim_on_asymmetric_patches(taichi_ready, shape):
    """A second implementation: kernels.kik_piotrowski.fastsim marches the tractions cell by cell
    along each strip (80 cells); at creepages far below slip its forces are the law's, every
    coupling of an asymmetric patch included (f13: spin into F_x, f31: longitudinal creep into M_z),
    within 1e-3 (the march's cells)."""
    n = 120
    y = -6e-3 + (np.arange(n) + 0.5) * (16e-3 / n)
    u = (y + 6e-3) / 16e-3
    if shape == "lopsided":
        a = 4e-3 * np.sqrt(u) * (1.0 - u) ** 1.5 * 3.0
    else:
        a = 3e-3 * (np.abs(np.sin(2.0 * math.pi * u)) + 0.1)
    ds = 16e-3 / n
    law, L, _ = strip_law(y, a, ds, 4e-3, 8e-3)
    ref = fastsim_law(y, a, ds, L)
    for name in CREEP_LAW_FIELDS[:-1]:
        assert law[name] == pytest.approx(ref[name], rel=1e-3), name
    assert abs(law["creep_f13"]) > 0.05 * law["creep_f11"] * 1e-3      # the patch is asymmetric
    assert abs(ref["lon_fy"]) < 1e-9 * law["creep_f11"] * TINY
    assert abs(ref["lat_fx"]) < 1e-9 * law["creep_f22"] * TINY


#: static states of the left wheel (y m, roll rad, depth below first touch m), as tests/test_model5_batch.py
STATES = {"tread 0": (0.0, 0.0, 0.083e-3), "tread 6": (6e-3, 2e-3, 0.1e-3),
          "throat+root 9.1": (9.1e-3, 5e-4, 0.1e-3), "flange 10": (10e-3, 5.24e-3, 0.2e-3)}


@pytest.fixture(scope="module")
def patches():
    """The NumPy reference patches (0.05 mm samples) and the Taichi kernel's Model 5 contacts."""
    wheel, rail = profiles.lma_wheel(), profiles.chn60_rail()
    fine = build_tables(wheel, rail, ASM, wheel_step_mm=kp.WHEEL_STEP_MM)
    states = placed_states(fine, STATES)
    return [kp.wheel_patches(fine, st, 0) for st in states], contact.solve_static(build_tables(wheel, rail, ASM),
                                                                                  states, 5)


@pytest.mark.parametrize("i, name", list(enumerate(STATES)))
def test_kernel_law_of_static_patches_against_the_numpy_fastsim(taichi_ready, patches, i, name):
    """The whole path (strip sums in the walk, the shift to the load-weighted point, the sign of
    t2, the equivalent ellipse's flexibilities): the law the kernel writes for each static patch
    against the NumPy FASTSIM on the reference patch (its 0.05 mm strips, the same ellipse as
    fragility contact --model 5). Measured: within 0.1 % on the tread and the merged throat/root
    patch (couplings within 0.2 %); on the 1.6 mm flange patch at 10 mm, where the kernel's
    0.2 mm samples lie 0.6 mm apart along the 70 deg flank, f11, f22, f23, f32 within 1.1 %, the
    couplings within 2.5 %, and f33 (a^2 b^3) 6 % above (the kernel's patch is 0.8 % wider and its
    equivalent ellipse 1.6 % longer). Asserted: 3 %, f33 8 %, the couplings within 3 % of f11
    times the half-width."""
    ref_patches, m5 = patches
    (p,) = ref_patches[i]
    c = m5["contacts"][i, 0, 0]
    law = {name: c[C[name]] for name in CREEP_LAW_FIELDS}
    b_e = 0.5 * p["ds"] * p["s"].size
    a_e = float(np.sum(2.0 * p["a"] * p["ds"])) / (math.pi * b_e)
    c11, c22, c23, _ = (float(v) for v in hertz.lookup_kalker(hertz.build_kalker_table(ASM.poisson), a_e / b_e))
    ref = fastsim_law(p["s"] - p["ref_s"], p["a"], p["ds"], kp.flexibilities(a_e, b_e, G, c11, c22, c23))
    for q in ("creep_f11", "creep_f22", "creep_f23", "creep_f32"):
        assert law[q] == pytest.approx(ref[q], rel=0.03), (name, q)
    assert law["creep_f33"] == pytest.approx(ref["creep_f33"], rel=0.08), name
    for q in ("creep_f13", "creep_f31"):
        assert abs(law[q] - ref[q]) < 0.03 * ref["creep_f11"] * b_e, (name, q)
    assert law["relaxation_length"] == pytest.approx(np.sum(p["a"] ** 2) / np.sum(p["a"]), rel=0.03)


@ti.kernel
def _steady(law_in: ti.types.ndarray(dtype=ti.f64, ndim=1), dv: ti.types.ndarray(dtype=ti.f64, ndim=1),
            out: ti.types.ndarray(dtype=ti.f64, ndim=1)):
    for _ in range(1):
        law = ti.Vector([law_in[q] for q in ti.static(range(creep_law.N_LAW))])
        ux = 0.0
        uy = 0.0
        fx = 0.0
        fy = 0.0
        mz = 0.0
        for n in range(4000):
            ux, uy, fx, fy, mz = tangential.transient_patch(ux, uy, dv[0], dv[1], dv[2], dv[3], dv[4], 0.3, law,
                                                            10.0, 1e-4)
        out[0] = fx
        out[1] = fy
        out[2] = mz


def test_transient_law_settles_on_the_strip_law(taichi_ready):
    """In steady rolling the transient law (du/dt = dv - (V/L) u, F = -k u plus the spin terms)
    settles on the patch's linear law, F = law(xi), xi = dv / V, scaled by Shen-Hedrick-Elkins:
    the closed form of the relaxation equation's fixed point u = L dv / V, on a law with every
    coupling non-zero (an asymmetric Model 5 patch)."""
    law = np.array([1.2e7, 1.0e7, 2.0e4, 3.0e2, 1.5e4, 4.0e3, 1.1e4, 2.2e-3])
    V = 80.0
    N = 8.0e4
    xi = np.array([2e-4, -3e-4, 0.05])
    out = np.zeros(3)
    _steady(law, np.array([xi[0] * V, xi[1] * V, xi[2], V, N]), out)
    fx = -law[0] * xi[0] + law[4] * xi[2]
    fy = -law[1] * xi[1] - law[2] * xi[2]
    mz = law[5] * xi[0] + law[6] * xi[1] - law[3] * xi[2]
    beta = math.hypot(fx, fy) / (0.3 * N)
    eps = 1.0 - beta / 3.0 + beta * beta / 27.0                # SHE below saturation (docs/physics.md §7.3)
    assert beta < 3.0
    np.testing.assert_allclose(out, np.array([fx, fy, mz]) * eps, rtol=1e-9)
