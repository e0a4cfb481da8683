"""What a run changes in the lattice, step by step (its rest: :mod:`~burnsim.shell.lattice`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnsim.shell.lattice import LatticeModel


@dataclass
class LatticeState:
    """The evolving lattice (V vertices, S springs, C couples).

    Attributes:
        positions: (V, 3) float64 [m].
        velocities: (V, 3) float64 [m/s].
        rest_length: (S,) float64 [m] of the rest shape, curled by the fire (eqs. 4-8).
        mass: (V,) float64 [kg], falling as the material burns away.
        spring_weight: (S,) float64 in [0, 1], stiffness share left.
        couple_ignited_cells: (C,) float64 cells (weighted) of each couple that caught fire.
        couple_burnt_cells: (C,) float64 cells (weighted) of each couple burnt out.
        heat: (V,) float64 heat received in the last step, eq. (2).
        pyrolysis: (V,) float64 pyrolysis received in the last step, eq. (3).
        rotation: (C,) float64 [rad] the turn D of the last step, eq. (6).
        curvature: (C, 2) float64 [1/m] rest curvature of each couple, bending in the
            x-z and y-z planes, accumulated from D.

    A solver's scratch (a factorisation, a frequency estimate) is the solver's
    (:mod:`burnsim.shell.solvers`), not the state's.
    """

    positions: np.ndarray
    velocities: np.ndarray
    rest_length: np.ndarray
    mass: np.ndarray
    spring_weight: np.ndarray
    couple_ignited_cells: np.ndarray
    couple_burnt_cells: np.ndarray
    heat: np.ndarray
    pyrolysis: np.ndarray
    rotation: np.ndarray
    curvature: np.ndarray

    @classmethod
    def at_rest(cls, lattice: LatticeModel) -> LatticeState:
        count, couples = len(lattice.rest), lattice.couples
        return cls(lattice.rest.copy(), np.zeros((count, 3)), lattice.rest_length.copy(),
                   lattice.vertex_mass.copy(), np.ones(len(lattice.springs)),
                   np.zeros(couples), np.zeros(couples), np.zeros(count), np.zeros(count),
                   np.zeros(couples), np.zeros((couples, 2)))
