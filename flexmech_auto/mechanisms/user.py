"""A mechanism of the user's own as a model: ``path/to/file.py:function``, where the
function returns a `Mechanism` (built from `flexmech_auto.mechanisms.parts`, or by a
factory such as `flexmech_auto.mechanisms.four_bar`).

The model goes through every command as a catalog model does.  Its name carries the
options: ``file.py:function@2mode@exact`` asks the function for ``n_modes=2,
kinematics="exact"``.  Its generated files are cached by the file's content (its SHA-256
is in the model's description, hence in the cache key): an edit to the file derives the
model anew, but an edit to a module the file imports is not seen (change the file itself,
e.g. a comment, to derive again).

Every problem is a `ValueError` naming the file: one that does not exist or does not
load, a missing function, a function without the asked option, one that returns
something else, a mechanism without the parameters R1 (the crank length every run starts
from at 0) and V (the speed curves are swept in), or a rigid assembly that does not
close the loop.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

__all__ = ["is_user_model", "user_model", "UserModel", "user_model_name", "load_mechanism", "ASSEMBLY_TOL"]

# Largest loop-closure residual allowed at the rigid assembly (lengths over L).
ASSEMBLY_TOL = 1e-9
_NAME = re.compile(r"^(?P<path>.+\.py):(?P<function>[A-Za-z_][A-Za-z0-9_]*)(?P<options>(@[A-Za-z0-9]+)*)$")


def is_user_model(name: str) -> bool:
    """True if `name` names a file's function (``...py:function``) rather than a catalog model."""
    return ".py:" in name


def _parse(name: str):
    match = _NAME.match(name)
    if match is None:
        raise ValueError(f"model {name!r}: a mechanism of your own is named path/to/file.py:function "
                         "(a Python file and a function in it that returns a Mechanism)")
    n_modes, kinematics = None, None
    for option in filter(None, match["options"].split("@")):
        if re.fullmatch(r"[1-9][0-9]*mode", option):
            n_modes = int(option[:-4])
        elif option == "exact":
            kinematics = "exact"
        else:
            raise ValueError(f"model {name!r}: unknown option @{option} (@Nmode, @exact)")
    return Path(match["path"]).expanduser().resolve(), match["function"], n_modes, kinematics


def user_model_name(name: str, n_modes: int | None, kinematics: str | None) -> str:
    """The canonical name of a user model: absolute path, function, options."""
    path, function, n0, k0 = _parse(name)
    n_modes = n_modes if n_modes is not None else n0
    kinematics = kinematics or k0
    return (f"{path}:{function}" + (f"@{n_modes}mode" if n_modes is not None else "")
            + ("@exact" if kinematics == "exact" else ""))


@dataclass(frozen=True)
class UserModel:
    """A user model's name taken apart: the file (absolute), the function, the options
    and the file's SHA-256 (read here; nothing is imported)."""

    path: Path
    function: str
    n_modes: int | None
    kinematics: str | None
    digest: str

    @property
    def kwargs(self) -> dict:
        """The options as the function's keyword arguments."""
        out = {}
        if self.n_modes is not None:
            out["n_modes"] = self.n_modes
        if self.kinematics is not None:
            out["kinematics"] = self.kinematics
        return out

    @property
    def model(self) -> str:
        """The model's own name (a C identifier): file stem, function, options."""
        model = re.sub(r"\W", "_", f"{self.path.stem}_{self.function}")
        return (("user_" + model if not model[:1].isalpha() else model) + (f"_{self.n_modes}mode" if self.n_modes else "")
                + ("_exact" if self.kinematics == "exact" else ""))

    @property
    def description(self) -> str:
        return (f"A mechanism of the user's own: {self.path.name}:{self.function}"
                f"({', '.join(f'{k}={v!r}' for k, v in self.kwargs.items())}), file SHA-256 {self.digest[:16]}.")


def user_model(name: str) -> UserModel:
    """The user model `name` (``file.py:function@options``) taken apart; ValueError naming
    the file when it cannot be read."""
    path, function, n_modes, kinematics = _parse(name)
    try:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as err:
        raise ValueError(f"model {name!r}: cannot read {path}: {err.strerror or err}") from None
    return UserModel(path, function, n_modes, kinematics, digest)


