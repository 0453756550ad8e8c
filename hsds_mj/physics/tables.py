"""Table lookups (the one home of the rules): a uniform altitude grid and a short tabulated grid.

Tables are flat float64 arrays so that compiled code can hold many in one (the MuJoCo numeric table):

* uniform: the ``n`` samples ``table[offset:offset + n]`` on the grid ``z0 + k dz``. Linear between
  nodes; beyond the grid, extrapolated from the end intervals (log-interpolated columns: the scale height
  continues) or, with ``clamp``, held at the end values.
* gridded: a grid ``table[offset:offset + n]`` followed by its columns, column ``col`` at
  ``offset + col n``; linear and clamped at the ends, as ``numpy.interp``.
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def uniform_interp(table, offset, n, z0, dz, z, clamp):
    """Value at ``z`` of the uniform-grid samples ``table[offset:offset + n]`` (module docstring)."""
    s = (z - z0) / dz
    i = min(max(int(math.floor(s)), 0), n - 2)
    f = s - i
    if clamp:
        f = min(max(f, 0.0), 1.0)
    a = table[offset + i]
    return a + f * (table[offset + i + 1] - a)


@numba.njit(cache=True)
def uniform_interp_many(values, z0, dz, z, clamp):
    """:func:`uniform_interp` of the whole array ``values`` at every element of the 1-D array ``z``."""
    out = np.empty(z.size)
    for k in range(z.size):
        out[k] = uniform_interp(values, 0, values.size, z0, dz, z[k], clamp)
    return out


@numba.njit(cache=True)
def grid_interp(table, offset, n, x, col):
    """Column ``col`` of a gridded table at ``x`` (module docstring): linear, clamped at the ends."""
    if x <= table[offset]:
        return table[offset + col * n]
    if x >= table[offset + n - 1]:
        return table[offset + col * n + n - 1]
    i = 0
    while table[offset + i + 1] < x:
        i += 1
    f = (x - table[offset + i]) / (table[offset + i + 1] - table[offset + i])
    a = table[offset + col * n + i]
    return a + f * (table[offset + col * n + i + 1] - a)
