"""The lattice's solvers: one object per scheme, chosen once from the lattice's constants.

A solver advances a lattice state by one step, ``solver.step(state_in, state_out, control,
contacts, dt)``, as a physics engine's solvers do: ``state_out`` may be ``state_in`` (in
place), ``control`` holds the step's outer forces (:class:`Control`), ``contacts`` the couple
pairs that may touch (:class:`Contacts`, or None). A solver owns its scratch (the implicit
scheme's factorisation, the symplectic scheme's frequency estimate); the state holds only
the lattice. :func:`make_solver` is the one place a scheme's name is read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from burnsim.errors import BurnsimError
from burnsim.shell import contact
from burnsim.shell.burnout import LIVE_SPRING, material_share
from burnsim.shell.fold_contact import FoldPairs, fresh_memory
from burnsim.shell.frequency import frequency_bound
from burnsim.shell.geometry import sheet_normals
from burnsim.shell.implicit import BackwardEuler
from burnsim.shell.integrators import (
    Dynamics,
    auto_substeps,
    constrain,
    explicit_step,
    symplectic_step,
)
from burnsim.shell.lattice import LatticeModel
from burnsim.shell.midsurface import bending_energy, build_midsurface, wind_arrays, wind_rate
from burnsim.shell.midsurface_kernel import midsurface_substeps
from burnsim.shell.state import LatticeState


@dataclass
class Control:
    """The outer forces of one step.

    Attributes:
        external: (V, 3) float64 [N] gravity and buoyancy (eq. 11 without damping and wind).
        drag: (V, 3, 3) float64 [kg/s] the wind's velocity derivative ``-dF/dv`` at the
            step's start, or None where there is none.
        wind_force: (V, 3) float64 [N], the wind at the step's start, or None.
        wind: (3,) float64 [m/s], the step's wind (gusts and all), or None: a solver that
            takes the wind at its substeps' own shape uses it in place of ``wind_force``.
    """

    external: np.ndarray
    drag: np.ndarray | None = None
    wind_force: np.ndarray | None = None
    wind: np.ndarray | None = None

    @property
    def outer(self) -> np.ndarray:
        """(V, 3) [N] every outer force at the step's start, the wind's included."""
        return self.external if self.wind_force is None else self.external + self.wind_force


@dataclass
class Contacts:
    """Where the sheet may meet itself in one step (:mod:`burnsim.shell.contact`).

    Attributes:
        pairs: (K, 2) int64 couples that may touch within the step (a scheme in
            substeps takes those closer than the contact's reach at each round's start).
        distance: the distance they keep [m].
        restitution: the share of a touching pair's approach speed it parts with [1] (0:
            inelastic, 1: elastic).
    """

    pairs: np.ndarray
    distance: float
    restitution: float = 0.0


def dynamics(lattice: LatticeModel, ls: LatticeState, control: Control | None = None,
             contacts: Contacts | None = None) -> Dynamics:
    """The integrators' view of the lattice ``ls`` now, with the step's drag and contacts."""
    physics = lattice.physics
    inverse = np.where(lattice.pinned, 0.0, 1.0 / ls.mass)
    return Dynamics(mass=ls.mass, inverse_mass=inverse, damping=physics.damping_rate * ls.mass,
                    springs=lattice.springs, stencil=lattice.stencil,
                    rest_length=ls.rest_length,
                    stiffness=lattice.stiffness * ls.spring_weight,
                    ground=physics.ground,
                    friction=(physics.friction_static, physics.friction_kinetic),
                    stretch_limit=physics.stretch_limit,
                    stretch_passes=physics.stretch_passes,
                    live_springs=ls.spring_weight >= LIVE_SPRING,
                    drag_blocks=None if control is None else control.drag,
                    contact_pairs=None if contacts is None else contacts.pairs,
                    contact_distance=0.0 if contacts is None else contacts.distance,
                    contact_restitution=0.0 if contacts is None else contacts.restitution)


class Solver:
    """One time-integration scheme of a lattice (module docstring).

    Attributes:
        lattice: the lattice it steps.
        substeps: substeps the last step took [1] (1 for a scheme without them).
    """

    name: ClassVar[str]
    #: Whether the scheme steps in substeps (and takes a fixed count of them).
    substepped: ClassVar[bool] = False

    def __init__(self, lattice: LatticeModel):
        self.lattice = lattice
        self.substeps = 1

    def step(self, state_in: LatticeState, state_out: LatticeState, control: Control,
             contacts: Contacts | None, dt: float) -> None:
        """Advance ``state_in``'s positions and velocities by ``dt`` [s] into ``state_out``."""
        if state_out is not state_in:
            state_out.positions[...] = state_in.positions
            state_out.velocities[...] = state_in.velocities
        self._advance(state_out.positions, state_out.velocities,
                      dynamics(self.lattice, state_in, control, contacts), control.outer,
                      dt)

    def check(self, dt: float) -> None:
        """Refuse (a :class:`SubstepError`) a step ``dt`` [s] this solver cannot hold; the
        config's checks hold for the other schemes."""

    def _advance(self, x: np.ndarray, v: np.ndarray, dyn: Dynamics, external: np.ndarray,
                 dt: float) -> None:
        raise NotImplementedError


