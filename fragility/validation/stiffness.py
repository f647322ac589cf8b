"""Static contact stiffness K at the seed's reference contacts (seed §4.1, §4.2.1, Figs. 13c, 17a,b).

A wheelset carrying the car's static wheel load (``fragility/data/vehicle_crh2.json``) at a lateral shift that puts the
left wheel's contact on the segment pair the seed names: y = 0 (1:40 tread on the R300 crown),
4 mm (R450 tread arc on R300), 9.2 mm (R14 flange root on the R13 gauge corner; contact angle about
30°). Solved by :func:`fragility.profiles.static_contact.solve_contact`, once with signed curvatures
(concave wheel arcs, docs/physics.md 'Read first') and once with the seed's reading (all convex).
"""

from __future__ import annotations

from fragility.validation.comparison import compare
from fragility.validation.seed_values import STIFFNESS

#: (seed entry index, model, lateral shift mm) of each reference contact
REFERENCE_CONTACTS = ((0, 1, 0.0), (1, 4, 0.0), (2, 4, 4.0), (3, 4, 9.2))

SIGN_SLIP = ("The seed reads the concave LMA wheel arcs (R450 tread, R14 flange root) as convex; with signed "
             "curvatures Hertz gives {computed:.3g} here, and the seed's reading (computed separately, next row) "
             "reproduces the seed's {seed:.3g} — a sign slip in the seed (docs/physics.md 'Read first').")


def static_stiffness(model: int, y_mm: float, seed_signs: bool = False) -> dict:
    """K (N/m^1.5) and the segment pair of the left wheel's contact at lateral shift ``y_mm``."""
    from fragility.campaign.params import load_model_params
    from fragility.profiles.static_contact import ContactRequest, solve_contact

    params = load_model_params("crh2", "crts2")
    res = solve_contact(ContactRequest(model=model, y_mm=y_mm, load_kN=params.wheel_load_N / 1e3,
                                       nominal_radius_m=params.vehicle["nominal_radius_m"], speed_kmh=300.0,
                                       seed_curvature_signs=seed_signs))
    c = max(res["wheels"]["left"], key=lambda c: c["normal_force_N"])
    return {"k": c["k_N_per_m1.5"], "wheel_segment": c["wheel_segment"], "rail_segment": c["rail_segment"],
            "contact_angle_deg": c["contact_angle_deg"]}


def stiffness_rows(models=(1, 2, 3, 4)) -> list:
    """Comparison rows of the static K values (signed curvatures and, where it matters, seed signs), for the
    reference contacts of the models among ``models``."""
    rows = []
    for i_seed, model, y_mm in REFERENCE_CONTACTS:
        if model not in models:
            continue
        name, seed, unit, where = STIFFNESS[i_seed]
        got = static_stiffness(model, y_mm)
        label = f"{name} [static, y = {y_mm:g} mm: {got['wheel_segment']} on {got['rail_segment']}]"
        why = (SIGN_SLIP.format(computed=got["k"], seed=seed) if model == 4 and y_mm > 0 else
               "The empirical formula (seed Eq. 7) at this rolling radius; see the note on the radius.")
        note = ("Empirical K = G^-1.5, G = 3.86e-8 R^-0.115 (seed Eq. 7) at R ≈ 0.43 m gives 1.14e11; the seed's "
                "1.152e11 corresponds to R = 0.46 m (docs/physics.md §6.3)." if model == 1 else "")
        rows.append(compare("stiffness", label, got["k"], seed, unit, where, why_gap=why, note=note))
        if model == 4 and y_mm > 0:
            alt = static_stiffness(model, y_mm, seed_signs=True)
            rows.append(compare("stiffness", f"{name} [static, seed's convex reading of the wheel arc]", alt["k"], seed,
                                unit, where, why_gap="The seed's curvature reading does not reproduce its own value "
                                "here; the profiles or the contact point differ.",
                                note="Reproduces the seed: its value rests on reading the concave wheel arc as convex."))
    return rows
