"""The mechanisms this package generates AUTO models for, by name.

Each entry builds the symbolic `Mechanism` and says how its C file starts (STPNT).  The
model directory `auto_models/NAME/` is generated from exactly this.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..mechanisms.four_bar import four_bar
from ..mechanisms.slider_crank import slider_crank
from .auto_c import ModelSpec


@dataclass(frozen=True)
class CatalogEntry:
    """How to build one model: the mechanism factory (with its arguments) and the C spec."""

    build: Callable
    kwargs: dict
    spec: ModelSpec
    homotopy: str            # parameter continued from its trivial value to the requested one
    continuation: str        # parameter swept on resonance curves (the crank speed V)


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


def _entries() -> dict[str, CatalogEntry]:
    entries = {
        "slider_crank": CatalogEntry(
            build=slider_crank,
            kwargs={"n_modes": 1},
            spec=ModelSpec(
                name="slider_crank",
                origin="flexmech_auto.mechanisms.slider_crank:slider_crank(n_modes=1)",
                start={"R1": 0.0, "V": 0.1},
                start_note="gamma = 0 is an exact periodic orbit at R1 = 0 (the crank does not move the rod);\n"
                " * a homotopy in R1 carries it to the requested crank length.",
                description=_SLIDER_CRANK_DESCRIPTION,
            ),
            homotopy="R1",
            continuation="V",
        ),
        "slider_crank_2mode": CatalogEntry(
            build=slider_crank,
            kwargs={"n_modes": 2},
            spec=ModelSpec(
                name="slider_crank_2mode",
                origin="flexmech_auto.mechanisms.slider_crank:slider_crank(n_modes=2)",
                start={"R1": 0.0, "V": 0.1},
                start_note="gamma1 = gamma2 = 0 is an exact periodic orbit at R1 = 0;\n"
                " * a homotopy in R1 carries it to the requested crank length.",
                description=_SLIDER_CRANK_DESCRIPTION.replace(
                    "one bending mode\ngamma = q1/L (eq. 22)",
                    "two bending modes\ngamma1, gamma2 (eq. 22 extended to sin(2 pi x/L))",
                ),
            ),
            homotopy="R1",
            continuation="V",
        ),
        "four_bar": CatalogEntry(
            build=four_bar,
            kwargs={"n_modes": 1},
            spec=ModelSpec(
                name="four_bar",
                origin="flexmech_auto.mechanisms.four_bar:four_bar(n_modes=1, direction=1, branch='open')",
                start={"R1": 0.0, "V": 0.1},
                start_note="gamma = 0 with the linkage at rest is an exact periodic orbit at R1 = 0;\n"
                " * a homotopy in R1 carries it to the requested crank length.",
                description=_FOUR_BAR_DESCRIPTION,
            ),
            homotopy="R1",
            continuation="V",
        ),
    }
    # The four-bar's other conventions (issue 6: the direction of rotation and the
    # assembly branch move the speeds at the 1e-3 level): clockwise crank, crossed branch.
    base = entries["four_bar"]
    variants = (
        ("_cw", {"direction": -1},
         ("counter-clockwise, crank angle u from the ground\nline", "clockwise, crank angle -u from the ground\nline")),
        ("_crossed", {"branch": "crossed"},
         ("open assembly (B above the ground line)", "crossed assembly (B below the ground line)")),
    )
    for suffix, kwargs, (old_words, new_words) in variants:
        call = {"n_modes": 1, "direction": 1, "branch": "open", **kwargs}
        entries["four_bar" + suffix] = CatalogEntry(
            build=four_bar,
            kwargs=call,
            spec=ModelSpec(
                name="four_bar" + suffix,
                origin=f"flexmech_auto.mechanisms.four_bar:four_bar(n_modes=1, direction={call['direction']}, "
                       f"branch={call['branch']!r})",
                start=base.spec.start,
                start_note=base.spec.start_note,
                description=base.spec.description.replace(old_words, new_words),
            ),
            homotopy="R1",
            continuation="V",
        )
    return entries


CATALOG = _entries()


def catalog_entry(name: str) -> CatalogEntry:
    """The catalog entry of model `name` (ValueError listing the known names)."""
    try:
        return CATALOG[name]
    except KeyError:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(sorted(CATALOG))}") from None
