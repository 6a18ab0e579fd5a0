"""Option types the commands share."""

from __future__ import annotations


def jobs(text):
    """--jobs: a whole number ≥ 1, or "auto"."""
    import argparse
    if text == "auto":
        return text
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed a whole number ≥ 1 or auto")
    return value
