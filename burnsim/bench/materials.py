"""The materials suite: how each scene's sheet bends, hangs and swings, against the real sheet
it is named for.

- Peirce's cantilever (ASTM D1388), the measure textile and paper labs use: a strip of
  overhang ``l`` held flat along one edge droops under its weight until the chord from the
  clamp to its tip stands at ``theta`` below the horizontal, and its bending length is
  ``c = l (cos(theta / 2) / (8 tan theta))^(1/3)`` (Peirce 1930). The standard sets ``l`` so
  that ``theta`` is near 41.5 degrees, about ``2 c``: the strip is the scene's sheet (its
  material and lattice) cut to a side of twice the real material's bending length.
- The 30 cm sheet clamped the same way: how far its tip hangs below the clamp.
- Held by its four corners: the centre's sag. Hung by one edge: its largest stretch.
- A swing: held along one edge, released flat, for 1 s; each scheme at the scene's ``dt``
  against an accurate reference (symplectic Euler at 8 times its stable substeps, or the
  fixed substeps a config allows where that is more).

Statics do not depend on the damping, so the held sheets settle with a damping rate of
:data:`SETTLE_RATE`; the swing keeps the material's.
"""

from __future__ import annotations

import math
import time

import numpy as np

#: The real sheet each scene is named for, and its bending length range [m] with its source.
REAL_BENDING_LENGTH = {
    "paper": (0.05, 0.07, "paper, 1e-4 to 4e-4 N m at 50 g/m^2 (ARCSim's paper preset)"),
    "melek-vs-ours": (0.05, 0.07, "paper (as paper)"),
    "hard-paper": (0.15, math.inf, "board, about 1 mm (an estimate)"),
    "cloth": (0.016, 0.028, "cotton fabrics (Wang, O'Brien, Ramamoorthi 2011)"),
    "curtain": (0.016, 0.034, "cotton to denim (Wang, O'Brien, Ramamoorthi 2011)"),
    "silk": (0.010, 0.015, "silk, KES bending rigidity (an estimate)"),
}

#: Damping rate [1/s] the held sheets settle with (their statics do not depend on it).
SETTLE_RATE = 20.0


def peirce_bending_length(overhang: float, angle: float) -> float:
    """Peirce's bending length [m] of a strip of ``overhang`` [m] whose tip chord stands
    ``angle`` [rad] below the horizontal; infinite for a strip that does not droop, and
    zero for one that hangs straight down or behind its clamp."""
    if angle <= 0.0:
        return math.inf
    if angle >= 0.5 * math.pi:
        return 0.0
    return overhang * (math.cos(angle / 2) / (8.0 * math.tan(angle))) ** (1.0 / 3.0)


#: The uniform strain [1] a lattice's stretch stiffness is measured at (its energy is quadratic).
STRETCH_STRAIN = 1e-6


def lattice_stretch_stiffness(config) -> float:
    """The stretch stiffness [N/m] the lattice of ``config`` (an Experiment) has, measured:
    its rest shape stretched by a uniform strain ``eps`` along x stores the spring energy
    ``W``, and ``S = 2 W / (A eps^2)`` over the sheet's area ``A`` (every spring: the faces'
    and the between springs)."""
    from burnsim.run.model import build_model

    lattice = build_model(config, np.random.default_rng(0)).lattice
    stretched = lattice.rest * np.array([1.0 + STRETCH_STRAIN, 1.0, 1.0])
    ends = stretched[lattice.springs]
    length = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)
    energy = 0.5 * np.sum(lattice.stiffness * (length - lattice.rest_length) ** 2)
    return 2.0 * energy / (config.sheet.side**2 * STRETCH_STRAIN**2)


