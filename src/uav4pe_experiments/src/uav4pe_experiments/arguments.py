"""Command-line value types shared by the experiments commands (``sim``, ``experiments run/search/...``).

Each rejects a bad value while the arguments are parsed, before anything is created, with argparse's one-line
``error: argument --seed: must be >= 0, got -5`` and exit status 2.
"""
from __future__ import annotations

import argparse
import math

#: the longest mission a command accepts (the planner configurations' own limit)
MAX_RUN_TIME_S = 86_400.0


def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("expected a non-negative integer, got %r" % text) from None
    if value < 0:
        raise argparse.ArgumentTypeError("must be >= 0, got %d" % value)
    return value


def positive_int(text: str) -> int:
    value = non_negative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be >= 1, got %d" % value)
    return value


def positive_seconds(text: str) -> float:
    """A finite number of seconds, above 0 and at most a day."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("expected a number of seconds, got %r" % text) from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError("must be a positive number of seconds, got %s" % text)
    if value > MAX_RUN_TIME_S:
        raise argparse.ArgumentTypeError("must be at most %g s (a day), got %s" % (MAX_RUN_TIME_S, text))
    return value


class OneLineErrorParser(argparse.ArgumentParser):
    """Usage errors as a single line on stderr (exit status 2), like every other bad input."""

    def error(self, message):
        self.exit(2, "%s: error: %s\n" % (self.prog, message))
