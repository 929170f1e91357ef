"""The ``beetdem`` command line.

Each sub-command lives in its own module under ``beetdem.cli`` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (a callable
taking the parsed namespace and returning an exit code).  Listing a module in
:data:`COMMAND_MODULES` is all it takes to add a command.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES = (
    "paper_stats",
    "repose_angle",
    "clump",
    "beet",
    "run",
    "calibrate",
    "tolerance_report",
    "run_repose", "reproduce",
)


class UserError(Exception):
    """An error caused by the user's input: printed as one line, exit code 2."""


def build_parser() -> argparse.ArgumentParser:
    from beetdem import __version__

    parser = argparse.ArgumentParser(
        prog="beetdem", description="DEM calibration of sugar-beet contact parameters: bench tests, "
        "piles, the paper's calibration pipelines and its reproduction (SI inside; mm and degrees "
        "in options and CSV columns).")
    parser.add_argument("--version", action="version", version=f"beetdem {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"beetdem.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (UserError, ValueError, FileNotFoundError) as exc:
        print(f"beetdem {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
