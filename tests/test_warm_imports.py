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


def test_a_family_name_gives_its_function_also_after_its_module_is_imported():
    # the catalog imports flexmech_auto.mechanisms.four_bar by its factory path; the
    # import system then sets the package's attribute four_bar to that module
    code = ("import importlib\n"
            "importlib.import_module('flexmech_auto.mechanisms.four_bar')\n"
            "import flexmech_auto.mechanisms.slider_crank\n"
            "from flexmech_auto.mechanisms import four_bar, slider_crank\n"
            "import flexmech_auto.mechanisms as m\n"
            "print(callable(four_bar) and callable(slider_crank) and four_bar.__name__, type(m.slider_crank).__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["four_bar", "function"]


def test_package_import_loads_no_submodule_until_a_name_is_used():
    # flexmech_auto's re-exports load on first use: `import flexmech_auto` (the CLI's
    # first line) imports neither numpy nor the maps, rigs and studies
    code = ("import sys, flexmech_auto as fm\n"
            "before = sorted(m for m in sys.modules if m.startswith('flexmech_auto.') or m == 'numpy')\n"
            "fm.read_fort7, fm.Curve\n"
            "print(before, callable(fm.read_fort7), fm.Curve.__module__, set(fm.__all__) <= set(dir(fm)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["[]", "True", "flexmech_auto.api.results", "True"]