def load_mechanism(path: str | Path, function: str, **kwargs):
    """Import `path`, call `function(**kwargs)` and check what it returns (ValueError
    naming the file and the problem)."""
    from .base import Mechanism

    path = Path(path)
    where = f"{path}:{function}"
    if not path.is_file():
        raise ValueError(f"{where}: no such file")
    module_name = "flexmech_user_" + hashlib.sha256(str(path).encode()).hexdigest()[:12]
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except SyntaxError as err:
        raise ValueError(f"{path}: does not load: syntax error at line {err.lineno}: {err.msg}") from None
    except Exception as err:  # the user's module may raise anything while it loads
        raise ValueError(f"{path}: does not load: {type(err).__name__}: {err}") from None
    finally:
        sys.modules.pop(module_name, None)
    build = getattr(module, function, None)
    if not callable(build):
        found = sorted(n for n, v in vars(module).items() if inspect.isfunction(v) and v.__module__ == module_name)
        raise ValueError(f"{where}: {path.name} has no function {function!r}"
                         + (f"; its functions: {', '.join(found)}" if found else ""))
    try:
        accepted = inspect.signature(build).parameters
    except (TypeError, ValueError):
        accepted = {}
    takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in accepted.values())
    for key in kwargs:
        if key not in accepted and not takes_any:
            option = "--modes" if key == "n_modes" else "--kinematics"
            raise ValueError(f"{where}: {option} needs a function that takes {key}=..., and {function}() does not")
    try:
        mechanism = build(**kwargs)
    except Exception as err:  # the user's function, e.g. parts that do not fit together
        raise ValueError(f"{where}: {function}() failed: {type(err).__name__}: {err}") from None
    if not isinstance(mechanism, Mechanism):
        raise ValueError(f"{where}: {function}() must return a Mechanism (flexmech_auto.mechanisms.parts."
                         f"single_loop, or a factory such as flexmech_auto.mechanisms.four_bar), "
                         f"got {type(mechanism).__name__}")
    missing = [p for p in ("R1", "V") if p not in mechanism.parameter_names]
    if missing:
        raise ValueError(f"{where}: the mechanism {mechanism.name} has no parameter {' or '.join(missing)}: every "
                         "model needs R1 (the crank length, 0 at the start of every run) and V (the crank speed, "
                         "swept on resonance curves)")
    try:
        mechanism.validate({})     # the parts' geometry (reach, Grashof) at the defaults, before the assembly
    except ValueError as err:
        raise ValueError(f"{where}: the default parameters of {mechanism.name}: {err}") from None
    _check_assembly(mechanism, where)
    return mechanism


def _check_assembly(mechanism, where: str) -> None:
    """The rigid assembly closes the loop at the default parameters, at R1 = 0 and over a
    crank turn (all modal coordinates zero)."""
    import numpy as np
    import sympy as sp

    u = mechanism.time
    rigid = {q: 0 for q in mechanism.independent}
    guess = dict(zip(mechanism.dependent, mechanism.assembly_guess))
    residual = [sp.sympify(c).subs(rigid).subs(guess) for c in mechanism.holonomic_constraints]
    symbols = [p.symbol for p in mechanism.parameters]
    evaluate = sp.lambdify([u] + symbols, residual, modules="numpy")
    angles = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
    for label, values in (("the default parameters", mechanism.defaults),
                          ("R1 = 0", {**mechanism.defaults, "R1": 0.0})):
        args = [values[p.name] for p in mechanism.parameters]
        worst = 0.0
        for angle in angles:
            with np.errstate(all="ignore"):
                r = np.asarray(evaluate(angle, *args), dtype=complex)
            bad = np.max(np.abs(r)) if np.all(np.isfinite(r)) else math.inf
            if bad > worst:
                worst, at = bad, angle
        if not worst <= ASSEMBLY_TOL:
            raise ValueError(f"{where}: the loop does not close at the rigid assembly at {label} "
                             f"(residual {worst:.3g} at crank angle {at:.3f} rad; allowed {ASSEMBLY_TOL:g}): "
                             "check the assembly_guess (or the parts' lengths and branch)")
