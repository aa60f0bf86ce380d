"""What each part of a mechanism built from parts (`flexmech_auto.mechanisms.parts`) is
in physical terms: its quantities (lengths, masses, stiffnesses, inertias, forces) as
expressions in the mechanism's non-dimensional parameters, in the scaling of Beale & Lee
1996, eq. (34).  Plain data for `flexmech_auto.parameters.ParameterTable.dimensions`,
through which a rig in physical units maps onto the parameters
(`flexmech_auto.physical.map_rig`).
"""

from __future__ import annotations


def part_dimensions(links, end, value) -> tuple:
    """What each part's physical quantity is in the parameters, as `parts.single_loop` uses it:
    ``(quantity, kind, expression)``, the quantity over its scale (a length over ``L``, a
    mass over ``mbar L``, a mass per length over ``mbar``, a stiffness over ``EI``, an
    inertia over ``mbar L**3``, a force over ``mbar L**2 omega**2``; a ``ratio`` as it is;
    ``modes`` the link's number of modes), for `flexmech_auto.physical.map_rig`."""
    rows = [("crank.length", "length", "R1")]
    for link in links:
        n = link.angle
        a = value(link.length, f"link {n}'s length")
        rows.append((f"{n}.length", "length", str(a)))
        if hasattr(link, "stiffness"):
            rows += [(f"{n}.mass_per_length", "mass per length", str(value(link.mass, f"link {n}'s mass per length"))),
                     (f"{n}.EI", "bending stiffness", str(value(link.stiffness, f"link {n}'s stiffness"))),
                     (f"{n}.modes", "modes", str(link.modes))]
        else:
            m = value(link.mass, f"link {n}'s mass")
            J = m * a**2 / 12 if link.inertia is None else value(link.inertia, f"link {n}'s inertia")
            rows += [(f"{n}.mass", "mass", str(m)), (f"{n}.center", "ratio", str(value(link.center, f"link {n}'s "
                                                                                        "centre of mass"))),
                     (f"{n}.inertia", "moment of inertia", str(J))]
    if hasattr(end, "force"):
        rows += [("slider.mass", "mass", str(value(end.mass, "the slider's mass"))),
                 ("slider.force", "force", str(value(end.force, "the slider's force"))),
                 ("slider.offset", "length", str(value(end.offset, "the slider's offset")))]
    else:
        rows += [("pivot.x", "length", str(value(end.x, "the ground pivot's x"))),
                 ("pivot.y", "length", str(value(end.y, "the ground pivot's y")))]
    return tuple(rows)
