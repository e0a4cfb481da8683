"""Free-form deformation of the sheet by the control lattice (paper §4.1, Fig. 3).

The sheet lies in its mid-plane, half-way between the lattice's bottom and top
layers, so a sheet point at rest coordinates ``(x, y)`` is

    p(x, y) = sum_ij Bx_i(x) By_j(y) (Q_top_ij + Q_bottom_ij) / 2,

a pair of small weight matrices per evaluation (``By @ Q_mid @ Bx.T`` per
coordinate), never a per-vertex loop. The local basis's matrices are sparse (two non-zeros a
row, :func:`weights`), so a deformation costs the sheet's points, not points times lattice
size, and runs in one thread: a dense product of these sizes gains nothing from the BLAS's
threads and, with the other cores busy, waits on them (cloth's 33^2 lattice ran 1.8 times
slower beside another job). Both bases reproduce linear functions,
so the lattice at rest gives back the sheet exactly (to round-off) and an
affine lattice gives the affine sheet.

- ``trilinear`` (default): hat functions of the lattice spacing; a control
  vertex moves only the sheet within one lattice cell of it (local, as the
  paper's "each control vertex is in charge of one area").
- ``bernstein``: Sederberg-Parry Bernstein polynomials of degree ``nx``,
  ``ny`` (global: one vertex moves the whole sheet, a little).
"""

from __future__ import annotations

from math import comb

import numpy as np
from scipy import sparse


def trilinear_basis(fraction: np.ndarray, cells: int) -> np.ndarray:
    """Hat-function weights ``(K, cells + 1)`` of points at ``fraction`` in [0, 1] (K,)."""
    u = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0) * cells
    nodes = np.arange(cells + 1)
    return np.clip(1.0 - np.abs(u[:, None] - nodes[None, :]), 0.0, None)


def bernstein_basis(fraction: np.ndarray, degree: int) -> np.ndarray:
    """Bernstein weights ``(K, degree + 1)``: ``C(n, i) u^i (1 - u)^(n - i)``."""
    u = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0)[:, None]
    i = np.arange(degree + 1)[None, :]
    binomial = np.array([comb(degree, k) for k in range(degree + 1)], dtype=float)[None, :]
    return binomial * u**i * (1.0 - u) ** (degree - i)


def basis(kind: str, fraction: np.ndarray, cells: int) -> np.ndarray:
    """Weights of ``kind`` ('trilinear' or 'bernstein') at ``fraction`` (K,) of the side."""
    if kind == "trilinear":
        return trilinear_basis(fraction, cells)
    if kind == "bernstein":
        return bernstein_basis(fraction, cells)
    raise ValueError(f"unknown FFD basis {kind!r}")


def weights(kind: str, fraction: np.ndarray, cells: int) -> np.ndarray | sparse.csr_array:
    """:func:`basis` as :func:`deform` takes it: a CSR matrix for the local ``trilinear``
    basis (two non-zeros a row), the dense matrix for the global ``bernstein`` one."""
    values = basis(kind, fraction, cells)
    return sparse.csr_array(values) if kind == "trilinear" else values


def deform(weights_x: np.ndarray | sparse.csr_array, weights_y: np.ndarray | sparse.csr_array,
           lattice: np.ndarray) -> np.ndarray:
    """Sheet points ``(Ky, Kx, 3)`` [m] from the lattice ``(2, ny + 1, nx + 1, 3)`` [m].

    ``weights_x`` (Kx, nx + 1) and ``weights_y`` (Ky, ny + 1) are basis values at
    the points' rest coordinates (dense or sparse, :func:`weights`); the mid-plane of the
    two layers is deformed.
    """
    mid = 0.5 * (lattice[0] + lattice[1])
    rows, cols = mid.shape[:2]
    along_y = (weights_y @ mid.reshape(rows, cols * 3)).reshape(-1, cols, 3)  # (Ky, nx + 1, 3)
    points = weights_x @ along_y.transpose(1, 0, 2).reshape(cols, -1)  # (Kx, Ky * 3)
    return np.ascontiguousarray(points.reshape(-1, along_y.shape[0], 3).transpose(1, 0, 2))


def deform_at(weights_x: np.ndarray | sparse.csr_array, weights_y: np.ndarray | sparse.csr_array,
              rows: np.ndarray, cols: np.ndarray,
              lattice: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mid-plane points ``(K, 3)`` [m] and unit normals ``(K, 3)`` at the sheet points
    whose basis rows are ``weights_y[rows]``, ``weights_x[cols]`` (K,), from the lattice
    ``(2, ny + 1, nx + 1, 3)`` [m]; the normal follows the couples' bottom-to-top axes."""
    wy, wx = _dense(weights_y)[rows], _dense(weights_x)[cols]

    def at(layer: np.ndarray) -> np.ndarray:
        # the sum over j (By) as one matrix product, then each point's own weights over i (Bx)
        along = (wy @ layer.reshape(layer.shape[0], -1)).reshape(len(wy), layer.shape[1], 3)
        return np.einsum("kic,ki->kc", along, wx)

    mid, up = at(0.5 * (lattice[0] + lattice[1])), at(lattice[1] - lattice[0])
    return mid, up / np.maximum(np.linalg.norm(up, axis=-1, keepdims=True), 1e-300)


def _dense(weights: np.ndarray | sparse.csr_array) -> np.ndarray:
    return weights.toarray() if sparse.issparse(weights) else weights
