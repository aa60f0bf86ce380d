"""The `flexmech` command: argparse (`parser`) and printing (`commands`) over the Python
API (`flexmech_auto.api`) and the studies.  `main` runs one command and turns a bad
input or a failed AUTO run into a one-line error; `command` is the console script."""
from __future__ import annotations

import gc
import re
import sys

from ..runner import AutoError
from .commands import finish_plotting
from .parser import build_parser

__all__ = ["build_parser", "command", "main"]


def command() -> int:
    """The `flexmech` console script: `main`, then a quick exit.

    Every result is written (atomically) by then.  Freezing the heap spares the
    interpreter's final garbage collection over matplotlib's objects: 0.07 s of a 0.8 s
    `flexmech curve` (bench/README.md, "Changes and what they saved")."""
    code = main()
    sys.stdout.flush()
    gc.freeze()
    return code


# A range whose first end is negative (``--over F -0.05:0.03``): argparse would take it
# for an option.  No option of ours starts with a dash and a digit.
_NEGATIVE_RANGE = re.compile(r"-\.?\d[\d.eE+-]*:")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args([f" {a}" if _NEGATIVE_RANGE.match(a) else a for a in argv])
    try:
        return args.func(args)
    except (AutoError, ValueError) as err:
        print(f"flexmech: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:          # e.g. an --out that cannot be created: a file in the way, no permission
        where = f" {err.filename}" if err.filename else ""
        print(f"flexmech: error: cannot write{where}: {err.strerror or err}", file=sys.stderr)
        return 2
    finally:
        finish_plotting()
