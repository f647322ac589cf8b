"""``fragility curves``: lognormal fragility curves from a results directory or a counts CSV.

    fragility curves DIR [--method auto|capacity|msa|cloud|msa-firth] [--json] [--export-dir D]
                         [--bootstrap N] [--ci 0.9] [--seed S] [--limit-state LS ...]
                         [--limit NAME=COLUMN:VALUE ...] [--limits FILE.json]
    fragility curves --counts FILE.csv [--method auto|msa|msa-firth] [--json] [--export-dir D]   (columns im, n, k)

Only the standard library is imported at module level; ``run`` imports the implementation.
"""

from __future__ import annotations

import argparse

#: --method values (``mle`` and ``probit``: the stripe likelihood, as earlier versions named it)
METHOD_CHOICES = ("auto", "capacity", "msa", "cloud", "msa-firth", "mle", "probit")

HELP = ("lognormal fragility curves (median, dispersion, standard errors, bootstrap CIs) per model, limit state, speed "
        "and wheel/rail profile pair")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("results_dir", nargs="?", metavar="DIR", help="results directory (manifest.json + batches/)")
    parser.add_argument("--counts", metavar="FILE.csv", help="fit one curve to a CSV with columns im, n, k instead")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--export-dir", metavar="D", help="also write the fragility table, pelicun CSV and NRML XML here")
    parser.add_argument("--limit-state", action="append", dest="limit_states", metavar="LS",
                        help="fit only this limit state (repeatable; default: all of the limits file)")
    parser.add_argument("--limit", action="append", default=[], metavar="NAME=COLUMN:VALUE",
                        help="add a user limit state COLUMN > VALUE, e.g. dpp65=max_dpp:0.65 (repeatable)")
    parser.add_argument("--limits", metavar="FILE.json", help="limit-state file replacing fragility/data/limits.json")
    parser.add_argument("--bootstrap", type=int, default=200, metavar="N", help="bootstrap resamples (default 200; 0: none)")
    parser.add_argument("--ci", type=float, default=0.90, metavar="LEVEL", help="two-sided interval level (default 0.90)")
    parser.add_argument("--seed", type=int, default=0, help="bootstrap seed (default 0)")
    parser.add_argument("--method", choices=METHOD_CHOICES, default="auto",
                        help="capacity (IDA-style, censored MLE), msa (binomial stripe MLE), cloud (log-log demand "
                             "regression + collapse), msa-firth (penalised stripe MLE, finite under separation), or "
                             "auto (default: the first the data support; every curve names its method)")
    parser.add_argument("--sa-period", type=float, metavar="T", help="spectral period of sa_g, s (for the NRML IMT)")


def _check_options(args) -> None:
    from fragility.errors import UserInputError

    if (args.results_dir is None) == (args.counts is None):
        raise UserInputError("give either a results directory DIR or --counts FILE.csv")
    if args.bootstrap < 0:
        raise UserInputError("--bootstrap must be >= 0")
    if not 0.0 < args.ci < 1.0:
        raise UserInputError("--ci must lie between 0 and 1, e.g. 0.90")


def read_counts_csv(path: str):
    """(im, n, k) arrays of a counts CSV; UserInputError for a missing or malformed file."""
    import numpy as np
    import pandas as pd

    from fragility.stats.curves import validate_counts
    from fragility.errors import UserInputError

    try:
        table = pd.read_csv(path, skipinitialspace=True)
    except FileNotFoundError:
        raise UserInputError(f"counts file not found: {path}") from None
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise UserInputError(f"malformed counts file {path}: {str(exc).splitlines()[0]}") from None
    table.columns = [str(c).strip().lower() for c in table.columns]
    missing = [c for c in ("im", "n", "k") if c not in table.columns]
    if missing:
        raise UserInputError(f"counts file {path}: missing column(s) {', '.join(missing)} (need im, n, k)")
    values = {}
    for col in ("im", "n", "k"):
        numeric = pd.to_numeric(table[col], errors="coerce")
        if numeric.isna().any():
            row = int(np.flatnonzero(numeric.isna().to_numpy())[0]) + 2
            raise UserInputError(f"counts file {path}: column {col} is not a number on line {row}")
        values[col] = numeric.to_numpy(float)
    return validate_counts(values["im"], values["n"], values["k"], source=f"counts file {path}")


