"""Spin vanes of the descent module: the roll torque that spins it up (the one home of the rule).

Each of the n vanes at radius r is a small wing of area A, slope CL_alpha, canted by delta to the axial
flow. Spinning at p, it meets the flow at delta - p r / V, so the roll torque is
``q n A CL_alpha r (delta - p r / V)`` (strip theory, E; FACTS §1 for n = 36, §9 for delta 2-3 deg):
a drive toward the equilibrium spin p = delta V / r with its own aerodynamic damping.
"""
from __future__ import annotations

import numba


@numba.njit(cache=True)
def vane_torque_factor_m3(count, area_m2, cl_alpha_per_rad, radius_m):
    """n A CL_alpha r [m^3]: the roll torque per unit dynamic pressure and radian of incidence."""
    return count * area_m2 * cl_alpha_per_rad * radius_m


@numba.njit(cache=True)
def vane_roll_torque_n_m(dynamic_pressure_pa, torque_factor_m3, cant_rad, spin_rad_s, radius_m, airspeed_m_s):
    """Roll torque [N m] about the probe's axis (positive in the vanes' spin sense); 0 at rest."""
    if airspeed_m_s <= 0.0:
        return 0.0
    return dynamic_pressure_pa * torque_factor_m3 * (cant_rad - spin_rad_s * radius_m / airspeed_m_s)
