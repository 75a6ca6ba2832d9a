"""The ``fastbowl`` command line: a thin layer; every command is a call into the library.

Each command lives in its own module ``fastbowl.cli.<name>`` with a ``register(subparsers)``
function that adds its parser and sets ``func``. Modules import heavy dependencies lazily so
``fastbowl --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from fastbowl.errors import InputError

# One entry per command module (add yours here).
COMMAND_MODULES = (
    "simulate",
    "inertia",
    "fit_strength",
    "sec_stiffness",
    "build_bowler",
    "c3d_info",
    "process",
    "fourier",
    "synth",
    "history",
    "study",
    "report",
    "match",
    "optimise",
    "determine",
    "export",
)


class _Version(argparse.Action):
    """``--version``: the versions, looked up only when asked for."""

    def __call__(self, parser, namespace, values, option_string=None):
        from fastbowl.provenance import version_text

        print(version_text())
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fastbowl",
        description="Subject-specific simulation of the front foot contact phase of fast bowling.",
    )
    parser.add_argument("--version", action=_Version, nargs=0,
                        help="print the versions of fastbowl, numpy, scipy, numba and llvmlite")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(f"fastbowl.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"fastbowl: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fastbowl: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `fastbowl c3d-info FILE | head`
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
