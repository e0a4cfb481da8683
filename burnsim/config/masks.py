"""Mask images: the ignition masks an experiment names, read as boolean cell masks.

Reading a file is the edge's work: the model is built from the array read here, and the
fire's ignition (:mod:`burnsim.fire.ignition`) only sees that array.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from burnsim.errors import BurnsimError

#: How far a mask's aspect ratio may differ from the sheet's (a pixel of rounding in a
#: hundred-pixel image) before it is refused rather than stretched onto it.
ASPECT_TOLERANCE = 0.01


def load_mask(path: str | Path, rows: int, cols: int, threshold: float) -> np.ndarray:
    """Read an image (or ``.npy`` array) as an ``(rows, cols)`` bool mask.

    Grey levels are scaled to [0, 1] and compared with ``threshold``; where the image has
    an alpha channel, a pixel's grey level is weighed by its opacity, so a transparent
    pixel is black (not in the mask). An image of another shape than the sheet's (beyond
    ASPECT_TOLERANCE) is refused, not stretched. The image is resampled to the grid by nearest
    neighbour, its top row mapping to the sheet's far edge (largest y), so it looks like
    the sheet seen from above. An image of more pixels than Pillow decodes without a
    warning (``PIL.Image.MAX_IMAGE_PIXELS``, its guard against decompression bombs) is
    refused before it is decoded: a mask needs no more pixels than the sheet has cells.
    """
    path = Path(path)
    try:
        grey = _read_npy(path) if path.suffix == ".npy" else _read_image(path)
    except OSError as exc:
        raise BurnsimError(f"mask {path}: cannot read ({exc.strerror or exc})") from None
    except ValueError as exc:
        raise BurnsimError(f"mask {path}: cannot read ({exc})") from None
    stretch = (rows / grey.shape[0]) / (cols / grey.shape[1])
    if abs(stretch - 1.0) > ASPECT_TOLERANCE:
        raise BurnsimError(
            f"mask {path}: is {grey.shape[1]} x {grey.shape[0]} pixels (width x height), "
            f"the sheet {cols} x {rows} cells: it would be stretched {stretch:.3g} times "
            "as much along y as along x; give an image of the sheet's shape")
    src_rows = np.minimum((np.arange(rows) + 0.5) * grey.shape[0] / rows, grey.shape[0] - 1)
    src_cols = np.minimum((np.arange(cols) + 0.5) * grey.shape[1] / cols, grey.shape[1] - 1)
    resampled = grey[src_rows.astype(int)[:, None], src_cols.astype(int)[None, :]]
    mask = resampled[::-1] > threshold
    if not mask.any():
        raise BurnsimError(f"mask {path}: no pixel above threshold {threshold}")
    return mask


def _read_npy(path: Path) -> np.ndarray:
    """A 2D array's values scaled to [0, 1] by its maximum (a bool array as it is)."""
    grey = np.asarray(np.load(path, allow_pickle=False), dtype=float)
    if grey.ndim != 2 or grey.size == 0:
        raise BurnsimError(f"mask {path}: expected a non-empty 2D array, got shape "
                           f"{grey.shape}")
    if not np.isfinite(grey).all():
        raise BurnsimError(f"mask {path}: holds NaN or infinite values")
    top = max(float(grey.max()), 1e-12)
    return grey / top


def _read_image(path: Path) -> np.ndarray:
    """An image's grey levels in [0, 1], weighed by its opacity where it has alpha."""
    import warnings

    from PIL import Image, UnidentifiedImageError

    limit = Image.MAX_IMAGE_PIXELS

    def too_large(pixels: str) -> BurnsimError:
        return BurnsimError(f"mask {path}: {pixels} pixels, more than the {limit:,} burnsim "
                            "reads; scale it down (the sheet has sheet.cells x sheet.cells "
                            "cells)")

    try:
        with warnings.catch_warnings():  # Pillow warns of an image past its limit: refused
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            image = Image.open(path)
    except UnidentifiedImageError:
        raise BurnsimError(f"mask {path}: not an image file") from None
    except Image.DecompressionBombError:  # past twice the limit, Pillow refuses to open
        raise too_large(f"over {2 * limit:,}") from None
    with image:
        width, height = image.size
        if limit is not None and width * height > limit:
            raise too_large(f"{width} x {height}")
        has_alpha = image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info
        if not has_alpha:
            return np.asarray(image.convert("L"), dtype=float) / 255.0
        rgba = image.convert("RGBA")
        grey = np.asarray(rgba.convert("L"), dtype=float) / 255.0
        return grey * np.asarray(rgba.getchannel("A"), dtype=float) / 255.0
