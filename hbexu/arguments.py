"""Argument types and shared options of the ``hbexu`` subcommands (below :mod:`hbexu.cli` and every
``command.py``, so that they import it and not each other)."""

from __future__ import annotations

import argparse
import math


def _int_at_least(text: str, minimum: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    return _int_at_least(text, 1)


def non_negative_int(text: str) -> int:
    """An argparse type: an integer >= 0."""
    return _int_at_least(text, 0)


def finite_float(text: str) -> float:
    """An argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def add_allow_failed_option(command: argparse.ArgumentParser) -> None:
    """The ``--allow-failed`` option of the commands that read a result directory."""
    command.add_argument("--allow-failed", action="store_true",
                         help="also read the result of a failed run (marked as failed in what is written); an "
                              "incomplete result folder is refused all the same")
