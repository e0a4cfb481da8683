"""A sheet's material in physical units, and the lattice it gives (DESIGN.md §2).

A :class:`burnsim.config.schema.ShellMaterial` states what a lab measures of a
sheet: its areal density ``q`` [kg/m^2], its stretch stiffness ``S`` [N/m] (the
in-plane force per unit width per unit strain), its bending stiffness ``B`` [N m]
(the moment per unit width per unit curvature) and its damping rate [1/s]. The
two-layer lattice (:mod:`burnsim.shell.lattice`) is then built so that it has
exactly these. Per face, a uniform in-plane strain ``eps`` stores
``(Ks + Ksh + 4 Kf) eps^2 / 2`` per unit area (structural, shear and flexion springs
summed over a lattice cell), so with ``K = Ks + Ksh + 4 Kf``

    S = 2 K                      (two faces)
    B = t^2 K / 2                (faces at z = +-t / 2, strained by -+ kappa t / 2)

and, for the springs in Table 1's proportions ``rs : rsh : rf``,

    Kstructure = K rs / (rs + rsh + 4 rf)    (and Kshear, Kflex alike)
    thickness  = t = sqrt(2 B / K) = 2 sqrt(B / S)
    mass       = q side^2,  Cdamping = damping_rate * mass.

Neither depends on the lattice's spacing: a finer or coarser lattice is the same
material.
"""

from __future__ import annotations

import math
from typing import Any

#: The lattice fields a material gives, in the order they are derived.
DERIVED = ("mass", "Cdamping", "Kstructure", "Kshear", "Kflex", "thickness")


def lattice_values(material: dict[str, Any], side: float) -> dict[str, float]:
    """The lattice fields (:data:`DERIVED`) of a sheet of ``side`` [m] of ``material``
    (:class:`ShellMaterial`'s fields, validated, defaults filled in)."""
    rs, rsh, rf = material["spring_ratio"]
    springs = 0.5 * material["stretch_stiffness"]
    norm = rs + rsh + 4.0 * rf
    mass = material["areal_density"] * side * side
    return {
        "mass": mass,
        "Cdamping": material["damping_rate"] * mass,
        "Kstructure": springs * rs / norm,
        "Kshear": springs * rsh / norm,
        "Kflex": springs * rf / norm,
        "thickness": 2.0 * math.sqrt(material["bending_stiffness"]
                                     / material["stretch_stiffness"]),
    }


def conflicts(given: dict[str, Any], derived: dict[str, float]) -> list[str]:
    """The fields of ``given`` that a material derives but that differ from ``derived``."""
    def differs(value: Any, target: float) -> bool:
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        return not (number and math.isclose(float(value), target, rel_tol=1e-9))

    return [f"lattice.{name} = {given[name]!r}" for name in DERIVED
            if name in given and differs(given[name], derived[name])]
