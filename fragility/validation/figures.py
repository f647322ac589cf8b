"""Figures of the validation report (data prepared here, drawn by :mod:`fragility.report.plots`).

1. ordinary running: K on the tread of WS1 left, Models 1 and 4 (seed Fig. 13c) and Model 5's
   equivalent F_N / δ^1.5 (docs/physics.md §13);
2. El Centro: flange-region δ and F_N of Models 2 and 3 (and Model 5, the non-Hertzian reference)
   on the wheel that carries the largest flange force (seed Fig. 16b,d);
3. El Centro: Table 3 indices per model and sample against the limits (seed Table 3; Model 5 has
   no seed bar);
4. the sine cases: ground displacement and the vertical / lateral force of the most loaded wheel
   (seed Figs. 20–22);
5. El Centro: the contact state of the leading wheelset's wheel at Model 2's largest flange-region
   force — profiles, patch and the vertical gap ΔZ along the wheel that forms the zones (seed Fig. 15).

A figure draws the models that were run (``fragility validate --models``), each in its colour of
:data:`fragility.report.plots.MODEL_COLORS`.
"""

from __future__ import annotations

import numpy as np

from fragility.validation import metrics
from fragility.validation.runs import case_ids


def _models(table, group) -> list[int]:
    return sorted(int(m) for m in table.loc[table["group"] == group, "model"].unique())


def stiffness_figure(runs):
    from fragility.report.plots import new_figure, plot_histories

    fig, axes = new_figure("case_lift")
    series = {}
    for m in [m for m in (1, 4, 5) if m in _models(runs.table, "a")]:
        for cid in case_ids(runs.table, "a", m):
            h = runs.histories[cid]
            k = h["k_z1_w1l"].to_numpy() / 1e10
            series[m] = (h["t"].to_numpy(), np.where(h["fn_z1_w1l"].to_numpy() > 0, k, np.nan))
    plot_histories(axes[0, 0], series, "K tread (1e10 N/m^1.5)",
                   "ordinary running, WS1 left: seed 11.52 (Model 1) and 9.20 (Model 4); Model 5: F_N / δ^1.5")
    return fig


def flange_figure(runs):
    from fragility.report.plots import new_figure, plot_histories

    t, h = runs.table, runs.histories
    run = _models(t, "b")
    drawn = [m for m in (2, 3, 5) if m in run] or run
    best, best_fn = None, -1.0
    for cid in case_ids(t, "b", drawn[0]) if drawn else ():
        cols = metrics.zone_columns("fn", 2)
        v = h[cid][cols].to_numpy()
        if v.max() > best_fn:
            best_fn = float(v.max())
            best = (cid, cols[int(np.unravel_index(np.argmax(v), v.shape)[1])].split("_")[-1])
    fig, axes = new_figure("case_forces", 2, 1)
    if best is None:
        return fig
    cid2, wheel = best
    seed = int(t.loc[t["case_id"] == cid2, "irregularity_seed"].iloc[0])
    d, f = {}, {}
    for m in drawn:
        for cid in case_ids(t, "b", m, seed):
            hh = h[cid]
            d[m] = (hh["t"].to_numpy(), hh[f"delta_z2_{wheel}"].to_numpy() * 1e3)
            f[m] = (hh["t"].to_numpy(), hh[f"fn_z2_{wheel}"].to_numpy() / 1e3)
    plot_histories(axes[0, 0], d, "δ flange region (mm)",
                   f"El Centro 0.3 g, sample {seed}, wheel {wheel}: seed max 0.186 (Model 2) / 0.083 mm (Model 3)")
    plot_histories(axes[1, 0], f, "F_N flange region (kN)", "seed max 297.72 (Model 2) / 87.02 kN (Model 3)")
    return fig


