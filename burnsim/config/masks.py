"""Mask images: the ignition masks an experiment names, read as boolean cell masks.

Reading a file is the edge's work: the model is built from the array read here, and the
fire's ignition (:mod:`burnsim.fire.ignition`) only sees that array.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from burnsim.errors import BurnsimError


def load_mask(path: str | Path, rows: int, cols: int, threshold: float) -> np.ndarray:
    """Read an image (or ``.npy`` array) as an ``(rows, cols)`` bool mask.

    Grey levels are scaled to [0, 1] and compared with ``threshold``; the image
    is resampled to the grid by nearest neighbour, its top row mapping to the
    sheet's far edge (largest y), so it looks like the sheet seen from above.
    """
    path = Path(path)
    try:
        if path.suffix == ".npy":
            grey = np.asarray(np.load(path), dtype=float)
            if grey.ndim != 2:
                raise BurnsimError(f"mask {path}: expected a 2D array, got shape {grey.shape}")
            top = max(float(grey.max()), 1e-12) if grey.dtype != bool else 1.0
            grey = grey / top
        else:
            from PIL import Image, UnidentifiedImageError

            try:
                with Image.open(path) as image:
                    grey = np.asarray(image.convert("L"), dtype=float) / 255.0
            except UnidentifiedImageError:
                raise BurnsimError(f"mask {path}: not an image file") from None
    except OSError as exc:
        raise BurnsimError(f"mask {path}: cannot read ({exc.strerror or exc})") from None
    except ValueError as exc:
        raise BurnsimError(f"mask {path}: cannot read ({exc})") from None
    src_rows = np.minimum((np.arange(rows) + 0.5) * grey.shape[0] / rows, grey.shape[0] - 1)
    src_cols = np.minimum((np.arange(cols) + 0.5) * grey.shape[1] / cols, grey.shape[1] - 1)
    resampled = grey[src_rows.astype(int)[:, None], src_cols.astype(int)[None, :]]
    mask = resampled[::-1] > threshold
    if not mask.any():
        raise BurnsimError(f"mask {path}: no pixel above threshold {threshold}")
    return mask
