"""A binary heap of cells by time, with each cell's place kept (so its key can move), and
the growing arrays the march fills: compiled helpers of :func:`burnsim.fire.marching.march`.

The heap is three arrays: ``keys`` (H,) float64 [s], ``cells`` (H,) int64 and ``slot``
(P,) int64, each cell's index in the heap or -1 outside it.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def sift_up(keys, cells, slot, i):
    """Move entry ``i`` of the heap towards the root until its parent is not later."""
    key, cell = keys[i], cells[i]
    while i > 0:
        parent = (i - 1) // 2
        if keys[parent] <= key:
            break
        keys[i], cells[i] = keys[parent], cells[parent]
        slot[cells[i]] = i
        i = parent
    keys[i], cells[i] = key, cell
    slot[cell] = i


@njit(cache=True, error_model="numpy")
def sift_down(keys, cells, slot, size, i):
    """Move entry ``i`` of the heap away from the root until no child is earlier."""
    key, cell = keys[i], cells[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= key:
            break
        keys[i], cells[i] = keys[child], cells[child]
        slot[cells[i]] = i
        i = child
    keys[i], cells[i] = key, cell
    slot[cell] = i


@njit(cache=True, error_model="numpy")
def set_key(keys, cells, slot, size, cell, key):
    """Insert ``cell`` with ``key``, or move it to its new ``key``; returns the size.
    The caller makes room (``size < keys.size``)."""
    i = slot[cell]
    if i < 0:
        keys[size], cells[size] = key, cell
        sift_up(keys, cells, slot, size)
        return size + 1
    old = keys[i]
    keys[i] = key
    if key < old:
        sift_up(keys, cells, slot, i)
    else:
        sift_down(keys, cells, slot, size, i)
    return size


@njit(cache=True, error_model="numpy")
def pop(keys, cells, slot, size):
    """Remove the earliest entry; returns ``(cell, size)``."""
    cell = cells[0]
    slot[cell] = -1
    size -= 1
    if size > 0:
        keys[0], cells[0] = keys[size], cells[size]
        sift_down(keys, cells, slot, size, 0)
    return cell, size


@njit(cache=True, error_model="numpy")
def grown(values, count):
    """``values`` with twice the room, its first ``count`` entries kept."""
    grown = np.empty(2 * values.size, values.dtype)
    grown[:count] = values[:count]
    return grown