def table3_figure(runs, limits: dict):
    from fragility.report.plots import model_color, new_figure
    from fragility.validation.seed_values import INDEX_LABELS, TABLE3

    b = runs.table[runs.table["group"] == "b"]
    models = _models(runs.table, "b")
    fig, axes = new_figure("wheel_forces", 1, 3)
    for ax, col in zip(axes[0], TABLE3):
        for m in models:
            v = b.loc[b["model"] == m, col].to_numpy(float)
            ax.plot(np.full(v.size, m), v, "o", color=model_color(m), alpha=0.7)
            if m in TABLE3[col]:
                ax.plot([m - 0.3, m + 0.3], [TABLE3[col][m]] * 2, "k-", lw=2)
        ax.axhline(limits[col], color="r", ls="--", lw=1, label=f"limit {limits[col]:g}")
        ax.set_xticks(models, [f"M{m}" for m in models])
        ax.set_xlim(min(models, default=1) - 0.6, max(models, default=4) + 0.6)
        ax.set_title(f"{INDEX_LABELS[col]}: dots = samples, bar = seed"
                     + ("\n(Model 5: no published value)" if 5 in models else ""), fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def sine_figure(runs):
    from fragility.records.sine import sine_displacement_m
    from fragility.report.plots import new_figure

    c = runs.table[runs.table["group"] == "c"]
    fig, axes = new_figure("case_contact", len(c), 2)
    for i, (_, r) in enumerate(c.iterrows()):
        h = runs.histories[int(r["case_id"])]
        t = h["t"].to_numpy()
        fz = h[[f"fz_{w}" for w in metrics.WHEELS]].to_numpy()
        j = int(np.argmax(fz.max(axis=0)))
        w = metrics.WHEELS[j]
        ax = axes[i, 0]
        ax.plot(t, h[f"fz_{w}"] / 1e3, lw=0.8, label=f"Fz {w}")
        ax.plot(t, h[f"fy_{w}"] / 1e3, lw=0.8, label=f"Fy {w}")
        ax.set_ylabel("kN")
        ax.set_title(f"{r['freq_hz']:g} Hz / {r['amplitude_m'] * 1e3:g} mm, Model 4", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax2 = axes[i, 1]
        ax2.plot(t, sine_displacement_m(t, r["freq_hz"], r["amplitude_m"], r["sine_cycles"], r["sine_ramp_cycles"]) * 1e3, "k", lw=0.8)
        ax2.set_ylabel("ground displacement (mm)")
        ax2.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    return fig


def flange_state_figure(runs, tables):
    """Seed Fig. 15: the recorded pose of Model 2's largest flange-region force (leading wheelset, case b)
    replayed in the NumPy twin: wheel and rail profiles with the Model 2 patches, and ΔZ along the wheel
    profile (seed Eq. 5: the zones are its runs below zero)."""
    from fragility.report.plots import new_figure, plot_contact_snapshot
    from fragility.campaign.simulation import leading_wheelset_state
    from kernels import contact_numpy

    t, h = runs.table, runs.histories
    best = None
    source = 2 if 2 in _models(t, "b") else min([m for m in _models(t, "b") if m != 5], default=2)
    for cid in case_ids(t, "b", source):
        for side, wheel in enumerate(("w1l", "w1r")):
            fn = h[cid][f"fn_z2_{wheel}"].to_numpy()
            if len(fn) and (best is None or fn.max() > best[0]):
                best = (float(fn.max()), cid, side, wheel, int(np.argmax(fn)))
    fig, axes = new_figure("case_snapshot", 1, 2)
    if best is None or best[0] <= 0.0:
        why = (f"no flange-region (zone 2) contact on the leading wheelset in case b under Model {source}"
               " in this run:\nnothing to replay (the full 12 s of El Centro reach the flange)")
        for ax in axes[0]:
            ax.text(0.5, 0.5, why, transform=ax.transAxes, ha="center", va="center", fontsize=8, color="0.3")
            ax.set_axis_off()
        return fig
    _, cid, side, wheel, k = best
    row = h[cid].iloc[k]
    state = leading_wheelset_state(row)
    sigma = 1.0 if side == 0 else -1.0
    rail_y, rail_z, wheel_y, wheel_z = contact_numpy.placed_profiles(tables, state, side)
    contacts = contact_numpy.search_wheel(tables, state, side, 2)
    patches = [{"y": 1e3 * c["pos_y"], "z": 1e3 * c["pos_z"], "half_width": 1e3 * c["semi_axis_lateral"],
                "angle": c["contact_angle"], "force_kN": 1e-3 * c["normal_force"]} for c in contacts]
    centre = 1e3 * sigma * tables.rail_y0
    snap = {"model": 2, "sigma": sigma, "rail_y": 1e3 * rail_y, "rail_z": 1e3 * rail_z, "wheel_y": 1e3 * wheel_y,
            "wheel_z": 1e3 * wheel_z, "patches": patches, "ylim": (centre - 45.0, centre + 45.0), "zlim": (-35.0, 12.0)}
    seed = int(t.loc[t["case_id"] == cid, "irregularity_seed"].iloc[0])
    plot_contact_snapshot(axes[0, 0], snap, f"El Centro 0.3 g, sample {seed}, Model 2 on Model {source}'s pose, "
                                            f"wheel {wheel}, t = {float(row['t']):.3f} s: the largest flange-region F_N"
                          if source != 2 else f"El Centro 0.3 g, sample {seed}, Model 2, wheel {wheel}, "
                                              f"t = {float(row['t']):.3f} s: the largest flange-region F_N")
    xw, gap = contact_numpy.vertical_gaps(tables, state, side)
    ok = np.isfinite(gap)
    ax = axes[0, 1]
    ax.plot(1e3 * xw[ok], 1e6 * gap[ok], color="k", lw=1.2, label="ΔZ = −δz (seed Eq. 5)")
    ax.fill_between(1e3 * xw[ok], 1e6 * gap[ok], 0.0, where=gap[ok] < 0.0, color="tab:red", alpha=0.35,
                    label="penetration zone(s)")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_ylim(-1.5e6 * max(-gap[ok].min(), 1e-5), 400.0)
    ax.set_xlim(-45.0, 20.0)
    ax.set_xlabel("wheel profile abscissa x (mm, − toward the flange)")
    ax.set_ylabel("vertical gap ΔZ (µm)")
    ax.set_title(f"{len(contacts)} zone(s) along the wheel: seed Fig. 15 shows two (tread and flange root)", fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return fig
