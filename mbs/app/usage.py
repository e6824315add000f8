"""What the command line shares: its exit codes, its one-line usage error, and value parsing.

A leaf module: the CLI, the sweeps and the viewer command import it, and it imports nothing of
``mbs``.
"""

from __future__ import annotations

EXIT_USAGE = 2
EXIT_FAILED = 1


class UsageError(Exception):
    """A one-line user error (exit code 2)."""


def parse_value(text: str):
    """A command-line value: true/yes/on → 1.0, false/no/off → 0.0, a number, or the text."""
    low = text.strip().lower()
    if low in ("true", "yes", "on"):
        return 1.0
    if low in ("false", "no", "off"):
        return 0.0
    try:
        return float(text)
    except ValueError:
        pass
    return text
