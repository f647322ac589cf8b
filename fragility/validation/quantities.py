"""Every compared quantity of ``fragility validate``: computed from the runs, set beside the seed.

:func:`compared_quantities` returns the :class:`~fragility.validation.comparison.Comparison` rows
(static stiffness, simulated stiffness, flange region of Models 2 and 3, Δ ranges, Table 3,
verdicts, findings, Nishimura cases) and the per-sample details the report prints. Each gap over
20 % carries a sentence saying why; the sentences that depend on the run quote its numbers.

The seed rows see the seed's Models 1–4 only (:func:`seed_view`; Model 5, which the seed does not
have, is compared in :mod:`fragility.validation.model5_rows`). A row about a model that was not run
(``fragility validate --models``) is left out.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fragility.validation import flange_replay, metrics
from fragility.validation import seed_values as sv
from fragility.validation.comparison import compare
from fragility.validation.runs import case_ids

SAMPLE_NOTE = ("The seed shows one irregularity sample of its own; here the value is over {n} samples of the "
               "TB/T 3352-2014 spectrum, so a sample-to-sample spread of this size is expected.")


def _median(values) -> float:
    return float(np.median(values)) if len(values) else float("nan")


def seed_view(runs):
    """``runs`` with the seed's Models 1–4 only (histories shared): what every seed row is computed from."""
    return dataclasses.replace(runs, table=runs.table[runs.table["model"].isin(sv.VERDICTS)].reset_index(drop=True))


def models_run(runs) -> set:
    """The models of cases a and b (``fragility validate --models``)."""
    t = runs.table
    return set(t.loc[t["group"].isin(["a", "b"]), "model"].astype(int))


def _keep(rows_by_models, runs) -> list:
    """The rows whose models were all run: ``rows_by_models`` holds (models, row or a function making it)."""
    run = models_run(runs)
    return [row() if callable(row) else row for needed, row in rows_by_models if set(needed) <= run]


def simulated_stiffness_rows(runs) -> list:
    t, h = runs.table, runs.histories
    k1 = metrics.active_stiffness(h, case_ids(t, "a", 1), 1, wheels=("w1l",))
    k4 = metrics.active_stiffness(h, case_ids(t, "a", 4), 1, wheels=("w1l",))
    k4f = metrics.active_stiffness(h, case_ids(t, "b", 4), 2)
    n_f = len(k4f)
    return _keep([
        ((1,), compare("stiffness (simulated)", "K tread, Model 1, ordinary running, WS1 left (median)", _median(k1), 11.52e10,
                "N/m^1.5", "§4.1, Fig. 13c",
                note="Empirical K at the simulated rolling radius (R ≈ 0.43 m); the seed's 11.52e10 implies "
                     "R ≈ 0.46 m in seed Eq. 7.")),
        ((4,), compare("stiffness (simulated)", "K tread, Model 4, ordinary running, WS1 left (median)", _median(k4), 9.20e10,
                "N/m^1.5", "§4.1, Fig. 13c",
                why_gap="The tread contact moves between the 1:40 line (9.1e10) and the R450 arc (1.20e11 with "
                        "signed curvature), K following the patch-averaged curvature between them; the median "
                        "weighs how long it sits on each.",
                note="The contact stays mostly on the 1:40 line on the R300 crown, as in the seed.")),
        ((4,), compare("stiffness (simulated)", "K flange region, Model 4, El Centro (median while in contact)",
                _median(k4f) if n_f else None, 5.13e10, "N/m^1.5", "§4.2.1, Fig. 17b",
                why_gap="Signed curvatures (concave R14 root on the convex R13 corner) give 8.1–8.6e10 at a 30° "
                        "contact angle; the seed's 5.13e10 comes from reading the R14 arc as convex "
                        "(docs/physics.md 'Read first'). Part of the flange-region contacts here lie on the R90 throat "
                        "against R80 (about 1.14e11).",
                note="" if n_f else "No flange-region contact under Model 4 in this run.")),
    ], runs)


