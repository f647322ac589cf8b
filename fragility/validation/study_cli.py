"""The command-line ends the validation studies share (``python -m fragility.validation.<study>``):
the options of a study run per profile pair, and printing its result as one JSON object or as the
README's markdown table with a line saying what was run and how long it took."""

from __future__ import annotations

import argparse
import time


def pair_study_parser(description: str) -> argparse.ArgumentParser:
    """``--seeds``, ``--duration-s`` and ``--json`` of a study that runs validation case b per
    profile pair (fragility.validation.profile_pairs, model5_reference)."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--seeds", type=int, default=2, help="irregularity samples per pair and model (default 2)")
    p.add_argument("--duration-s", type=float, default=12.0, help="simulated time per case (default 12 s)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def print_study(as_json: bool, payload: dict, table: str, what: str, t0: float) -> int:
    """Print a study's result: ``payload`` with its wall time as one JSON object, or the markdown
    ``table`` and "(what, N s)"; returns the exit code 0."""
    if as_json:
        from fragility.jsonout import print_json

        print_json({**payload, "wall_s": round(time.time() - t0, 1)})
    else:
        print(table)
        print(f"\n({what}, {time.time() - t0:.0f} s)")
    return 0
