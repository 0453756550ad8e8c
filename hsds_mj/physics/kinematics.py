"""What an accelerometer reads: the specific force of a body flying in Titan's rotating frame, and at a
site off its centre of mass (the one home of both rules; the 6-DoF truth and its impact frames call them).

In a frame turning at Omega (Titan's spin, world axes) a body at r with velocity v and acceleration a
reads ``f = a + 2 Omega x v + Omega x (Omega x r) - g``: its inertial acceleration less gravitation.
A site at the lever arm s from the centre of mass of a rigid body turning at w with angular acceleration
alpha (all in the body's axes) reads ``f_site = f + alpha x s + w x (w x s)``.
Plain numpy on (3,) or (n, 3) arrays.
"""
from __future__ import annotations

import numpy as np


def specific_force(accel_m_s2, velocity_m_s, position_m, omega_rad_s, gravity_m_s2) -> np.ndarray:
    """Specific force [m/s^2] in the rotating frame (module docstring), every vector in the same axes."""
    om = np.asarray(omega_rad_s, float)
    return (np.asarray(accel_m_s2, float) + 2.0 * np.cross(om, velocity_m_s)
            + np.cross(om, np.cross(om, position_m)) - np.asarray(gravity_m_s2, float))


def site_specific_force(f_com_m_s2, angular_accel_rad_s2, angular_velocity_rad_s, lever_arm_m) -> np.ndarray:
    """Specific force [m/s^2] at a site ``lever_arm_m`` from the centre of mass, body axes throughout."""
    w = np.asarray(angular_velocity_rad_s, float)
    return np.asarray(f_com_m_s2, float) + np.cross(angular_accel_rad_s2, lever_arm_m) + np.cross(w, np.cross(w, lever_arm_m))