class ExplicitSolver(Solver):
    """The paper's eqs. (13)-(15), stable only below its step bound (kept for comparison)."""

    name = "explicit"

    def _advance(self, x, v, dyn, external, dt):
        explicit_step(x, v, external, dyn, dt)


class SubsteppedSolver(Solver):
    """A scheme that steps in substeps: ``fixed`` of them (``substeps``, else the lattice's
    ``integrator.substeps``), or (None) as many as its frequency bound needs at
    ``fraction`` (``step_fraction``) of the stable substep, at most ``most``
    (``max_substeps``)."""

    substepped = True

    def __init__(self, lattice: LatticeModel, substeps: int | None = None):
        super().__init__(lattice)
        physics = lattice.physics
        self.fixed = substeps if substeps is not None else physics.substeps
        self.most = physics.max_substeps
        self.fraction = physics.step_fraction


class SymplecticSolver(SubsteppedSolver):
    """Semi-implicit Euler in substeps (:func:`burnsim.shell.integrators.symplectic_step`),
    as many as the lattice's highest frequency needs, from a power iteration carried on from
    step to step in :attr:`frequency_mode` (V, 3) [1]."""

    name = "symplectic"

    def __init__(self, lattice: LatticeModel, substeps: int | None = None):
        super().__init__(lattice, substeps)
        self.frequency_mode = np.zeros((len(lattice.rest), 3))

    def substeps_for(self, x: np.ndarray, dyn: Dynamics, dt: float) -> int:
        """Substeps a step of ``dt`` [s] from positions ``x`` (V, 3) [m] takes."""
        return self.fixed or auto_substeps(dyn, dt, self.most, x, self.fraction,
                                           self.frequency_mode)

    def _advance(self, x, v, dyn, external, dt):
        self.substeps = self.substeps_for(x, dyn, dt)
        symplectic_step(x, v, external, dyn, dt, self.substeps)


class ImplicitSolver(Solver):
    """Linearised backward Euler by CG with a cached LU preconditioner
    (:class:`burnsim.shell.implicit.BackwardEuler`), which this solver owns."""

    name = "implicit"

    def __init__(self, lattice: LatticeModel):
        super().__init__(lattice)
        physics = lattice.physics
        self.backward_euler = BackwardEuler(physics.tolerance, physics.max_iterations,
                                            physics.refactor_after)

    def _advance(self, x, v, dyn, external, dt):
        self.backward_euler.advance(x, v, external, dyn, dt)
        constrain(x, v, dyn, dt)