def flange_region_rows(runs) -> list:
    t, h = runs.table, runs.histories
    m2 = metrics.flange_region_maxima(h, case_ids(t, "b", 2))
    m3 = metrics.flange_region_maxima(h, case_ids(t, "b", 3))
    def ratio(a, b):
        return a / b if b > 0 else None

    geom = ("In the seed the Model 2 flange contact is hard ({seed_fn:.0f} kN); here the flange-region contacts reach "
            "{fn:.0f} kN at contact angles of about 10–35° (R90 throat, lower R14 root), where the vertical and normal "
            "compressions differ by 1/cos²θ ≤ 1.5 (seed Eqs. 3–4); the seed's ratio 2.24 corresponds to θ ≈ 48°.")
    why = geom.format(seed_fn=sv.FLANGE_REGION["fn_m2_kN"], fn=m2["fn_kN"])
    w = sv.FLANGE_REGION_WHERE
    seed = sv.FLANGE_REGION
    rows = []
    for key, symbol, unit, seed_key in (("delta_mm", "δ", "mm", "delta"), ("fn_kN", "F_N", "kN", "fn")):
        for model, m in ((2, m2), (3, m3)):
            rows.append(((model,), compare("flange region", f"max {symbol} flange region, Model {model}", m[key],
                                           seed[f"{seed_key}_m{model}_{unit}"], unit, w, why_gap=why)))
        rows.append(((2, 3), compare("flange region", f"{symbol} ratio Model 2 / Model 3", ratio(m2[key], m3[key]),
                                     seed[f"{seed_key}_ratio"], "-", w, why_gap=why)))
    return _keep(rows, runs)


def flange_region_per_sample(runs, models=(1, 2, 3, 4, 5)) -> list:
    """Case b's flange-region maxima (δ mm, F_N kN) per irregularity sample and model run."""
    t, h = runs.table, runs.histories
    per_sample = []
    for seed in sorted(t.loc[t["group"] == "b", "irregularity_seed"].unique()):
        row = {"irregularity_seed": int(seed)}
        for m in models:
            ids = list(t.loc[(t["group"] == "b") & (t["model"] == m) & (t["irregularity_seed"] == seed), "case_id"])
            if ids:
                mx = metrics.flange_region_maxima(h, ids)
                row[f"delta_mm_m{m}"], row[f"fn_kN_m{m}"] = mx["delta_mm"], mx["fn_kN"]
        per_sample.append(row)
    return per_sample


def _pair(key: str) -> tuple[int, int]:
    """"Delta23" -> (2, 3)."""
    return int(key[-2]), int(key[-1])


def delta_range_rows(runs) -> tuple[list, dict]:
    b = runs.table[runs.table["group"] == "b"]
    run = models_run(runs)
    got = metrics.delta_ranges(b, pairs=tuple(_pair(k) for k in sv.DELTA_RANGES if set(_pair(k)) <= run))
    n = b["irregularity_seed"].nunique()
    spike = _model4_spike(runs)
    reasons = {
        "Delta12": ("Models 1 and 2 coincide here: no wheel ever has two contacts at once (max_contacts = 1), so the "
                    "multi-point search of Model 2 finds the same single patch as Model 1 (see the findings)."
                    if _single_contacts(runs) else
                    "Two-point contacts are rarer and shorter here than in the seed's sample (Fig. 15)."),
        "Delta23": "Vertical and normal compression differ only in the flange region, which is reached briefly and at "
                   "moderate contact angles here; the seed's Model 2 runs into hard flange contact (ΣQ 251 kN).",
        "Delta34": (("Model 4's peak vertical forces are single-step spikes (" + spike + "), so Δ34 on Fz is large and "
                     "negative; ") if spike else "") + "on Fy it reflects the 9.1e10 vs 1.14e11 tread stiffness and "
                   "the flange-root K of Model 4 against the empirical K of Model 3.",
    }
    rows = []
    for key, (lo_s, hi_s) in sv.DELTA_RANGES.items():
        if not set(_pair(key)) <= run:
            continue
        lo, hi = got.get(key, (None, None))
        why = reasons[key] + " " + SAMPLE_NOTE.format(n=n)
        rows.append(compare("Δ ranges", f"{key} min (max Fz, Fy of all wheels)", lo, lo_s, "-", sv.DELTA_RANGES_WHERE,
                            why_gap=why))
        rows.append(compare("Δ ranges", f"{key} max (max Fz, Fy of all wheels)", hi, hi_s, "-", sv.DELTA_RANGES_WHERE,
                            why_gap=why))
    return rows, got