def run(args) -> int:
    _check_options(args)
    import pandas as pd

    from fragility.stats import curves as fc
    from fragility.jsonout import print_json
    from fragility.tables import to_markdown

    if args.counts is not None:
        row = counts_curve(args)
        table = pd.DataFrame([dict(row, limit_state="counts", im_name="pga_g")])
        if args.export_dir:
            from fragility.stats.exports import export_all

            export_all(table, args.export_dir)
        if args.json:
            print_json({"curves": [fc.curve_record(row, with_keys=False)]})
        else:
            cols = ["method", "theta", "beta", "theta_se", "beta_se", "theta_boot_lo", "theta_boot_hi", "n_cases",
                    "n_exceed", "identifiable", "method_reason"]
            print(to_markdown(table[cols]), end="")
        return 0

    from fragility.stats.limit_states import load_limits, parse_limit_option
    from fragility.campaign.schema import read_results_dir

    limits = load_limits(args.limits)
    extra = [parse_limit_option(text) for text in args.limit]
    results = read_results_dir(args.results_dir)
    curveset = fc.fit_curves(results, limits=limits, extra_limits=extra, limit_states=args.limit_states,
                             method=args.method, n_bootstrap=args.bootstrap, ci_level=args.ci, random_state=args.seed)
    table = curveset.table
    notes = []
    if args.export_dir:
        from fragility.stats.exports import export_all

        export_all(table, args.export_dir, sa_period_s=args.sa_period)
        if (table["im_name"] == "sa_g").any() and args.sa_period is None:
            notes.append("sa_g curves were not written as NRML: give --sa-period")
    if args.json:
        print_json({
            "curves": curveset.records(),
            "n_excluded": {str(m): n for m, n in curveset.exceedance.n_excluded.items()},
            "limits": {name: {"column": ls.column, "members": list(ls.members), "limit": ls.limit, "unit": ls.unit,
                              "source": ls.source} for name, ls in curveset.exceedance.limits.items()},
            "notes": curveset.notes + notes,
        })
    else:
        table, several_pairs = curveset.labelled_table()
        cols = (["profile_pair"] if several_pairs else []) + [
            "model", "limit_state", "speed_kmh", "method", "theta", "beta", "theta_se", "beta_se",
            "theta_boot_lo", "theta_boot_hi", "n_cases", "n_exceed", "max_stripe_gap", "identifiable"]
        print(to_markdown(table[cols]), end="")
        for row in table.to_dict("records"):
            where = f"{row['profile_pair']} " if several_pairs else ""
            print(f"{where}Model {row['model']} {row['limit_state']}: {row['method_reason']}")
        for note in curveset.notes + notes:
            print(f"note: {note}")
    return 0


def counts_curve(args) -> dict:
    """The fragility-table row of a counts CSV: the stripe MLE, or the Firth estimate under separation."""
    from fragility.stats import curves as fc
    from fragility.errors import UserInputError
    from fragility.stats.methods import MSA_ESTIMATORS, bound_text

    if args.method in ("capacity", "cloud"):
        raise UserInputError(f"--method {args.method} needs the case maxima of a results directory; "
                             f"stripe counts support msa, msa-firth or auto")
    im, n, k = read_counts_csv(args.counts)
    options = {"n_bootstrap": args.bootstrap, "ci_level": args.ci, "random_state": args.seed}
    first = "msa" if args.method == "auto" else args.method
    fits = []
    for name in dict.fromkeys((first, "msa-firth")):
        est = fc.LognormalFragility(method=MSA_ESTIMATORS[name], **options).fit(im, k, n=n)
        fits.append(est)
        if est.identifiable_ and 0 < est.n_exceed_ < est.n_cases_:
            why = "requested" if args.method == name else "first method the stripe counts support"
            if len(fits) > 1:
                why += f"; {first} could not be fitted ({fits[0].reason_})"
            return dict(est.summary(), method="msa" if name in ("mle", "probit") else name,
                        method_reason=f"{name}: {why}")
    return dict(fits[0].summary(), method="bound", method_reason=f"bound: {bound_text(fits[0])}")
