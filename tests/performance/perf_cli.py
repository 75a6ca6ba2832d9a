"""Run the fastbowl CLI in-process for the performance tests."""

from __future__ import annotations


def cli(argv: list[str]) -> int:
    """``fastbowl ARGV`` through ``fastbowl.cli.main`` (errors print to stderr); the exit status."""
    from fastbowl.cli import main

    return main(argv)
