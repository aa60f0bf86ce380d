"""The package's layers (docs/architecture.rst): data flows one way, mechanism ->
equations -> C model -> AUTO runs -> parsed runs -> pure analysis -> settled curves ->
maps and cascades -> studies, API, CLI.

Every module of flexmech_auto belongs to exactly one layer of `LAYERS` (by the longest
dotted prefix of its name) and imports, anywhere in its body (function-local imports
included), only modules of its own layer or of layers listed before it.  No module
imports another module's private name, and the import graph between modules has no
cycle.
"""
import ast
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "flexmech_auto"

# Lowest first: each layer may import itself and the layers before it.
LAYERS = [
    ("base", ("atomic", "progress", "parameters", "reference", "physical", "autobuild")),
    ("mechanisms", ("mechanisms",)),
    ("equations", ("eom",)),
    ("C model", ("codegen",)),
    ("catalog", ("catalog",)),
    ("AUTO runs", ("runner", "native")),
    ("parsed runs", ("fortfiles",)),
    ("pure analysis", ("analysis",)),
    ("settled curves", ("continuation",)),
    ("model files", ("generate",)),
    ("maps and cascades", ("maps",)),
    ("time domain", ("simulation",)),
    ("figures", ("plotting", "plotting_study", "plotting_time", "plotting_rig")),
    ("studies", ("studies",)),
    ("API", ("api", "__init__")),
    ("CLI", ("cli", "__main__")),
]
# These import nothing of the package but themselves (and what is listed with them): the
# runner stdlib only (it builds AUTO with autobuild when asked), the readers no analysis.
LEAVES = {"atomic": (), "progress": (), "reference": (), "autobuild": (), "physical": (), "fortfiles": (),
          "runner": ("autobuild",)}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _layer_of(module: str) -> int:
    """Index in LAYERS of the layer owning `module` (the longest matching prefix)."""
    best = None
    for k, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if module == prefix or module.startswith(prefix + "."):
                if best is None or len(prefix) > best[1]:
                    best = (k, len(prefix))
    if best is None:
        raise AssertionError(f"module {module!r} is in no layer of tests/test_layering.py LAYERS")
    return best[0]


