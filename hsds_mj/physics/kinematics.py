"""What an accelerometer reads: the specific force of a body flying in Titan's rotating frame, and at a
site off its centre of mass (the one home of both rules; the 6-DoF truth and its impact frames call them).

In a frame turning at Omega (Titan's spin, world axes) a body at r with velocity v and acceleration a
reads ``f = a + 2 Omega x v + Omega x (Omega x r) - g``: its inertial acceleration less gravitation.
A site at the lever arm s from the centre of mass of a rigid body turning at w with angular acceleration
alpha (all in the body's axes) reads ``f_site = f + alpha x s + w x (w x s)``.
Plain numpy on (3,) or (n, 3) arrays (single 3-vectors on a fast path: the 6-DoF records call these for
every sample and every impact step).
"""
from __future__ import annotations

import numpy as np


def cross(a, b) -> np.ndarray:
    """a x b of 3-vectors (3,) or rows (n, 3); the same arithmetic as numpy.cross, faster on one vector."""
    if np.ndim(a) == 1 and np.ndim(b) == 1:
        return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    return np.cross(a, b)


def specific_force(accel_m_s2, velocity_m_s, position_m, omega_rad_s, gravity_m_s2) -> np.ndarray:
    """Specific force [m/s^2] in the rotating frame (module docstring), every vector in the same axes."""
    return accel_m_s2 + 2.0 * cross(omega_rad_s, velocity_m_s) + cross(omega_rad_s, cross(omega_rad_s, position_m)) \
        - gravity_m_s2


def site_specific_force(f_com_m_s2, angular_accel_rad_s2, angular_velocity_rad_s, lever_arm_m) -> np.ndarray:
    """Specific force [m/s^2] at a site ``lever_arm_m`` from the centre of mass, body axes throughout."""
    w = angular_velocity_rad_s
    return f_com_m_s2 + cross(angular_accel_rad_s2, lever_arm_m) + cross(w, cross(w, lever_arm_m))
