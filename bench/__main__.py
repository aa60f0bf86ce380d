"""Run every benchmark module's ``run()`` in turn: ``python -m bench [name ...]``."""

from __future__ import annotations

import importlib
import json
import sys

# Benchmark modules of this package, in the order they run.
MODULES = ("fort8_parse", "slider_crank_curve", "boundaries", "events_curve", "whole_call", "scaling", "simulate",
           "hidden_zones", "cascade")


def main(argv: list[str]) -> int:
    names = argv or list(MODULES)
    unknown = [n for n in names if n not in MODULES]
    if unknown:
        print(f"unknown benchmark(s) {unknown}; known: {list(MODULES)}", file=sys.stderr)
        return 2
    results = {}
    for name in names:
        module = importlib.import_module(f"bench.{name}")
        results[name] = module.run()
    print(json.dumps(results, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