def _model4_spike(runs) -> str | None:
    """A sentence fragment on Model 4's isolated tread-stiffness spikes in case b, or None without any."""
    k = metrics.active_stiffness(runs.histories, case_ids(runs.table, "b", 4), 1)
    if not len(k) or k.max() < 3.0 * np.median(k):
        return None
    return (f"tread K reaches {k.max():.3g} N/m^1.5 at isolated recorded instants against a median of "
            f"{np.median(k):.3g}, at the junction of the 1:40 line and the R450 arc")


def _single_contacts(runs) -> bool:
    """True when no wheel ever had two contacts at once in case b."""
    b = runs.table[runs.table["group"] == "b"]
    return int(b["max_contacts"].max()) <= 1


def table3_rows(runs, limits: dict) -> tuple[list, object, object]:
    b = runs.table[runs.table["group"] == "b"]
    t3 = metrics.table3(b)
    ver = metrics.verdicts(b, limits)
    n = b["irregularity_seed"].nunique()
    spike = _model4_spike(runs)
    rows = []
    for col, per_model in sv.TABLE3.items():
        label = sv.INDEX_LABELS[col]
        for m, seed in per_model.items():
            if m not in t3.index:
                continue
            med = float(t3.loc[m, ("median", col)])
            lo, hi = float(t3.loc[m, ("min", col)]), float(t3.loc[m, ("max", col)])
            if col == "max_dpp" and m == 4 and med >= 0.999 and spike:
                why = (f"Model 4 unloads a wheel completely (ΔP/P = 1) right after a single-step vertical force spike "
                       f"({spike}); the wheel bounces off for a moment. A kernel artefact, not seismic unloading.")
            elif col == "max_sum_q_kN" and m in (1, 2):
                why = ("The seed's Models 1–2 run into hard flange contact (ΣQ 229–251 kN); here the flange is reached "
                       "only briefly and ΣQ stays near the 55 kN limit. " + SAMPLE_NOTE.format(n=n))
            elif col == "max_sum_q_kN" and m == 4 and spike:
                why = ("Model 4's ΣQ holds the lateral part of its single-step force spikes (" + spike + "). "
                       + SAMPLE_NOTE.format(n=n))
            else:
                why = SAMPLE_NOTE.format(n=n)
            rows.append(compare("Table 3", f"{label}, Model {m} (median of {n} samples; range {lo:.3g}–{hi:.3g})",
                                med, seed, "kN" if col.endswith("kN") else "-", sv.TABLE3_WHERE, why_gap=why))
    for (delta, col), seed in sv.TABLE3_DELTAS.items():
        a, bb = _pair(delta)
        if a not in t3.index or bb not in t3.index:
            continue
        ra, rb = float(t3.loc[a, ("median", col)]), float(t3.loc[bb, ("median", col)])
        value = (ra - rb) / rb if rb else None
        rows.append(compare("Table 3", f"{delta} of {sv.INDEX_LABELS[col]} (medians)", value, seed, "-", "§4.2.2",
                            why_gap="A difference of two maxima that are themselves within the sample spread; the "
                                    "seed's Model 2 flange contact (absent here) drives its Δ23 of ΣQ."
                                    if delta == "Delta23" else
                                    "Models 1 and 2 coincide here (single contacts only)." if _single_contacts(runs)
                                    else "Two-point contacts are rarer here than in the seed's sample."))
    for _, v in ver.iterrows():
        m = int(v["model"])
        text = (f"{v['verdict']} ({v['samples_unsafe']}/{v['samples']} samples exceed a limit; median indices over: "
                f"{', '.join(v['indices_over']) or 'none'})")
        agree = v["verdict"] == sv.VERDICTS[m]
        rows.append(compare("verdicts", f"safety verdict, Model {m}", text, sv.VERDICTS[m], "-", sv.VERDICTS_WHERE,
                            note=("matches the seed." if agree else
                                  "differs from the seed: " + _verdict_reason(m, v["indices_over"], spike, t3, limits))))
    return rows, t3, ver


