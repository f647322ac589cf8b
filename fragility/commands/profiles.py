"""``fragility profiles``: the shipped wheel and rail profiles, or one profile sampled (shipped or from a file)."""

HELP = "list the shipped wheel/rail profiles, or print one (name or file): points, slope, signed radius, segment"


def add_arguments(p) -> None:
    p.add_argument("profile", nargs="?", default=None,
                   help="a shipped name (lma, lmb, lmb10, xp55, chn60, 60n, 60d; any case) or a .prw/.prr/"
                        "two-column file; without it: the list of shipped profiles (metadata, no points)")
    p.add_argument("--kind", choices=("wheel", "rail"), default=None, help="for plain files: wheel or rail")
    p.add_argument("--step-mm", type=float, default=0.5, help="sampling step of the printed points, mm")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    import math

    from fragility.errors import UserInputError
    from fragility.jsonout import print_json
    from fragility.profiles import shipped

    if not (args.step_mm > 0 and math.isfinite(args.step_mm)):
        raise UserInputError(f"--step-mm must be positive, got {args.step_mm}")
    if args.profile is None:
        listing = [shipped.SHIPPED[name].describe() for name in shipped.names()]
        if args.json:
            print_json({"profiles": listing})
            return 0
        for e in listing:
            print(f"{e['name']:<6} {e['kind']:<5} {e['label']}\n       {e['source']}")
        return 0
    entry = _profile_entry(args.profile, args.kind, args.step_mm)
    if args.json:
        print_json(entry)
        return 0
    _print_entry(entry)
    return 0


def _profile_entry(spec: str, kind, step_mm: float) -> dict:
    """One profile as printed: metadata, segments (constructions) and the sampled points."""
    import math

    from fragility.profiles import shipped
    from fragility.profiles.files import load_profile
    from kernels import profiles

    prof = load_profile(spec, kind=kind)
    s = profiles.sample(prof, step_mm) if isinstance(prof, profiles.AnalyticProfile) else prof
    if not isinstance(prof, profiles.AnalyticProfile):
        # a sampled profile: resample its points on the requested step (linear in the 0.1 mm samples)
        import numpy as np

        x = np.arange(s.x_mm[0], s.x_mm[-1] + 1e-9, step_mm)
        s = type(s)(**{**s.__dict__, "x_mm": x, "h_mm": np.interp(x, s.x_mm, s.h_mm),
                       "slope": np.interp(x, s.x_mm, s.slope),
                       "curvature_per_m": np.interp(x, s.x_mm, s.curvature_per_m),
                       "segment": s.segment[np.clip(np.searchsorted(s.x_mm, x), 0, s.x_mm.size - 1)]})
    radius = [None if not math.isfinite(r) else float(r) for r in s.radius_m]
    points = [{"x_mm": float(x), "height_mm": float(h), "slope": float(d), "radius_m": r,
               "segment": s.segment_names[int(i)]}
              for x, h, d, r, i in zip(s.x_mm, s.h_mm, s.slope, radius, s.segment)]
    entry = {"name": s.name, "kind": s.kind, "step_mm": float(step_mm),
             "height_reference": "nominal rolling circle (radius increment)" if s.kind == "wheel" else "rail top"}
    found = shipped.find(spec)
    if found is not None:
        entry.update({k: v for k, v in found.describe().items() if k not in ("name", "kind")})
        entry["name"] = found.name
    else:
        entry.update(source=str(spec), label="profile file")
    if isinstance(prof, profiles.AnalyticProfile):
        entry["segments"] = prof.breakpoints()
        entry["sources"] = list(prof.sources)
    entry["points"] = points
    return entry


def _print_entry(e: dict) -> None:
    print(f"{e['name']} ({e['kind']}; x negative toward the {'flange' if e['kind'] == 'wheel' else 'gauge face'}, "
          f"height from the {e['height_reference']})")
    print(f"  {e.get('label', '')}; {e.get('source', '')}")
    for seg in e.get("segments", []):
        if "radius_mm" in seg:
            rad = f"R{seg['radius_mm']:g} {'convex' if seg['convex'] else 'concave'}"
        else:
            rad = f"polynomial of degree {seg['polynomial_degree']}" if "polynomial_degree" in seg else f"line, slope {seg['slope']:.4f}"
        print(f"  {seg['segment']:<18} x {seg['x0_mm']:8.3f} .. {seg['x1_mm']:8.3f} mm   {rad}")
    print(f"  {'x mm':>9} {'height mm':>10} {'slope':>9} {'radius m':>10}  segment")
    for p in e["points"]:
        r = "—" if p["radius_m"] is None else f"{p['radius_m']:.4f}"
        print(f"  {p['x_mm']:9.3f} {p['height_mm']:10.4f} {p['slope']:9.4f} {r:>10}  {p['segment']}")
