"""The mechanisms this package generates AUTO models for, by name.

Each entry builds the symbolic `Mechanism` and says how its C file starts (STPNT).  The
model directory `auto_models/NAME/` is generated from exactly this.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass
from typing import Callable

from .codegen.spec import ModelSpec
from .mechanisms.user import is_user_model, user_model, user_model_name


@dataclass(frozen=True)
class CatalogEntry:
    """How to build one model: the mechanism factory (with its arguments) and the C spec.

    `factory` names the factory as ``module:function``; it is imported only when the
    mechanism is built (`build`), so that reading the catalog needs no SymPy."""

    factory: str
    kwargs: dict
    spec: ModelSpec
    homotopy: str            # parameter continued from its trivial value to the requested one
    continuation: str        # parameter swept on resonance curves (the crank speed V)

    @property
    def build(self) -> Callable:
        """The mechanism factory (imports its module, and SymPy with it); for a user's
        ``file.py:function``, the checked loader of `mechanisms.user.load_mechanism`."""
        module, function = self.factory.rsplit(":", 1)
        if module.endswith(".py"):
            from .mechanisms.user import load_mechanism

            return lambda **kwargs: load_mechanism(module, function, **kwargs)
        return getattr(importlib.import_module(module), function)

    @property
    def recipe(self) -> str:
        """The call that builds the mechanism, e.g. ``...slider_crank:slider_crank(n_modes=1)``."""
        return self.spec.origin


_SLIDER_CRANK_DESCRIPTION = """\
Slider-crank with a flexible connecting rod (Beale & Lee 1996, section 4.1, Fig. 3):
rigid crank R1 = a/L at constant speed, pinned-pinned rod with one bending mode
gamma = q1/L (eq. 22), floating frame from the crank pin, foreshortening of the tip,
slider of mass M = Ms/(mbar L) under the force F; the paper's simplified kinetic energy
(eq. 24-25).  Non-dimensional (eq. 34): V = crank speed / first natural frequency of
the pinned-pinned rod, mu1 the modal damping of eq. 35.  Equations (35)-(39)."""


_FOUR_BAR_DESCRIPTION = """\
Four-bar linkage with a flexible coupler (Beale & Lee 1996, section 4.2, Fig. 7): rigid
crank R1 = a1/L at constant speed (counter-clockwise, crank angle u from the ground
line), pinned-pinned coupler with one bending mode gamma = mid-span deflection / L and
its floating frame from the crank pin A to the follower pin B, foreshortening, the
simplified kinetic energy of the slider-crank; rigid follower R3 = a3/L, a slender rod
of mass M = m3/(mbar L) pivoted at (R4, 0); open assembly (B above the ground line)."""


# Every model starts from its exact trivial orbit at R1 = 0 (STPNT), at V = 0.1, and a
# homotopy in R1 carries it to the requested crank length; curves are swept in V.
_START = {"R1": 0.0, "V": 0.1}
_HOMOTOPY_NOTE = "\n * a homotopy in R1 carries it to the requested crank length."


_SLIDER_CRANK = "flexmech_auto.mechanisms.slider_crank:slider_crank"
_FOUR_BAR = "flexmech_auto.mechanisms.four_bar:four_bar"
_FOUR_BAR_2FLEX = "flexmech_auto.mechanisms.four_bar_2flex:four_bar_2flex"

_FOUR_BAR_2FLEX_DESCRIPTION = """\
Four-bar linkage with a flexible coupler and a flexible follower (the paper's future
work, section 5): the four-bar of section 4.2 (crank R1, coupler with one bending mode
gamma, counter-clockwise crank, open assembly), whose follower R3 = a3/L is flexible
too: one pinned-pinned mode eta (deflection / L) in a floating frame from its ground
pivot (R4, 0) to the coupler pin B, mass per length (M/R3) mbar, bending stiffness
S3 EI, the coupler's modal damping law."""


def _entry(name: str, factory: str, kwargs: dict, start_note: str, description: str) -> CatalogEntry:
    call = ", ".join(f"{k}={v!r}" for k, v in kwargs.items())
    origin = f"{factory}({call})"
    spec = ModelSpec(name=name, origin=origin, start=dict(_START), start_note=start_note + _HOMOTOPY_NOTE,
                     description=description)
    return CatalogEntry(factory=factory, kwargs=kwargs, spec=spec, homotopy="R1", continuation="V")


def _entries() -> dict[str, CatalogEntry]:
    entries = {
        "slider_crank": _entry(
            "slider_crank", _SLIDER_CRANK, {"n_modes": 1, "kinematics": "simplified"},
            "gamma = 0 is an exact periodic orbit at R1 = 0 (the crank does not move the rod);",
            _SLIDER_CRANK_DESCRIPTION),
        "slider_crank_2mode": _entry(
            "slider_crank_2mode", _SLIDER_CRANK, {"n_modes": 2, "kinematics": "simplified"},
            "gamma1 = gamma2 = 0 is an exact periodic orbit at R1 = 0;",
            _SLIDER_CRANK_DESCRIPTION.replace("one bending mode\ngamma = q1/L (eq. 22)",
                                              "two bending modes\ngamma1, gamma2 (eq. 22 extended to sin(2 pi x/L))")),
    }
    # The four-bar and its other conventions (issue 6: the direction of rotation and the
    # assembly branch move the speeds at the 1e-3 level): clockwise crank, crossed branch.
    variants = (
        ("", {}, ("", "")),
        ("_cw", {"direction": -1},
         ("counter-clockwise, crank angle u from the ground\nline", "clockwise, crank angle -u from the ground\nline")),
        ("_crossed", {"branch": "crossed"},
         ("open assembly (B above the ground line)", "crossed assembly (B below the ground line)")),
    )
    for suffix, change, (old_words, new_words) in variants:
        kwargs = {"n_modes": 1, "direction": 1, "branch": "open", "kinematics": "simplified", **change}
        description = _FOUR_BAR_DESCRIPTION.replace(old_words, new_words) if old_words else _FOUR_BAR_DESCRIPTION
        entries["four_bar" + suffix] = _entry(
            "four_bar" + suffix, _FOUR_BAR, kwargs,
            "gamma = 0 with the linkage at rest is an exact periodic orbit at R1 = 0;", description)
    entries["four_bar_2flex"] = _entry(
        "four_bar_2flex", _FOUR_BAR_2FLEX, {"n_modes": 1, "kinematics": "simplified"},
        "gamma = eta = 0 with the linkage at rest is an exact periodic orbit at R1 = 0;",
        _FOUR_BAR_2FLEX_DESCRIPTION)
    return entries


