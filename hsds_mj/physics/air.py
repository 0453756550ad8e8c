"""Air and wind at an altitude, from the flat tables both engines carry (the one home of the rules).

Air columns (:func:`air_columns`): log density, speed of sound, log mean free path on the atmosphere's
uniform grid: the AtmosphereTable's rules (log-linear for density and mean free path, extrapolated beyond
the grid with the end intervals' scale height; linear and held for the speed of sound). Wind columns
(:func:`wind_columns`): east, north, up [m/s] on the wind grid, linear and held outside it
(:class:`hsds_mj.environment.winds.WindModel`). The wind blows in the local east, north, up axes at the
position; :func:`wind_xyz` turns it into planet body-fixed axes (:func:`local_up_east`).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .tables import uniform_interp


def air_columns(atmosphere) -> np.ndarray:
    """The three air columns of an AtmosphereTable, concatenated (layout of :func:`air_at`)."""
    return np.concatenate([np.log(atmosphere.density_kg_m3), atmosphere.speed_of_sound_m_s,
                           np.log(atmosphere.mean_free_path_m)])


def wind_columns(winds) -> np.ndarray:
    """The east, north, up columns of a wind model, concatenated (layout of :func:`wind_at`)."""
    return np.concatenate([winds.east_m_s, winds.north_m_s, winds.up_m_s])


@numba.njit(cache=True)
def air_at(table, offset, n, z0_m, dz_m, h_m):
    """(density [kg/m³], speed of sound [m/s], mean free path [m]) at altitude ``h_m`` from the air columns
    at ``table[offset:offset + 3 n]`` on the grid ``z0_m + k dz_m``."""
    rho = math.exp(uniform_interp(table, offset, n, z0_m, dz_m, h_m, False))
    a = uniform_interp(table, offset + n, n, z0_m, dz_m, h_m, True)
    lam = math.exp(uniform_interp(table, offset + 2 * n, n, z0_m, dz_m, h_m, False))
    return rho, a, lam


@numba.njit(cache=True)
def wind_at(table, offset, n, z0_m, dz_m, h_m):
    """(east, north, up) wind [m/s] at altitude ``h_m`` from the wind columns at ``table[offset:offset + 3 n]``."""
    return (uniform_interp(table, offset, n, z0_m, dz_m, h_m, True),
            uniform_interp(table, offset + n, n, z0_m, dz_m, h_m, True),
            uniform_interp(table, offset + 2 * n, n, z0_m, dz_m, h_m, True))


@numba.njit(cache=True)
def local_up_east(x, y, z):
    """Local up (3) and east (2: its z-component is 0) unit vectors at body-fixed (x, y, z) [m]; north is
    up x east = (-u_z e_y, u_z e_x, u_x e_y - u_y e_x)."""
    r = math.sqrt(x * x + y * y + z * z)
    rho_xy = math.hypot(x, y)
    return x / r, y / r, z / r, -y / rho_xy, x / rho_xy


@numba.njit(cache=True)
def wind_xyz(x, y, z, east_m_s, north_m_s, up_m_s):
    """The local (east, north, up) wind at body-fixed (x, y, z) in body-fixed axes [m/s]."""
    ux, uy, uz, ex, ey = local_up_east(x, y, z)
    nx, ny, nz = -uz * ey, uz * ex, ux * ey - uy * ex
    return (east_m_s * ex + north_m_s * nx + up_m_s * ux, east_m_s * ey + north_m_s * ny + up_m_s * uy,
            north_m_s * nz + up_m_s * uz)