def _verdict_reason(model: int, over, spike, t3, limits: dict) -> str:
    if model in (1, 2) and not over:
        return ("the seed's Models 1–2 exceed every limit through hard flange contact that the vehicle here does not "
                "reach at 0.3 g; limits from fragility/data/limits.json (TB 10761-2013, seed Table 2).")
    parts = [f"median {sv.INDEX_LABELS[c]} {float(t3.loc[model, ('median', c)]):.3g} against the limit {limits[c]:g} "
             f"(seed {sv.TABLE3[c][model]:g})" for c in over]
    text = "; ".join(parts) + "."
    if "max_dpp" in over and spike and model == 4:
        text += " Model 4's ΔP/P = 1 follows the single-step stiffness spike at the 1:40/R450 junction (kernel artefact)."
    if "max_sum_q_kN" in over:
        text += " ΣQ lies within the sample spread of the 55 kN limit, so the verdict turns on the irregularity sample."
    return text


def two_point_analysis(runs, vehicle: dict) -> dict:
    """Case b's recorded flange poses replayed (:mod:`fragility.validation.flange_replay`): how close
    they came to two zones, the two-zone map, and Models 2–4 on identical poses."""
    tables = flange_replay.replay_tables(vehicle)
    b = seed_view(runs).table
    b = b[b["group"] == "b"]
    margins = flange_replay.flange_instant_margins(tables, runs.histories, b)
    zone_map = flange_replay.two_zone_map(tables)
    per_model = (margins.groupby("model").agg(instants=("zones", "size"), max_zones=("zones", "max"),
                                              joined_share=("joined", "mean"),
                                              approach_mm=("approach_mm", "median"),
                                              saddle_mm=("saddle_mm", "median"),
                                              zone_width_mm=("zone_width_mm", "median")).reset_index()
                 if len(margins) else margins)
    return {"summary": flange_replay.summary(margins, zone_map), "per_model": per_model, "map": zone_map,
            "identical_states": _identical_state_summary(
                flange_replay.compression_at_identical_states(tables, runs.histories, b))}


def _identical_state_summary(same) -> dict:
    """Models 2–4 on the same poses, with the seed's relative differences (§4.2.1) of the flange
    force: Δ23 = F2/F3 − 1, Δ34 = F3/F4 − 1."""
    if not len(same):
        return {"instants": 0}
    ratio = same["fn2_kN"] / same["fn3_kN"]
    d23 = (ratio - 1.0).abs()
    d34 = (same["fn3_kN"] / same["fn4_kN"] - 1.0).abs()
    return {"instants": len(same), "share_fn2_above_fn3": float((ratio > 1.0).mean()),
            "fn2_over_fn3_median": float(ratio.median()),
            "fn2_over_fn3_range": [float(ratio.min()), float(ratio.max())],
            "delta2_over_delta3_median": float((same["delta2_mm"] / same["delta3_mm"]).median()),
            "angle_deg_median": float(same["angle_deg"].median()),
            "angle_deg_range": [float(same["angle_deg"].min()), float(same["angle_deg"].max())],
            "abs_delta23_median": float(d23.median()), "abs_delta34_median": float(d34.median()),
            "abs_delta23_max": float(d23.max()), "abs_delta34_max": float(d34.max()),
            "share_delta34_below_delta23": float((d34 < d23).mean())}


