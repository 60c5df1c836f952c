"""The command line from the wheel: ``sonarq train|eval|convert`` and ``sonarq-train``,
``sonarq-eval``, ``sonarq-convert`` run the same Rust code as the cargo binaries, with the same
flags and exit codes (0 success, 1 a failed run or bad input, 2 a usage error)."""

from __future__ import annotations

import sys

from sonarq._sonarq import cli

__all__ = ["convert", "eval", "main", "train"]


def _run(command: list[str]) -> None:
    sys.exit(cli(["sonarq", *command, *sys.argv[1:]]))


def main() -> None:
    """``sonarq <train|eval|convert> [OPTIONS]``."""
    _run([])


def train() -> None:
    """``sonarq-train [OPTIONS]``, the same as ``sonarq train``."""
    _run(["train"])


def eval() -> None:
    """``sonarq-eval [OPTIONS]``, the same as ``sonarq eval``."""
    _run(["eval"])


def convert() -> None:
    """``sonarq-convert IN OUT``, the same as ``sonarq convert``."""
    _run(["convert"])
