"""``fragility profiles``: the sampled wheel and rail profiles, built-in or from a file."""

HELP = "print a wheel or rail profile (LMA, CHN60 or a file): points, slope, signed radius, segment"


def add_arguments(p) -> None:
    p.add_argument("profile", nargs="?", default=None, help="LMA, CHN60, or a .prw/.prr/two-column file")
    p.add_argument("--kind", choices=("wheel", "rail"), default=None, help="for plain files: wheel or rail")
    p.add_argument("--step-mm", type=float, default=0.5, help="sampling step, mm")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    import math

    from fragility.errors import UserInputError
    from fragility.jsonout import print_json
    from fragility.profiles.files import builtin_names, load_profile

    if not (args.step_mm > 0 and math.isfinite(args.step_mm)):
        raise UserInputError(f"--step-mm must be positive, got {args.step_mm}")
    from kernels import profiles

    names = [args.profile] if args.profile else builtin_names()
    out = []
    for name in names:
        prof = load_profile(name, kind=args.kind)
        s = profiles.sample(prof, args.step_mm)
        radius = [None if not math.isfinite(r) else float(r) for r in s.radius_m]
        points = [{"x_mm": float(x), "height_mm": float(h), "slope": float(d), "radius_m": r,
                   "segment": s.segment_names[int(i)]}
                  for x, h, d, r, i in zip(s.x_mm, s.h_mm, s.slope, radius, s.segment)]
        entry = {"name": s.name, "kind": s.kind, "step_mm": s.step_mm,
                 "height_reference": "nominal rolling circle (radius increment)" if s.kind == "wheel" else "rail top",
                 "points": points}
        if isinstance(prof, profiles.AnalyticProfile):
            entry["segments"] = prof.breakpoints()
            entry["sources"] = list(prof.sources)
        out.append(entry)
    if args.json:
        print_json(out[0] if args.profile else {"profiles": out})
        return 0
    for e in out:
        print(f"{e['name']} ({e['kind']}; x negative toward the {'flange' if e['kind'] == 'wheel' else 'gauge face'}, "
              f"height from the {e['height_reference']})")
        for seg in e.get("segments", []):
            rad = f"R{seg['radius_mm']:g} {'convex' if seg['convex'] else 'concave'}" if "radius_mm" in seg else f"line, slope {seg['slope']:.4f}"
            print(f"  {seg['segment']:<18} x {seg['x0_mm']:8.3f} .. {seg['x1_mm']:8.3f} mm   {rad}")
        print(f"  {'x mm':>9} {'height mm':>10} {'slope':>9} {'radius m':>10}  segment")
        for p in e["points"]:
            r = "—" if p["radius_m"] is None else f"{p['radius_m']:.4f}"
            print(f"  {p['x_mm']:9.3f} {p['height_mm']:10.4f} {p['slope']:9.4f} {r:>10}  {p['segment']}")
    return 0
