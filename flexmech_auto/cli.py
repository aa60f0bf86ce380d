"""The `flexmech` command: argparse glue over the pipeline.  No logic of its own."""
from __future__ import annotations

import argparse
import sys

from . import __version__
from .runner import AutoError, AutoInstall


def _cmd_info(args: argparse.Namespace) -> int:
    install = AutoInstall.locate(args.auto_dir)
    print(f"flexmech-auto {__version__}")
    print(f"AUTO-07p: {install.root} (found via {install.source}); header: {install.include_dir}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flexmech", description=__doc__)
    parser.add_argument("--version", action="version", version=f"flexmech-auto {__version__}")
    parser.add_argument("--auto-dir", default=None, help="an AUTO-07p build to use (default: $AUTO_DIR, then make auto's build)")
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="show the AUTO install in use")
    info.set_defaults(func=_cmd_info)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (AutoError, ValueError) as err:
        print(f"flexmech: error: {err}", file=sys.stderr)
        return 2
