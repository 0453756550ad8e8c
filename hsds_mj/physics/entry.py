"""Aerodynamics of the entry configuration (front shield on): the one home of the rules.

Coefficients against angle of attack, Mach number and Knudsen number (aero database ``[entry]``):

* continuum (Kn <= Kn_c): CA_c(alpha) f_M(M), CN_c(alpha); free-molecular (Kn >= Kn_fm): CA_fm(alpha),
  CN_fm(alpha); between them the bridge b = sin²(pi/2 s), s = (log10 Kn − log10 Kn_c) /
  (log10 Kn_fm − log10 Kn_c), C = C_c + b (C_fm − C_c): the standard sine-squared bridging (Wilmoth et
  al. 1997, AIAA 97-2509; the aero database's comments give the grades).
* CA is multiplied by the scenario's ``aero_scale``; CN takes the sign of alpha; the pitching moment about
  the CoM on the diameter is Cm = −(static margin / D) CN (restoring).
* Drag and lift areas at angle of attack alpha: CD A = (CA cos alpha + CN sin alpha) A,
  CL A = (CN cos alpha − CA sin alpha) A.

The tables are the aero database's flat layout (:func:`hsds_mj.physics.tables.grid_interp`): at
``aoa_offset`` the alpha grid [deg] and the columns CA_fm, CN_fm, CA_c, CN_c; at ``mach_offset`` the Mach
grid and f_M.
"""
from __future__ import annotations

import math

import numba

from .tables import grid_interp


@numba.njit(cache=True)
def knudsen_bridge(knudsen, log10_kn_cont, log10_kn_fm):
    """Fraction of the free-molecular value: 0 in the continuum, 1 in free-molecular flow."""
    lk = math.log10(max(knudsen, 1e-30))
    if lk <= log10_kn_cont:
        return 0.0
    if lk >= log10_kn_fm:
        return 1.0
    s = (lk - log10_kn_cont) / (log10_kn_fm - log10_kn_cont)
    return math.sin(0.5 * math.pi * s) ** 2


@numba.njit(cache=True)
def entry_coefficients(table, aoa_offset, n_aoa, mach_offset, n_mach, log10_kn_cont, log10_kn_fm,
                       static_margin_d, ca_scale, knudsen, mach, aoa_deg):
    """(CA, CN, Cm) of the entry configuration at ``aoa_deg`` (module docstring)."""
    a = min(abs(aoa_deg), table[aoa_offset + n_aoa - 1])
    f = grid_interp(table, mach_offset, n_mach, mach, 1)
    ca_c = grid_interp(table, aoa_offset, n_aoa, a, 3) * f
    cn_c = grid_interp(table, aoa_offset, n_aoa, a, 4)
    ca_f = grid_interp(table, aoa_offset, n_aoa, a, 1)
    cn_f = grid_interp(table, aoa_offset, n_aoa, a, 2)
    b = knudsen_bridge(knudsen, log10_kn_cont, log10_kn_fm)
    ca = (ca_c + b * (ca_f - ca_c)) * ca_scale
    cn = math.copysign(cn_c + b * (cn_f - cn_c), aoa_deg)
    return ca, cn, -static_margin_d * cn


@numba.njit(cache=True)
def drag_lift_areas(ca, cn, aoa_rad, area_m2):
    """(CD A, CL A) [m²] from the body-axis coefficients at angle of attack ``aoa_rad``."""
    s, c = math.sin(aoa_rad), math.cos(aoa_rad)
    return (ca * c + cn * s) * area_m2, (cn * c - ca * s) * area_m2
