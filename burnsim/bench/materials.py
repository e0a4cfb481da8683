"""The materials suite: how each scene's sheet bends, against the real sheet it is named for.

The measure is the one textile and paper labs use, Peirce's cantilever (ASTM D1388): a
strip of overhang ``l`` held flat along one edge droops under its weight until the chord
from the clamp to its tip stands at an angle ``theta`` below the horizontal, and its
bending length is ``c = l (cos(theta / 2) / (8 tan theta))^(1/3)`` (Peirce 1930). For a
plate of bending stiffness ``B`` per unit width and weight ``q`` per area, ``c = (B /
q)^(1/3)``. Each scene's sheet is clamped along one edge, no fire, flat under gravity,
until it is still; its ``c`` is set beside the lattice's own ``(B / q)^(1/3)`` and beside the
real material's (DESIGN.md's sources: paper and card estimated from ARCSim's paper preset,
fabric from Wang, O'Brien and Ramamoorthi 2011's measurements, silk an estimate). Corner-held,
the same sheet sags at its centre by ``corner_sag``.
"""

from __future__ import annotations

import math

import numpy as np

#: The real sheet each scene is named for, and its bending length range [m] with its source.
REAL_BENDING_LENGTH = {
    "paper": (0.05, 0.07, "copy paper, 50-80 g/m^2 (estimated from ARCSim's paper preset)"),
    "melek-vs-ours": (0.05, 0.07, "copy paper (as paper)"),
    "hard-paper": (0.15, math.inf, "card, ~300 g/m^2 (estimated)"),
    "cloth": (0.016, 0.028, "cotton/polyester knit (Wang, O'Brien, Ramamoorthi 2011)"),
    "curtain": (0.016, 0.034, "cotton knit to denim (Wang, O'Brien, Ramamoorthi 2011)"),
    "silk": (0.010, 0.015, "silk (an estimate: no measured value found)"),
}


def peirce_bending_length(overhang: float, angle: float) -> float:
    """Peirce's bending length [m] of a strip of ``overhang`` [m] whose tip chord stands
    ``angle`` [rad] below the horizontal; infinite for a strip that does not droop."""
    if angle <= 0.0:
        return math.inf
    return overhang * (math.cos(angle / 2) / (8.0 * math.tan(angle))) ** (1.0 / 3.0)


def held_sheet(name: str, pins: list[str], seconds: float):
    """The scene's sheet without fire, flat under gravity along -z, held by ``pins``,
    after ``seconds`` [s]: (its config, the mid-surface (ny + 1, nx + 1, 3) [m])."""
    from burnsim.config.files import load_experiment, validate
    from burnsim.run.simulate import simulate

    raw = load_experiment(name).model_dump(mode="json", exclude_none=True)
    raw["ignition"] = {"points": [{"x": 0.5 * raw["sheet"]["side"],
                                   "y": 0.5 * raw["sheet"]["side"], "time": 1e6}]}
    raw["environment"] = {"gravity": [0.0, 0.0, -9.81], "pinned_edges": pins}
    raw.pop("duration", None)
    raw["steps"] = max(1, round(seconds / raw["dt"]))
    config = validate(raw, f"{name}, held by {', '.join(pins)}")
    result = simulate(config)
    layers = result.state.lattice.positions.reshape(result.model.lattice.grid_shape())
    return config, layers.mean(axis=0)


def material_rows(names: list[str], seconds: float = 6.0) -> list[dict]:
    """Per scene: its areal density [kg/m^2], the lattice's bending stiffness [N m] and
    ``(B / q)^(1/3)`` [m], the clamped strip's tip droop [m] and Peirce bending length
    [m], the corner-held sheet's centre sag [m], and the real material's range."""
    from burnsim.shell.lattice import bending_stiffness

    rows = []
    for name in names:
        config, mid = held_sheet(name, ["left"], seconds)
        lattice, side = config.lattice, config.sheet.side
        density = lattice.mass / side**2
        stiffness = bending_stiffness(lattice.Kstructure, lattice.Kshear, lattice.Kflex,
                                      lattice.thickness)
        clamp, tip = mid[:, 0], mid[:, -1]
        droop = float(np.mean(clamp[:, 2] - tip[:, 2]))
        reach = float(np.mean(tip[:, 0] - clamp[:, 0]))
        _, corners = held_sheet(name, ["corners"], seconds)
        centre = corners[corners.shape[0] // 2, corners.shape[1] // 2, 2]
        low, high, source = REAL_BENDING_LENGTH.get(name, (math.nan, math.nan, "unknown"))
        rows.append({
            "experiment": name, "areal_density": density, "bending_stiffness": stiffness,
            "lattice_bending_length": (stiffness / (density * 9.81)) ** (1.0 / 3.0),
            "tip_droop": droop,
            "bending_length": peirce_bending_length(side, math.atan2(droop, reach)),
            "corner_sag": float(corners[0, 0, 2] - centre),
            "real_low": low, "real_high": high, "real_source": source})
    return rows