def _two_point_note(two: dict | None, max_contacts: dict) -> str:
    """Why the seed's two-point contact is not reproduced; ``max_contacts``: model -> the largest
    number of contacts any wheel of its cases held at once."""
    multi = [m for m in sorted(max_contacts) if max_contacts[m] >= 2]
    text = ("NOT reproduced: no wheel has two contacts at once." if not multi else
            f"NOT reproduced: two contacts at once occur under Model{'s' if len(multi) > 1 else ''} "
            f"{', '.join(map(str, multi))} only, on some wheel at some instant, not under every model of the "
            "segment search (seed: Models 2–4 during flange contact).")
    if two is None or not two["summary"]["flange_instants"]:
        return text
    s = two["summary"]
    n2 = s["instants_with_two_zones"]
    held = ("hold one zone each, as the kernel found" if n2 == 0 else
            f"hold one zone except {n2} (between the kernel's recorded steps or on a decimated sample)")
    return (text + " Replayed in the NumPy twin, the leading wheelset's "
            f"{s['flange_instants']} recorded flange-contact instants {held}. In {s['instants_joined']} of them the "
            "tread-side (R90 throat) and flange-root (R14) regions both penetrate, but the hump of the gap between "
            f"them stands only {s['joined_saddle_median_mm'] * 1e3:.0f} µm (median; at most "
            f"{s['joined_saddle_max_mm'] * 1e3:.0f} µm) above the deepest point, below the approach of "
            f"{s['approach_mm_range'][0] * 1e3:.0f}–{s['approach_mm_range'][1] * 1e3:.0f} µm: ΔZ < 0 runs through, "
            f"and the segment search (seed Eq. 5) sees one zone {s['zone_width_median_mm']:.0f} mm wide (median). "
            "This LMA/CHN60 pair is conformal from throat to root. Separate zones exist only in narrow windows: at "
            f"zero yaw in {s['map_poses_with_two_zones']} of {s['map_poses']} (roll, rail roll, approach) poses of "
            f"the map, none wider than {s['map_widest_mm']:.2f} mm of lateral displacement.")


def _compression_note(fn: dict, two: dict | None) -> str:
    text = ("reproduced in direction (Model 2 larger), not in size." if fn[2] > fn[3] else
            "NOT reproduced in the dynamic maxima.")
    same = two["identical_states"] if two is not None else None
    if not same or not same["instants"]:
        return text
    lo, hi = same["fn2_over_fn3_range"]
    return (text + f" At identical states — the {same['instants']} recorded flange poses replayed under "
            f"both rules in the NumPy twin — Model 2's flange F_N is the larger at "
            f"{same['share_fn2_above_fn3']:.0%} of them, {lo:.2f}–{hi:.2f}× Model 3's (median "
            f"{same['fn2_over_fn3_median']:.2f}; δ ratio median {same['delta2_over_delta3_median']:.2f} ≈ 1/cos²θ at "
            f"the median contact angle {same['angle_deg_median']:.0f}°, range {same['angle_deg_range'][0]:.0f}–"
            f"{same['angle_deg_range'][1]:.0f}°): the seed's mechanism (Eq. 4 against Eq. 3). In the dynamics the "
            "stiffer Model 2 contact just penetrates less, and the peaks, set by the wheelset's momentum, end up "
            "within a few per cent of each other.")


