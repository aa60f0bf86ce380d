"""Imports go one way (STYLE.md section 1): a table of what each layer may import.

mechanisms -> eom -> codegen -> runner -> fortfiles -> analysis -> plotting/cli, with:
fortfiles imports nothing above it, runner imports nothing from the package, plotting
never imports codegen or the runner, and nothing imports cli.
"""
import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "flexmech_auto"

# layer -> package layers it may import (besides itself)
ALLOWED = {
    "parameters": set(),
    "mechanisms": {"parameters"},
    "eom": {"mechanisms"},
    "codegen": {"eom", "mechanisms"},
    "runner": {"autobuild"},
    "autobuild": set(),
    "native": {"runner"},
    "fortfiles": set(),
    "analysis": {"fortfiles", "reference"},
    "physical": set(),
    "reference": set(),
    "plotting": {"analysis", "fortfiles", "physical"},
    "plotting_study": {"analysis", "fortfiles", "physical", "plotting"},
    "atomic": set(),
    "relocation": {"codegen", "runner", "fortfiles", "analysis", "atomic"},
    "pipeline": {"mechanisms", "eom", "codegen", "runner", "fortfiles", "analysis", "physical", "reference",
                 "atomic", "relocation", "parameters"},
    "simulation": {"analysis", "atomic", "codegen", "fortfiles", "native", "pipeline", "runner", "parameters"},
    "plotting_time": {"analysis", "plotting", "simulation", "fortfiles"},
    "cascade": {"analysis", "atomic", "codegen", "pipeline", "relocation", "runner"},
    "studies": {"pipeline", "api", "plotting", "plotting_study", "analysis", "atomic", "codegen", "runner",
                "reference", "fortfiles", "mechanisms"},
    "api": {"cascade", "simulation", "codegen", "runner", "analysis", "pipeline", "plotting", "physical"},
    "cli": {"autobuild", "mechanisms", "eom", "codegen", "runner", "fortfiles", "analysis", "physical",
            "plotting", "pipeline", "reference", "__init__", "atomic", "relocation", "api", "simulation",
            "plotting_time", "cascade", "studies"},
    "__init__": {"runner", "fortfiles", "mechanisms", "eom", "codegen", "analysis", "pipeline", "physical", "api"},
    "__main__": {"cli"},
}


def _layer(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0].removesuffix(".py")


def _imported_layers(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    layer_parts = path.relative_to(PACKAGE).parts
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0:
                mod = node.module or ""
                if mod.startswith("flexmech_auto."):
                    found.add(mod.split(".")[1])
                elif mod == "flexmech_auto":
                    found.add("__init__")
                continue
            # relative import: resolve against this module's package
            base = list(layer_parts[:-1])[: len(layer_parts) - node.level]
            target = base + (node.module.split(".") if node.module else [])
            if target:
                found.add(target[0].removesuffix(".py"))
            else:  # `from . import x` at the package top: a module, or a name of __init__
                for alias in node.names:
                    is_module = (PACKAGE / alias.name).is_dir() or (PACKAGE / f"{alias.name}.py").is_file()
                    found.add(alias.name if is_module else "__init__")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("flexmech_auto."):
                    found.add(alias.name.split(".")[1])
    return found


def test_package_imports_go_one_way():
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        layer = _layer(path)
        assert layer in ALLOWED, f"{path.relative_to(PACKAGE)}: layer {layer!r} is not in the table"
        bad = _imported_layers(path) - ALLOWED[layer] - {layer}
        if bad:
            problems.append(f"{path.relative_to(PACKAGE)} imports {sorted(bad)}")
    assert not problems, "\n".join(problems)


# Third-party packages each layer may import (STYLE.md section 1): the runner stdlib only,
# the readers numpy only, the symbolic layers sympy only.
THIRD_PARTY = {
    "runner": {"autobuild"},
    "autobuild": set(),
    "fortfiles": {"numpy"},
    "mechanisms": {"sympy"},
    "eom": {"sympy"},
    "physical": {"numpy"},
}
STDLIB = frozenset(__import__("sys").stdlib_module_names)


def _third_party(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return {n for n in names if n not in STDLIB and n != "flexmech_auto"}


def test_layers_import_only_their_third_party_packages():
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        layer = _layer(path)
        if layer in THIRD_PARTY:
            extra = _third_party(path) - THIRD_PARTY[layer]
            if extra:
                problems.append(f"{path.relative_to(PACKAGE)} imports {sorted(extra)}")
    assert not problems, "\n".join(problems)
