"""Coulomb friction of the ground plane, where the ground stops a couple's fall.

The ground (``z = ground``) holds the couples up in every substep: a couple that reaches
below it is put back on it and its downward velocity removed. That removed normal
velocity ``dv_n >= 0`` [m/s] is the ground's normal impulse per unit mass in the substep,
and friction acts on the tangential velocity ``v_t`` (along x and y) with it, Coulomb's
law at velocity level:

- static: where ``|v_t| <= mu_s dv_n``, the couple stops sliding;
- kinetic: else ``v_t`` loses ``mu_k dv_n`` along itself.

A sheet resting under its weight has ``dv_n = g_n h`` each substep ``h``, so sliding it
decelerates by ``mu_k g_n`` and it holds while the pull along the table is at most
``mu_s`` of its weight: on a table tilted by ``phi`` it holds for ``tan(phi) <= mu_s`` and
slides above (``tests/test_ground.py``). Friction only takes energy away.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy", inline="always")
def friction(vx, vy, stopped, static, kinetic):
    """The tangential velocity ``(vx, vy)`` [m/s] after the ground stopped ``stopped``
    [m/s] of a couple's normal velocity, with friction coefficients ``static`` and
    ``kinetic`` [1] (module docstring)."""
    if stopped <= 0.0:
        return vx, vy
    speed = math.sqrt(vx * vx + vy * vy)
    if speed <= static * stopped:
        return 0.0, 0.0
    scale = 1.0 - kinetic * stopped / speed
    return vx * scale, vy * scale
