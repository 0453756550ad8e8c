"""Titan's gravity as a point mass, g = GM / (R + z)^2 (ENV §1): the radial gravity of the hydrostatic
atmosphere and what an accelerometer reads at rest on the surface (the one home of that rule).

Plain numpy on scalars or arrays, without numba, so that the sensor layer imports it cheaply. The zonal
field (J2, J3) that the engines fly is :mod:`hsds_mj.physics.gravity`; the two differ by < 1e-4 relative
on Titan (J2 = 3.3e-5), below every sensor's resolution.
"""
from __future__ import annotations

import numpy as np

from hsds_mj.constants import GM_TITAN_M3_S2, R_TITAN_M


def point_mass_gravity_m_s2(altitude_m):
    """g [m/s^2] at ``altitude_m`` [m] above the reference sphere (scalar or array)."""
    return GM_TITAN_M3_S2 / (R_TITAN_M + np.asarray(altitude_m, float)) ** 2
