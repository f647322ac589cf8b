"""``fragility geometry``: contact points, Δr, contact jumps and equivalent conicity of a wheel/rail pair."""

HELP = "contact geometry of a wheel/rail pair over a lateral sweep: contact points, Δr, jumps, equivalent conicity"


def add_arguments(p) -> None:
    p.add_argument("--wheel", "--wheel-profile", dest="wheel", default="lma",
                   help="wheel: lma, lmb, lmb10, xp55, or a .prw / two-column file")
    p.add_argument("--rail", "--rail-profile", dest="rail", default="chn60",
                   help="rail: chn60, 60n, 60d, or a .prr / two-column file")
    p.add_argument("--gauge-mm", type=float, default=1435.0)
    p.add_argument("--back-to-back-mm", type=float, default=1353.0)
    p.add_argument("--rail-cant", type=float, default=1.0 / 40.0, help="rail cant as a slope (1/40)")
    p.add_argument("--nominal-radius-m", type=float, default=0.43)
    p.add_argument("--y-max-mm", type=float, default=15.0, help="sweep y from -Y to +Y, mm")
    p.add_argument("--step-mm", type=float, default=0.1, help="sweep step, mm")
    p.add_argument("--approach-mm", type=float, default=0.01,
                   help="zones are counted this far below first touch, mm")
    p.add_argument("--jump-mm", type=float, default=2.0,
                   help="a jump: the contact point on a wheel moves more than this between neighbouring y, mm")
    p.add_argument("--plot", metavar="FILE.png", default=None, help="write the contact-point map and Δr(y)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    from fragility.errors import UserInputError
    from fragility.jsonout import print_json
    from fragility.profiles.geometry import GeometryRequest, compute_geometry, format_table, plot_geometry, public

    if args.plot is not None and not args.plot.lower().endswith(".png"):
        raise UserInputError(f"--plot must name a .png file, got {args.plot!r}")
    req = GeometryRequest(wheel_profile=args.wheel, rail_profile=args.rail, gauge_mm=args.gauge_mm,
                          back_to_back_mm=args.back_to_back_mm, nominal_radius_m=args.nominal_radius_m,
                          rail_cant=args.rail_cant, y_max_mm=args.y_max_mm, step_mm=args.step_mm,
                          approach_mm=args.approach_mm, jump_mm=args.jump_mm)
    result = compute_geometry(req)
    if args.plot is not None:
        try:
            plot_geometry(result, args.plot)
        except OSError as exc:
            raise UserInputError(f"{args.plot}: cannot write the plot ({exc.__class__.__name__})") from None
    out = public(result)
    if args.plot is not None:
        out["plot"] = args.plot
    if args.json:
        print_json(out)
    else:
        print(format_table(out, every=max(1, int(round(1.0 / req.step_mm)))))
    return 0