def _resolve(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    """The absolute module (below flexmech_auto) a relative or absolute ImportFrom names."""
    if node.level == 0:
        return (node.module or "").removeprefix("flexmech_auto").lstrip(".")
    base = module.split(".") if module != "__init__" else []
    base = base if is_package else base[:-1]
    base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
    return ".".join(base + (node.module.split(".") if node.module else []))


def _target(name: str) -> str | None:
    """The package module `name` (dotted, below flexmech_auto) refers to: itself, or its
    longest prefix that is a module (a name imported from a module)."""
    parts = name.split(".") if name else []
    while parts:
        if ".".join(parts) in MODULES:
            return ".".join(parts)
        parts = parts[:-1]
    return "__init__" if not name else None


def _imports(module: str, text: str | None = None):
    """(imported module, names taken from it, line) for every package import in the
    module (its source `text`, by default the file's), function-local ones included."""
    path = MODULES.get(module)
    tree = ast.parse(text if text is not None else path.read_text())
    is_package = path is not None and path.name == "__init__.py"
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0 and not (node.module or "").startswith("flexmech_auto"):
                continue
            source = _resolve(module, node, is_package)
            for alias in node.names:
                sub = f"{source}.{alias.name}" if source else alias.name
                if sub in MODULES:            # `from . import x`: a module
                    yield sub, (), node.lineno
                else:
                    yield _target(source), (alias.name,), node.lineno
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("flexmech_auto"):
                    yield _target(alias.name.removeprefix("flexmech_auto").lstrip(".")), (), node.lineno


def test_every_module_is_in_a_layer():
    for module in MODULES:
        _layer_of(module)


def _layer_problems(module: str, text: str | None = None) -> list[str]:
    problems = []
    mine = _layer_of(module)
    for target, _, line in _imports(module, text):
        if target is None or target == module:
            continue
        theirs = _layer_of(target)
        if theirs > mine:
            problems.append(f"{module}:{line} ({LAYERS[mine][0]}) imports {target} ({LAYERS[theirs][0]}), "
                            "a layer above it")
        root = module.split(".")[0]
        if root in LEAVES and target.split(".")[0] not in (root, *LEAVES[root]):
            problems.append(f"{module}:{line} imports {target}: {root} imports nothing of the package")
    return problems


def _private_problems(module: str, text: str | None = None) -> list[str]:
    return [f"{module}:{line} imports the private name {name} of {target}"
            for target, names, line in _imports(module, text) for name in names
            if name.startswith("_") and not name.startswith("__")]


def test_package_imports_go_one_way():
    problems = [p for module in MODULES for p in _layer_problems(module)]
    assert not problems, "\n".join(problems)


def test_no_module_imports_another_modules_private_name():
    problems = [p for module in MODULES for p in _private_problems(module)]
    assert not problems, "\n".join(problems)


def test_package_imports_have_no_cycle():
    graph = {m: sorted({t for t, _, _ in _imports(m) if t is not None and t != m
                        and not (MODULES[t].name == "__init__.py" and m.startswith(t + "."))})
             for m in MODULES}
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in graph[m]:
            if state.get(t) == "open":
                cycles.append(" -> ".join(stack[stack.index(t):] + [t]))
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = "done"

    for m in graph:
        if m not in state:
            visit(m)
    assert not cycles, "\n".join(cycles)


def test_the_checks_see_function_local_imports_upward_and_private():
    # a module of the maps layer that reaches up to the studies and takes a private name
    # of the settling step, both inside a function body: each is found, with its line
    text = ("def f():\n    from ..studies.paper import Study\n"
            "    from ..continuation.settle import _settle_sweep\n")
    assert _layer_problems("maps.sweep", text) == [
        "maps.sweep:2 (maps and cascades) imports studies.paper (studies), a layer above it"]
    assert _private_problems("maps.sweep", text) == [
        "maps.sweep:3 imports the private name _settle_sweep of continuation.settle"]
    # absolute imports too, and a leaf layer may import nothing of the package
    assert _layer_problems("runner.run", "import flexmech_auto.analysis.events\n") == [
        "runner.run:1 (AUTO runs) imports analysis.events (pure analysis), a layer above it",
        "runner.run:1 imports analysis.events: runner imports nothing of the package"]


# Third-party packages each layer may import: the runner stdlib only, the readers numpy
# only, the symbolic layers sympy (and numpy for a user's mechanism's assembly check).
THIRD_PARTY = {
    "runner": set(),
    "autobuild": set(),
    "atomic": set(),
    "progress": set(),
    "fortfiles": {"numpy"},
    "mechanisms": {"sympy", "numpy"},
    "eom": {"sympy"},
    "physical": {"numpy"},
    "continuation": {"numpy"},
}
STDLIB = frozenset(sys.stdlib_module_names)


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
    for module, path in MODULES.items():
        root = module.split(".")[0]
        if root in THIRD_PARTY:
            extra = _third_party(path) - THIRD_PARTY[root]
            if extra:
                problems.append(f"{module} imports {sorted(extra)}")
    assert not problems, "\n".join(problems)


# No hand-written module over about 400 lines (issue 18): small modules named for what
# they own.  Generated text (templates) is not Python and not counted.
MAX_LINES = 420


def test_no_module_is_over_about_400_lines():
    long = {m: n for m, p in MODULES.items() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, ", ".join(f"{m}: {n} lines" for m, n in sorted(long.items()))


# One implementation each (issue 18): the run step, the polyline distance, the atomic
# writer, the constants writer, the progress line.  Each call or construct below appears
# only in the modules listed with it (the runner's own file moves are its business).
ONE_PLACE = {
    "run_auto(": ("runner.run", "continuation.run"),               # the run step
    "einsum(": ("analysis.geometry",),                              # the polyline distance
    "os.replace(": ("atomic", "runner.run"),                        # the atomic writer
    "render_constants(": ("continuation.constants", "generate"),    # the constants writer (generate: auto_models/)
    "file=sys.stderr": ("progress", "cli", "cli.commands"),         # the progress line (and the CLI's own errors)
}


def test_each_concern_has_one_implementation():
    problems = []
    for needle, homes in ONE_PLACE.items():
        for module, path in MODULES.items():
            if needle in path.read_text() and module not in homes:
                problems.append(f"{module} has {needle!r}, which belongs to {', '.join(homes)}")
    assert not problems, "\n".join(problems)