def sheet_config(name: str, pins: list[str], seconds: float, side: float | None = None,
                 damping_rate: float | None = None, gravity=(0.0, 0.0, -9.81),
                 scheme: str | None = None, substeps: int | None = None,
                 lattice_cells: int | None = None, restitution: float | None = None):
    """The scene's sheet without fire, flat, under ``gravity`` [m/s^2], held by ``pins``,
    for ``seconds`` [s]; cut to ``side`` [m] and damped at ``damping_rate`` [1/s] if given
    (its material stays; the lattice follows it), stepped by ``scheme`` if given, on a
    lattice of ``lattice_cells`` per side if given, its self-contact (if it has one)
    parting at ``restitution`` [1] of the approach speed if given."""
    from burnsim.config.files import load_experiment, validate
    from burnsim.config.schema import SCHEMES
    from burnsim.config.shell_material import DERIVED

    raw = load_experiment(name).model_dump(mode="json", exclude_none=True)
    lattice = raw["lattice"]
    if "material" in lattice:
        for field in DERIVED:
            lattice.pop(field, None)
        if damping_rate is not None:
            lattice["material"]["damping_rate"] = damping_rate
    elif damping_rate is not None:
        lattice["Cdamping"] = damping_rate * lattice["mass"]
    if side is not None:
        raw["sheet"]["side"] = side
    if lattice_cells is not None:
        lattice["nx"] = lattice["ny"] = lattice_cells
        raw["sheet"]["cells"] = max(raw["sheet"]["cells"], lattice_cells)
    side = raw["sheet"]["side"]
    raw["ignition"] = {"points": [{"x": 0.5 * side, "y": 0.5 * side, "time": 1e6}]}
    raw["environment"] = {"gravity": list(gravity), "pinned_edges": pins}
    raw.pop("particles", None)
    lattice["heat_source"] = "flame_points"
    raw.pop("duration", None)
    raw["steps"] = max(1, round(seconds / raw["dt"]))
    raw["integrator"]["max_substeps"] = 100_000
    if scheme is not None:
        raw["integrator"]["scheme"] = scheme
        if not SCHEMES[scheme].self_contact:
            # self-contact acts in symplectic substeps only; a held, swinging or hanging
            # sheet never meets itself
            lattice.pop("self_contact", None)
    if substeps is not None:
        raw["integrator"]["substeps"] = substeps
    if restitution is not None and "self_contact" in lattice:
        lattice["contact_restitution"] = restitution
    return validate(raw, f"{name}, held by {', '.join(pins)}")


def held_sheet(name: str, pins: list[str], seconds: float, **options):
    """:func:`sheet_config`'s sheet after its run: (config, mid-surface (ny + 1, nx + 1, 3)
    [m], the run's largest count of inverted couples, the largest spring strain at its end)."""
    from burnsim.run.simulate import simulate
    from burnsim.shell.forces import spring_strain

    config = sheet_config(name, pins, seconds, **options)
    result = simulate(config)
    lattice, positions = result.model.lattice, result.state.lattice.positions
    strain = spring_strain(positions, lattice.springs, result.state.lattice.rest_length)
    layers = positions.reshape(lattice.grid_shape())
    return (config, layers.mean(axis=0), float(result.metrics["inverted_couples"].max()),
            float(strain.max()))


def clamped_droop(mid: np.ndarray) -> tuple[float, float]:
    """Tip droop below the clamp [m] and reach beyond it [m] of a sheet clamped at i = 0."""
    clamp, tip = mid[:, 0], mid[:, -1]
    return float(np.mean(clamp[:, 2] - tip[:, 2])), float(np.mean(tip[:, 0] - clamp[:, 0]))


