"""A warm call (its model in the cache) imports no SymPy: the package, its CLI, the API
and the continuation core load without it, and `flexmech_auto.mechanisms` gives its
names on first use.  (The CLI's import with SymPy took 1.45 s of a 0.73 s budget.)"""
import subprocess
import sys

HEAVY = ("sympy", "scipy", "matplotlib")


def test_cli_api_and_core_import_without_sympy_scipy_or_matplotlib():
    code = ("import sys, flexmech_auto, flexmech_auto.cli, flexmech_auto.api, flexmech_auto.continuation.curve, "
            "flexmech_auto.continuation.settle, flexmech_auto.catalog, flexmech_auto.mechanisms.user\n"
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_mechanisms_names_load_on_first_use():
    from flexmech_auto import mechanisms
    from flexmech_auto.mechanisms import Mechanism, parts, slider_crank

    assert isinstance(slider_crank(), Mechanism)
    assert parts.Crank is mechanisms.Crank
    assert set(mechanisms.__all__) <= set(dir(mechanisms))
