"""``fragility bench``: throughput, parallel scaling, contact search, start-up and memory of the
batch simulator, each measurement in its own process (:mod:`fragility.bench.suite`).

    fragility bench [--json] [--quick] [--sizes 1,8,64,256,512] [--duration-s 0.02]
                    [--threads 1,2] [--contact-states N] [--arch cpu|cuda]

Only the standard library is imported at module level; ``run`` imports the implementation.
"""

from __future__ import annotations

import argparse
import sys

HELP = "measure the batch simulator: case-steps/s, sim s per wall s, parallel efficiency, contact search, start-up, memory"


def positive_ints(text: str) -> tuple[int, ...]:
    """A comma-separated list of positive integers, for argparse ``type=``."""
    try:
        values = tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None
    if not values or any(v < 1 for v in values):
        raise argparse.ArgumentTypeError(f"expected positive integers, got {text!r}")
    return values


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sizes", type=positive_ints, metavar="N,N,...",
                   help="batch sizes in cases (default 1,8,64,256,512; --quick: 1,8)")
    p.add_argument("--duration-s", type=float, metavar="S",
                   help="simulated time per case, s (default 0.02; --quick: 0.005)")
    p.add_argument("--threads", type=positive_ints, metavar="N,N,...",
                   help="core counts, one process each, pinned to that many CPUs with the same Taichi thread "
                        "pool (default 1,2)")
    p.add_argument("--contact-states", type=int, metavar="N",
                   help="random wheelset states for the Taichi vs NumPy contact search (default 2000; --quick: 100; 0: skip)")
    p.add_argument("--arch", choices=("cpu", "cuda"), default="cpu", help="Taichi backend (default cpu)")
    p.add_argument("--quick", action="store_true",
                   help="a much smaller run: small batches, short cases, no cold compile (your own Taichi cache)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def run(args) -> int:
    import math

    from fragility.bench.suite import format_report, make_config, run_bench
    from fragility.errors import UserInputError
    from fragility.jsonout import print_json

    if args.duration_s is not None and not math.isfinite(args.duration_s):
        raise UserInputError("--duration-s must be a finite number of seconds")
    cfg = make_config(sizes=args.sizes, duration_s=args.duration_s, threads=args.threads, arch=args.arch,
                      contact_states=args.contact_states, quick=args.quick)
    log = (lambda msg: None) if args.json else (lambda msg: print(msg, file=sys.stderr, flush=True))
    res = run_bench(cfg, log=log)
    if args.json:
        print_json(res)
    else:
        print(format_report(res))
    return 0