def findings_rows(runs, two: dict | None = None) -> list:
    """The qualitative findings the slow tests assert (seed §4.2.1, Figs. 15–18); ``two``: the
    :func:`two_point_analysis`, quoted where two-point contact is not reproduced."""
    t, h = runs.table, runs.histories
    b = t[t["group"] == "b"]
    if not len(b):
        return []
    mc = {int(m): int(sub["max_contacts"].max()) for m, sub in b.groupby("model")}
    fn = {m: metrics.flange_region_maxima(h, case_ids(t, "b", m))["fn_kN"] for m in (2, 3)}
    cols = metrics.wheel_force_columns()
    run = models_run(runs)
    ranges = metrics.delta_ranges(b, pairs=tuple(_pair(k) for k in sv.DELTA_RANGES if set(_pair(k)) <= run))
    spike = _model4_spike(runs)
    def spread(key):
        return max(abs(v) for v in ranges.get(key, (math.nan,)))

    def contacts():
        return compare("findings", "max contacts per wheel, Models 1/2/3/4", "/".join(str(mc[m]) for m in (1, 2, 3, 4)),
                       "1 / ≥2 / ≥2 / ≥2 (two-point contact under Model 2 at 3.80 s)", "-", "§4.2.1, Fig. 15",
                       note="reproduced." if mc[1] == 1 and min(mc[2], mc[3], mc[4]) >= 2 else _two_point_note(two, mc))

    def flange_force():
        return compare("findings", "max flange-region F_N, Model 2 vs Model 3 (kN)", f"{fn[2]:.1f} vs {fn[3]:.1f}",
                       "297.72 vs 87.02 (Model 2 larger)", "kN", "§4.2.1, Fig. 16d", note=_compression_note(fn, two))

    def spreads():
        return compare(
            "findings", "largest |Δ34| vs largest |Δ23| over wheel forces",
            f"{spread('Delta34'):.3f} vs {spread('Delta23'):.3f}", "0.2355 vs 3.395 (Δ34 much smaller)", "-",
            "§4.2.1, Fig. 18",
            note=("reproduced." if spread("Delta34") < 0.5 * spread("Delta23") else
                  "NOT reproduced: " + ("Model 4's single-step vertical force spikes (1:40/R450 junction) make Δ34 "
                                        "on Fz large, while " if spike else "")
                  + f"Models 2 and 3 differ little without hard flange contact ({len(cols)} maxima per case).")
            + _stiffness_note(two))

    return _keep([((1, 2, 3, 4), contacts), ((2, 3), flange_force), ((2, 3, 4), spreads)], runs)


def _stiffness_note(two: dict | None) -> str:
    same = two["identical_states"] if two is not None else None
    if not same or not same["instants"]:
        return ""
    return (f" On identical states (the {same['instants']} flange poses replayed in the NumPy twin) the flange normal "
            f"force does follow the seed: the largest |Δ34| is {same['abs_delta34_max']:.2f} against the largest "
            f"|Δ23| {same['abs_delta23_max']:.2f} (medians {same['abs_delta34_median']:.2f} and "
            f"{same['abs_delta23_median']:.2f}; |Δ34| the smaller on {same['share_delta34_below_delta23']:.1%} of the "
            "poses): the stiffness formula matters less than the compression rule at a given pose.")


def ordinary_rows(runs) -> list:
    a = runs.table[runs.table["group"] == "a"]
    if a["model"].nunique() < 2:
        return []
    models = sorted(a["model"].astype(int).unique())
    over = "Models 1–4" if models == [1, 2, 3, 4] else "Models " + ", ".join(map(str, models))
    s = metrics.force_spread(a, "max_fz_kN")
    s_y = metrics.force_spread(a, "max_fy_kN")
    return [
        compare("ordinary running", f"spread of max Fz over {over}", s, "good agreement (Fig. 13a)", "-",
                "§4.1, Fig. 13a", note=("agrees: within 5 %." if s < 0.05 else
                                        "larger than 'good agreement': Model 4's peak Fz stands out; its "
                                        "signed-curvature tread K rises from 9.1e10 to 1.20e11 N/m^1.5 as the "
                                        "patch moves from the 1:40 line onto the R450 arc, a stiffening the other "
                                        "models do not have." if a.loc[a["model"] == 4,
                                        "max_fz_kN"].max() >= a["max_fz_kN"].max() else
                                        "larger than 'good agreement': the models part in their peak Fz.")),
        compare("ordinary running", f"spread of max Fy over {over}", s_y, "good agreement (Fig. 13b)", "-",
                "§4.1, Fig. 13b", note="agrees: within 10 %." if s_y < 0.10 else
                "the tread stiffness of Model 4 (9.1e10 vs 1.14e11) changes the creep-force peaks."),
    ]


