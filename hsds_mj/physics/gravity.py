"""Zonal (J2, J3) gravity of Titan in the body-fixed frame (z = spin axis), referred to R_TITAN_M (ENV §1):
the one home of the rule; both engines and the object layer call it.

U = −GM/r [1 − J2 (R/r)² P2(sin φ) − J3 (R/r)³ P3(sin φ)], a = −∇U. Gravitation only: no centrifugal
term (that belongs to the rotating-frame equations of motion) and no Saturn tide (≤ 1e-4 g, ENV §3).
"""
from __future__ import annotations

import numba

from hsds_mj.constants import GM_TITAN_M3_S2, J2_TITAN, J3_TITAN, R_TITAN_M


@numba.njit(cache=True)
def gravity_accel_xyz(x, y, z, j2=J2_TITAN, j3=J3_TITAN):
    """Gravitational acceleration (ax, ay, az) [m/s²] at body-fixed (x, y, z) [m].

    Per zonal term n: a_n = GM J_n R^n / r^(n+2) [((n+1) P_n + s P_n') r̂ − P_n' ẑ], s = z/r.
    """
    r2 = x * x + y * y + z * z
    r = r2 ** 0.5
    s = z / r
    q = R_TITAN_M / r
    k0 = GM_TITAN_M3_S2 / r2
    k2 = k0 * j2 * q * q
    k3 = k0 * j3 * q * q * q
    s2 = s * s
    f_radial = -k0 + k2 * (7.5 * s2 - 1.5) + k3 * s * (17.5 * s2 - 7.5)
    f_axial = -(k2 * 3.0 * s + k3 * (7.5 * s2 - 1.5))
    return f_radial * x / r, f_radial * y / r, f_radial * s + f_axial
