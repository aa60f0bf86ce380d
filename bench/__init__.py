"""Benchmarks: each module has ``run() -> dict`` that measures side by side in one run and
prints what it measured (``python -m bench`` runs them all, ``make bench``)."""