class MidSurfaceSolver(SubsteppedSolver):
    """The mid-surface's discrete shell (:mod:`burnsim.shell.midsurface`): the couples'
    midpoints carry the dynamics, the faces follow at ``-+ t n / 2``. Substeps fixed, or as
    many as the forces' frequency bound and the wind's drag need at ``step_fraction`` of
    the stable substep; a lattice whose sheet, burnt down to its residual mass, would need
    more than ``max_substeps`` is refused when the solver is checked
    (:meth:`check`)."""

    name = "midsurface"

    def __init__(self, lattice: LatticeModel, substeps: int | None = None):
        super().__init__(lattice, substeps)
        physics = lattice.physics
        self.mid = build_midsurface(lattice, physics.bending_stiffness,
                                    physics.stretch_stiffness, physics.shear_share)
        self.held = lattice.pinned.reshape(2, lattice.couples).any(axis=0)
        self.folds = FoldPairs.of_lattice(lattice)

    def needed_substeps(self, omega: float, dt: float) -> int:
        """Substeps that keep ``h omega < 2 fraction`` for a step of ``dt`` [s]."""
        return max(1, math.ceil(dt * omega / (2.0 * self.fraction)))

    def check(self, dt: float) -> None:
        """Refuse a step the substeps cannot hold at rest once the sheet has burnt to its
        residual mass (the bound only rises as mass is lost)."""
        lattice, mid = self.lattice, self.mid
        couples = lattice.couples
        lightest = lattice.vertex_mass.reshape(2, couples).sum(axis=0) * (
            lattice.physics.residual_mass)
        rest_mid = lattice.rest.reshape(2, couples, 3).mean(axis=0)
        rest = 0.5 * (lattice.rest_length[mid.bottom_spring]
                      + lattice.rest_length[mid.top_spring])
        needed = self.needed_substeps(frequency_bound(
            mid, self._with_anchors(rest_mid), rest, mid.stiffness,
            np.zeros(len(rest), bool), mid.triple_stiffness,
            np.full(len(mid.cells), mid.twist_stiffness),
            self._with_anchors(np.where(self.held, 0.0, 1.0 / lightest))), dt)
        if self.fixed is None and needed > self.most:
            raise SubstepError(
                f"integrator: this sheet needs {needed} midsurface substeps per step once "
                f"burnt to its residual mass, more than integrator.max_substeps = "
                f"{self.most}; raise integrator.max_substeps, or use a smaller dt or a "
                "coarser lattice")
        if self.fixed is not None and self.fixed < needed:
            raise SubstepError(
                f"integrator.substeps = {self.fixed} is too few for this sheet: the "
                f"midsurface scheme needs at least {needed} at dt = {dt:.4g} s once it has "
                "burnt to its residual mass; leave it unset for automatic substeps")

    def step(self, state_in: LatticeState, state_out: LatticeState, control: Control,
             contacts: Contacts | None, dt: float) -> None:
        lattice, mid, physics = self.lattice, self.mid, self.lattice.physics
        couples, thickness = lattice.couples, physics.thickness
        moving, v, mass = self._midpoints(state_in)
        normal_before = self._normals(moving, state_in)
        x, v = self._with_anchors(moving), self._with_anchors(v, 0.0)
        inverse = self._with_anchors(np.where(self.held, 0.0, 1.0 / mass))
        stiffness, rest, slack, triple_stiffness, twist = self._weighted(state_in)
        external = control.external.reshape(2, couples, 3).sum(axis=0)
        wind = wind_arrays(lattice, inverse, control.wind, physics.wind_pressure)
        omega = frequency_bound(mid, x, rest, stiffness, slack, triple_stiffness, twist,
                                inverse)
        if control.wind is not None:
            omega = max(omega, wind_rate(lattice, control.wind, v[:couples], inverse))
        self.substeps = self.fixed or min(self.most, self.needed_substeps(omega, dt))
        h = dt / self.substeps
        targets = self._targets(state_in, normal_before)
        outer = self._with_anchors(external, 0.0)
        damping = np.full(len(x), 1.0 / (1.0 + 0.5 * h * physics.damping_rate))
        ground = -np.inf if physics.ground is None else physics.ground + 0.5 * thickness
        rounds, reach = contact.rounds(v[:couples], contacts, self.substeps, dt)
        faces, edges = self._folds_within(state_in, moving, v[:couples], dt)
        memory = fresh_memory(len(faces) + len(edges))
        layout = mid.layout(stiffness, rest, slack, triple_stiffness, twist, targets)
        done = 0
        for round_ in range(rounds):
            substeps = (self.substeps * (round_ + 1)) // rounds - done
            midsurface_substeps(
                x, v, outer, inverse, damping, wind, layout,
                np.zeros((0, 2), np.int64) if contacts is None
                else contact.pairs_within(x, contacts.pairs, reach),
                0.0 if contacts is None else contacts.distance,
                0.0 if contacts is None else contacts.restitution, 1.0 / dt, faces, edges,
                0.0 if self.folds is None else self.folds.gap, memory, ground,
                physics.friction_static, physics.friction_kinetic, h, substeps, done * h)
            done += substeps
        x, v = x[:couples], v[:couples]
        normal = self._normals(x, state_in)
        turn = 0.5 * thickness * (normal - normal_before) / dt
        out_x = state_out.positions.reshape(2, couples, 3)
        out_v = state_out.velocities.reshape(2, couples, 3)
        free = ~self.held
        out_x[0, free] = (x - 0.5 * thickness * normal)[free]
        out_x[1, free] = (x + 0.5 * thickness * normal)[free]
        out_v[0, free] = (v - turn)[free]
        out_v[1, free] = (v + turn)[free]
        if state_out is not state_in:
            out_x[:, self.held] = state_in.positions.reshape(2, couples, 3)[:, self.held]
            out_v[:, self.held] = state_in.velocities.reshape(2, couples, 3)[:, self.held]

    def energy(self, ls: LatticeState) -> float:
        """The mechanical energy [J] of ``ls`` as this scheme's dynamics keep it: the
        couples' kinetic energy, bending and twist (targets from the rest curvature along
        the normals now), the stretch springs' energy, and gravity's potential (zero at
        z = 0)."""
        mid = self.mid
        x, v, mass = self._midpoints(ls)
        stiffness, rest, slack, triple_stiffness, twist = self._weighted(ls)
        bending = bending_energy(self._with_anchors(x), mid, triple_stiffness, twist,
                                 self._targets(ls, self._normals(x, ls)))
        length = np.linalg.norm(x[mid.springs[:, 1]] - x[mid.springs[:, 0]], axis=1)
        stretch = 0.5 * np.sum(np.where(slack & (length < rest), 0.0,
                                        stiffness * (length - rest) ** 2))
        kinetic = 0.5 * np.sum(mass * np.sum(v**2, axis=1))
        return float(kinetic + bending + stretch
                     - np.sum(mass * (x @ self.lattice.physics.gravity)))

    def _folds_within(self, ls: LatticeState, x: np.ndarray, v: np.ndarray,
                      dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The mesh's faces and edges that may fold onto each other within the step
        (:class:`burnsim.shell.fold_contact.FoldPairs`), none without self-contact."""
        if self.folds is None:
            return np.zeros((0, 4), np.int64), np.zeros((0, 4), np.int64)
        lattice = self.lattice
        share = material_share(ls.couple_burnt_cells, lattice.couple_cells)[:lattice.couples]
        return self.folds.within_step(x, v, share >= LIVE_SPRING, dt)

    def _midpoints(self, ls: LatticeState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The couples' positions (C, 3) [m], velocities (C, 3) [m/s] (their centres of
        mass) and masses (C,) [kg]."""
        couples = self.lattice.couples
        mass2 = ls.mass.reshape(2, couples)
        mass = mass2.sum(axis=0)
        x = np.einsum("lc,lcd->cd", mass2, ls.positions.reshape(2, couples, 3))
        v = np.einsum("lc,lcd->cd", mass2, ls.velocities.reshape(2, couples, 3))
        return x / mass[:, None], v / mass[:, None], mass

    def _with_anchors(self, values: np.ndarray, fill: float | None = None) -> np.ndarray:
        """Per-couple ``values`` (C, ...) followed by the anchors' rows: their positions,
        or ``fill`` (a velocity, a force: zero), or zero where ``values`` is per-couple
        scalars (an inverse mass: the anchors are fixed)."""
        anchors = self.mid.anchors
        if values.ndim == 1:
            return np.concatenate([values, np.zeros(len(anchors))])
        extra = anchors if fill is None else np.full_like(anchors, fill)
        return np.ascontiguousarray(np.concatenate([values, extra]))

    def _weighted(self, ls: LatticeState):
        """The springs' stiffness [N/m], rest lengths [m] and which are slack (burnt
        through, less than LIVE_SPRING of them left: char, which holds together but
        crumbles under compression; a compressed spring collapsing toward zero length would
        otherwise stiffen without bound, ``k (l0 / l - 1)`` across it), the triples' and
        twist cells' stiffness [N/m], weighted by the material left."""
        mid, weight = self.mid, ls.spring_weight
        stiffness = mid.stiffness * 0.5 * (weight[mid.bottom_spring] + weight[mid.top_spring])
        rest = 0.5 * (ls.rest_length[mid.bottom_spring] + ls.rest_length[mid.top_spring])
        slack = weight[mid.bottom_spring] < LIVE_SPRING
        return (stiffness, rest, slack, mid.triple_stiffness * weight[mid.triple_spring],
                mid.twist_stiffness * weight[mid.cell_springs].min(axis=1))

    def _targets(self, ls: LatticeState, normal: np.ndarray) -> np.ndarray:
        """The triples' target second differences (T, 3) [m]: ``a^2 kappa n`` at their
        middle couples, from the rest curvature and the normals ``normal`` (C, 3)."""
        mid = self.mid
        centre = mid.triples[:, 1]
        curvature = ls.curvature[centre, mid.triple_axis]
        return np.ascontiguousarray((mid.spacing2 * curvature)[:, None] * normal[centre])

    def _normals(self, x: np.ndarray, ls: LatticeState) -> np.ndarray:
        """Unit normals (C, 3) of the mid-surface through ``x`` (C, 3) [m]: over the couples
        with material (:func:`burnsim.shell.geometry.sheet_normals`, as the metrics take
        them: a couple on the rim of a burnt hole has a one-sided normal), and where a
        couple has none (ash, or a couple with no live neighbour), over every couple."""
        lattice = self.lattice
        shape = (lattice.ny + 1, lattice.nx + 1)
        share = material_share(ls.couple_burnt_cells, lattice.couple_cells)[:lattice.couples]
        grid = x.reshape(*shape, 3)
        live, defined = sheet_normals(grid, share.reshape(shape) >= LIVE_SPRING)
        if defined.all():
            return live.reshape(-1, 3)
        every, _ = sheet_normals(grid, np.ones(shape, bool))
        return np.where(defined[..., None], live, every).reshape(-1, 3)


class SubstepError(BurnsimError):
    """A scheme's substeps cannot hold a config's lattice at its step."""


#: Every scheme by its config name (``integrator.scheme``).
SOLVERS: dict[str, type[Solver]] = {
    cls.name: cls for cls in (SymplecticSolver, ImplicitSolver, ExplicitSolver,
                              MidSurfaceSolver)}


def make_solver(lattice: LatticeModel, scheme: str | None = None,
                substeps: int | None = None) -> Solver:
    """The solver of ``scheme`` (default: the lattice's ``physics.scheme``) for ``lattice``;
    ``substeps`` fixes a substepped scheme's substeps (default: the lattice's)."""
    chosen = SOLVERS[scheme or lattice.physics.scheme]
    return chosen(lattice, substeps) if chosen.substepped else chosen(lattice)
