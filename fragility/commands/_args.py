"""Argument types shared by several commands (stdlib only)."""

import argparse


def contact_model(text: str) -> int:
    """A contact model number 1-4 (seed Table 1), for argparse ``type=``."""
    try:
        m = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid model {text!r} (choose 1, 2, 3 or 4)") from None
    if m not in (1, 2, 3, 4):
        raise argparse.ArgumentTypeError(f"unknown contact model {m} (choose 1, 2, 3 or 4)")
    return m