CATALOG = _entries()


_DERIVED = re.compile(r"^(?P<base>.+?)(?:_(?P<n>[1-9][0-9]*)mode)?(?P<exact>_exact)?$")
MAX_MODES = 6
KINEMATICS = ("simplified", "exact")


def catalog_entry(name: str) -> CatalogEntry:
    """The catalog entry of model `name` (ValueError listing the known names).

    ``NAME_Nmode`` is model NAME with N bending modes on each flexible link (1 <= N <=
    MAX_MODES), and ``NAME_exact`` (or ``NAME_Nmode_exact``) the same with the exact
    kinematics of the flexible links (their foreshortening velocity kept in the kinetic
    energy), for every NAME whose factory takes these options: derived here, not listed
    in the catalog, so that `auto_models/` keeps the paper's models."""
    if name in CATALOG:
        return CATALOG[name]
    if is_user_model(name):
        return user_catalog_entry(name)
    match = _DERIVED.match(name)
    base = CATALOG.get(match["base"]) if match and (match["n"] or match["exact"]) else None
    known = (f"unknown model {name!r}; known models: {', '.join(sorted(CATALOG))}, NAME_Nmode for N bending "
             "modes, NAME_exact for the exact kinematics, or path/to/file.py:function for a mechanism of your own")
    if base is None:
        raise ValueError(known) from None
    kwargs = dict(base.kwargs)
    notes = []
    if match["n"]:
        if "n_modes" not in kwargs:
            raise ValueError(f"{name!r}: model {match['base']!r} has no choice of modes")
        n = int(match["n"])
        if not 1 <= n <= MAX_MODES:
            raise ValueError(f"{name!r}: the number of modes must be between 1 and {MAX_MODES}, got {n}")
        if n == kwargs["n_modes"] and not match["exact"]:
            return base
        kwargs["n_modes"] = n
        notes.append(f"Here with {n} pinned-pinned bending modes (sin(k pi x/L), k = 1..{n}).")
    if match["exact"]:
        if "kinematics" not in kwargs:
            raise ValueError(f"{name!r}: model {match['base']!r} has no choice of kinematics")
        kwargs["kinematics"] = "exact"
        notes.append("Exact kinematics: the foreshortening velocity of the flexible links is kept in the "
                     "kinetic energy (the paper drops it).")
    description = base.spec.description + "\n" + "\n".join(notes)
    return _entry(name, base.factory, kwargs, base.spec.start_note.replace(_HOMOTOPY_NOTE, ""), description)


def user_catalog_entry(name: str) -> CatalogEntry:
    """The entry of a user model ``file.py:function@options`` (reads the file's bytes;
    imports nothing): built like a catalog model's."""
    user = user_model(name)
    return _entry(user.model, f"{user.path}:{user.function}", user.kwargs,
                  "the modal coordinates = 0 with the rigid loop at rest is an exact periodic orbit at R1 = 0;",
                  user.description)


def model_name(name: str, n_modes: int | None, kinematics: str | None = None) -> str:
    """The model of `name` with `n_modes` bending modes and `kinematics` (None: as named)."""
    # the options are checked first, for a user's model as for the catalog's
    if n_modes is not None and (isinstance(n_modes, bool) or not isinstance(n_modes, int)
                                or not 1 <= n_modes <= MAX_MODES):
        raise ValueError(f"the number of modes must be an integer between 1 and {MAX_MODES}, got {n_modes!r}")
    if kinematics is not None and kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {', '.join(KINEMATICS)}, got {kinematics!r}")
    if is_user_model(name):
        return user_model_name(name, n_modes, kinematics)
    if n_modes is None and kinematics is None:
        return name
    match = _DERIVED.match(name)
    if match and match["base"] in CATALOG:
        base = match["base"]
        n_modes = n_modes if n_modes is not None else (int(match["n"]) if match["n"] else None)
        kinematics = kinematics or ("exact" if match["exact"] else None)
    else:
        base = name
    entry = catalog_entry(base)
    if n_modes is not None and "n_modes" not in entry.kwargs:
        raise ValueError(f"model {base!r} has no choice of modes")
    if kinematics is not None and "kinematics" not in entry.kwargs:
        raise ValueError(f"model {base!r} has no choice of kinematics")
    derived = base
    if n_modes is not None and n_modes != entry.kwargs["n_modes"]:
        derived += f"_{n_modes}mode"
    if kinematics == "exact":
        derived += "_exact"
    return derived