def material_rows(names: list[str], seconds: float = 6.0) -> list[dict]:
    """Per scene: its areal density [kg/m^2], bending stiffness [N m] and ``(B / q g)^(1/3)``
    [m]; the Peirce strip's bending length [m]; the 30 cm clamped sheet's tip droop [m] and
    share of its length; the corner-held sheet's centre sag [m]; the sheet hung by its top
    edge's largest spring strain [1]; the largest count of inverted couples in these; and
    the real material's range."""
    from burnsim.config.files import load_experiment
    from burnsim.shell.lattice import bending_stiffness

    rows = []
    for name in names:
        base = load_experiment(name)
        lattice, side = base.lattice, base.sheet.side
        density = lattice.mass / side**2
        stiffness = bending_stiffness(lattice.Kstructure, lattice.Kshear, lattice.Kflex,
                                      lattice.thickness)
        own = (stiffness / (density * 9.81)) ** (1.0 / 3.0)
        low, high, source = REAL_BENDING_LENGTH.get(name, (math.nan, math.nan, "unknown"))
        nominal = 0.5 * (low + high) if math.isfinite(high) else max(low, own)
        strip = 2.0 * nominal
        _, mid, inverted_strip, _ = held_sheet(name, ["left"], seconds, side=strip,
                                               damping_rate=SETTLE_RATE)
        droop, reach = clamped_droop(mid)
        bending_length = peirce_bending_length(strip, math.atan2(droop, reach))
        _, mid, inverted_long, _ = held_sheet(name, ["left"], seconds,
                                              damping_rate=SETTLE_RATE)
        tip_droop, _ = clamped_droop(mid)
        _, corners, inverted_corners, _ = held_sheet(name, ["corners"], seconds,
                                                     damping_rate=SETTLE_RATE)
        centre = corners[corners.shape[0] // 2, corners.shape[1] // 2, 2]
        _, _, inverted_hung, stretch = held_sheet(name, ["top"], seconds,
                                                  damping_rate=SETTLE_RATE,
                                                  gravity=(0.0, -9.81, 0.0))
        rows.append({
            "experiment": name, "areal_density": density, "bending_stiffness": stiffness,
            "thickness": lattice.thickness, "lattice_bending_length": own,
            "strip": strip, "bending_length": bending_length,
            "tip_droop": tip_droop, "tip_droop_share": tip_droop / side,
            "corner_sag": float(corners[0, 0, 2] - centre), "hung_stretch": stretch,
            "inverted": max(inverted_strip, inverted_long, inverted_corners, inverted_hung),
            "real_low": low, "real_high": high, "real_source": source})
    return rows


def mechanical_energy(x: np.ndarray, v: np.ndarray, dyn, gravity: np.ndarray) -> float:
    """Kinetic + spring + gravity energy [J] of a lattice (gravity's zero at z = 0)."""
    length = np.linalg.norm(x[dyn.springs[:, 1]] - x[dyn.springs[:, 0]], axis=1)
    springs = 0.5 * np.sum(dyn.stiffness * (length - dyn.rest_length) ** 2)
    kinetic = 0.5 * np.sum(dyn.mass * np.sum(v**2, axis=1))
    return float(springs + kinetic - np.sum(dyn.mass * (x @ gravity)))


def _swing(name: str, scheme: str, seconds: float, substeps: int | None = None):
    """The swing of :func:`swing_rows`: end positions (V, 3) [m], energy lost [J] (the
    energy the scheme keeps: its own where it has one, else the two-face lattice's), ms per
    step."""
    from burnsim.run.cases import lattice_scene, run_lattice
    from burnsim.shell.solvers import make_solver

    config = sheet_config(name, ["left"], seconds, scheme=scheme, substeps=substeps)
    model, state, start = lattice_scene(config)
    solver = make_solver(model.lattice)
    gravity = model.lattice.physics.gravity

    def energy(x, v, dyn, ls):
        if hasattr(solver, "energy"):
            return solver.energy(ls)
        return mechanical_energy(x, v, dyn, gravity)

    before = energy(model.lattice.rest, np.zeros_like(model.lattice.rest), start,
                    state.lattice)
    started = time.perf_counter()
    x, v, dyn, _ = run_lattice(config, seconds, solver=solver, state=state)
    ms = 1e3 * (time.perf_counter() - started) / config.total_steps
    return x, before - energy(x, v, dyn, state.lattice), ms


def first_substeps(name: str) -> int:
    """The substeps the first step of ``name``'s swing takes with its scene's scheme."""
    from burnsim.run.cases import lattice_scene, run_lattice
    from burnsim.shell.solvers import make_solver

    config = sheet_config(name, ["left"], 1.0)
    model, state, _ = lattice_scene(config)
    solver = make_solver(model.lattice)
    run_lattice(config, config.dt, solver=solver, state=state)
    return solver.substeps


def swing_rows(names: list[str],
               schemes: tuple[str, ...] = ("symplectic", "implicit", "midsurface"),
               times: tuple[float, ...] = (0.5, 1.0), refine: int = 8) -> list[dict]:
    """Per scene and scheme: the sheet held along one edge and released flat, at the scene's
    dt; its largest vertex distance from the reference (the scene's own scheme at ``refine``
    times its substeps) at each of ``times`` [s], over the side [1]; the energy lost by
    the last time, and the reference's [J]; ms per step."""
    from burnsim.config.experiment import stable_step_bound

    rows = []
    for name in names:
        config = sheet_config(name, ["left"], times[0])
        by = config.integrator.scheme
        fine = refine * first_substeps(name)
        if config.integrator.traits.spring_substeps:
            # never fewer than a config with fixed substeps is allowed (its bound holds for
            # a whole burning run, down to the char's mass)
            fine = max(fine, math.ceil(config.dt / stable_step_bound(config)))
        reference = {t: _swing(name, by, t, fine) for t in times}
        side = config.sheet.side
        for scheme in schemes:
            row = {"experiment": name, "scheme": scheme, "dt": config.dt, "reference": by,
                   "reference_substeps": fine}
            for t in times:
                x, lost, ms = _swing(name, scheme, t)
                row[f"error_{t:g}"] = float(np.abs(x - reference[t][0]).max() / side)
            row.update(energy_lost=lost, reference_energy_lost=reference[times[-1]][1],
                       ms_per_step=ms)
            rows.append(row)
    return rows