def nishimura_rows(runs, vehicle: dict) -> tuple[list, list]:
    t, h = runs.table, runs.histories
    rows, summaries = [], []
    for _, r in t[t["group"] == "c"].iterrows():
        s = metrics.sine_case_summary(r, h[int(r["case_id"])], vehicle)
        summaries.append(s)
        tag = f"{s['freq_hz']:g} Hz / {s['amplitude_mm']:g} mm"
        fig = {0.5: "Fig. 20", 0.8: "Fig. 21", 1.5: "Fig. 22"}.get(round(s["freq_hz"], 1), "Figs. 20–22")
        where = f"§5, {fig}"
        state = (f"derails at t = {s['t_stop_s']:.2f} s (wheel lift {s['max_wheel_lift_mm']:.1f} mm ≥ the flange)"
                 if s["derailed"] else "diverged" if s["diverged"] else
                 f"runs through the five cycles (lift {s['max_wheel_lift_mm']:.2f} mm)")
        verdict = (" The seed's figure shows the force histories over the whole excitation and calls them in good "
                   "agreement with Nishimura et al., which implies no derailment there: a disagreement."
                   if s["derailed"] else "")
        rows.append(compare("Nishimura (§5)", f"{tag}: max Fz / max Fy of any wheel (kN)",
                            f"{s['max_fz_kN']:.1f} / {s['max_fy_kN']:.1f}", sv.NISHIMURA_STATEMENT, "kN", where,
                            note=f"The seed prints no values. Model 4 {state}; Q/P {s['max_qp']:.2f}, "
                                 f"ΔP/P {s['max_dpp']:.2f}, ΣQ {s['max_sum_q_kN']:.1f} kN." + verdict))
        rows.append(compare("Nishimura (§5)", f"{tag}: peak total lateral wheel-rail force vs vehicle mass × "
                            f"nominal peak acceleration ({s['nominal_peak_acc_g']:.3f} g)",
                            s["peak_total_lateral_kN"], s["inertia_M_a_kN"], "kN", "Newton's 2nd law (not the seed)",
                            why_gap=("Not a seed value: a rigid car following the ground needs M·a. The computed peak "
                                     "is higher: it holds flange impacts" + (" before the derailment" if s["derailed"]
                                                                           else "") +
                                     ", and 0.5–1.5 Hz lies near the car's lower-sway and roll modes (dynamic "
                                     "amplification)."),
                            note="the car follows the ground: the wheel-rail forces carry its inertia."))
    return rows, summaries


def compared_quantities(runs, limits: dict, vehicle: dict, static_rows) -> dict:
    """Every comparison row and the details the report prints (see module docstring): the seed rows
    (``rows``, Models 1–4) and Models 1–4 against Model 5 (``model5_rows``)."""
    from fragility.validation.model5_rows import reference_rows

    seed = seed_view(runs)
    deltas, delta_values = delta_range_rows(seed)
    t3_rows, t3, ver = table3_rows(seed, limits)
    nish, sine = nishimura_rows(seed, vehicle)
    two = two_point_analysis(seed, vehicle) if (seed.table["group"] == "b").any() else None
    rows = (list(static_rows) + simulated_stiffness_rows(seed) + ordinary_rows(seed) + flange_region_rows(seed)
            + deltas + t3_rows + findings_rows(seed, two) + nish)
    return {"rows": rows, "model5_rows": reference_rows(runs), "flange_per_sample": flange_region_per_sample(runs),
            "delta_ranges": delta_values, "table3": t3, "verdicts": ver, "sine_cases": sine, "two_point": two}
