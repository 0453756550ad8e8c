"""The surface law's kernels (the one home of the rule; docs/surface.md has the derivation and sources):
the foredome's contact geometry, the soil and liquid force on the probe and on the SSP penetrometer tip,
the stored energy, and the compiled 1-DoF drop of :func:`hsds_mj.surface.soil.simulate_impact`.

Plain-number numba functions of a flat float64 parameter array (layout below;
:meth:`hsds_mj.surface.soil.SoilParams.to_array` builds it), so that the MuJoCo passive callback calls
them too. Forces on the probe are positive up; penetrations positive down.
"""
from __future__ import annotations

import numba
import numpy as np

# Layout of the flat parameter array (see SoilParams for units and meaning).
KIND = 0                 # 0 soil, 1 liquid
NOSE_RADIUS = 1          # m
BODY_RADIUS = 2          # m
DENSITY = 3              # kg/m^3
CRUST_STRENGTH = 4       # Pa
CRUST_THICKNESS = 5      # m
SURFACE_STRENGTH = 6     # Pa
DEEP_STRENGTH = 7        # Pa
STRENGTH_DEPTH = 8       # m
DYNAMIC_COEFFICIENT = 9  # -
UNLOAD_MODULUS = 10      # Pa
UNLOAD_DAMPING = 11      # N s/m
SLAM_COEFFICIENT = 12    # -
DRAG_COEFFICIENT = 13    # -
GRAVITY = 14             # m/s^2 (buoyancy only)
N_PARAMS = 15


@numba.njit(cache=True)
def cap_height(p):
    r_nose, r_body = p[NOSE_RADIUS], p[BODY_RADIUS]
    return r_nose - np.sqrt(r_nose * r_nose - r_body * r_body)


@numba.njit(cache=True)
def contact_area(x_m, p):
    """Cross-section of the foredome at penetration ``x_m`` [m^2]."""
    if x_m <= 0.0:
        return 0.0
    if x_m >= cap_height(p):
        return np.pi * p[BODY_RADIUS] ** 2
    return np.pi * (2.0 * p[NOSE_RADIUS] * x_m - x_m * x_m)


@numba.njit(cache=True)
def displaced_volume(x_m, p):
    """Volume of the foredome below the undisturbed surface at penetration ``x_m`` [m^3]."""
    if x_m <= 0.0:
        return 0.0
    h = cap_height(p)
    r_nose = p[NOSE_RADIUS]
    xc = min(x_m, h)
    v = np.pi * xc * xc * (3.0 * r_nose - xc) / 3.0
    if x_m > h:
        v += np.pi * p[BODY_RADIUS] ** 2 * (x_m - h)
    return v


@numba.njit(cache=True)
def buoyancy_energy(x_m, p):
    """Potential energy stored by buoyancy, rho g times the integral of V from 0 to ``x_m`` [J]."""
    if x_m <= 0.0:
        return 0.0
    h = cap_height(p)
    r_nose = p[NOSE_RADIUS]
    xc = min(x_m, h)
    u = np.pi * (r_nose * xc ** 3 / 3.0 - xc ** 4 / 12.0)
    if x_m > h:
        d = x_m - h
        u += displaced_volume(h, p) * d + np.pi * p[BODY_RADIUS] ** 2 * d * d / 2.0
    return p[DENSITY] * p[GRAVITY] * u


@numba.njit(cache=True)
def wetted_side_area(x_m, p):
    """Side area of the foredome wetted at penetration ``x_m`` that a lateral liquid flow meets [m^2]:
    4/3 a x on the cap (a the wetted radius; E), then the cylinder's 2 r (x - h) below the cap height h."""
    if x_m <= 0.0:
        return 0.0
    h = cap_height(p)
    return 4.0 / 3.0 * np.sqrt(contact_area(x_m, p) / np.pi) * min(x_m, h) + 2.0 * p[BODY_RADIUS] * max(x_m - h, 0.0)


@numba.njit(cache=True)
def bearing_strength(x_m, p):
    """Quasi-static bearing strength of the soil at depth ``x_m`` [Pa]."""
    h_crust = p[CRUST_THICKNESS]
    if x_m < h_crust:
        return p[CRUST_STRENGTH]
    deep = p[DEEP_STRENGTH]
    return deep + (p[SURFACE_STRENGTH] - deep) * np.exp(-(x_m - h_crust) / p[STRENGTH_DEPTH])


@numba.njit(cache=True)
def loading_force(x_m, v_m_s, p):
    """Soil force on the virgin loading curve at ``x_m`` moving down at ``v_m_s`` [N]."""
    dyn = p[DYNAMIC_COEFFICIENT] * p[DENSITY] * v_m_s * v_m_s if v_m_s > 0.0 else 0.0
    return contact_area(x_m, p) * (bearing_strength(x_m, p) + dyn)


@numba.njit(cache=True)
def unload_stiffness(x_max_m, p):
    """Stiffness of the elastic branch, 2 E* a for a rigid punch of the crater radius a [N/m]."""
    return 2.0 * p[UNLOAD_MODULUS] * np.sqrt(contact_area(x_max_m, p) / np.pi)


@numba.njit(cache=True)
def soil_force(x_m, v_m_s, x_max_m, f_max_n, params):
    """Force of the surface on the probe [N, positive up].

    ``x_m`` penetration below the undisturbed surface (positive down), ``v_m_s`` downward speed,
    ``x_max_m`` the crater depth reached so far and ``f_max_n`` the loading force when it was reached
    (keep both with :func:`soil_state`); ``params`` the array of :meth:`SoilParams.to_array`.
    """
    p = params
    if p[KIND] > 0.5:
        if x_m <= 0.0:
            return 0.0
        rho = p[DENSITY]
        area = contact_area(x_m, p)
        f = 0.5 * rho * p[DRAG_COEFFICIENT] * area * v_m_s * abs(v_m_s) + rho * p[GRAVITY] * displaced_volume(x_m, p)
        if v_m_s > 0.0 and x_m < cap_height(p):
            # v^2 dm_a/dx with m_a = C_s (4/3) rho a^3 and a^2 = 2 R x - x^2
            f += 4.0 * p[SLAM_COEFFICIENT] * rho * np.sqrt(area / np.pi) * (p[NOSE_RADIUS] - x_m) * v_m_s * v_m_s
        return f
    if x_m <= 0.0:
        return 0.0
    if x_m >= x_max_m:
        return loading_force(x_m, v_m_s, p)
    f = f_max_n - unload_stiffness(x_max_m, p) * (x_max_m - x_m) + p[UNLOAD_DAMPING] * v_m_s
    return f if f > 0.0 else 0.0


@numba.njit(cache=True)
def soil_state(x_m, v_m_s, x_max_m, f_max_n, params):
    """The state after a step to ``x_m``: (crater depth, loading force there). Call once per step."""
    if x_m > x_max_m:
        return x_m, loading_force(x_m, v_m_s, params)
    return x_max_m, f_max_n


@numba.njit(cache=True)
def tip_force(x_tip_m, v_m_s, x_tip_max_m, tip_area_m2, params):
    """Force of the surface on the penetrometer tip [N, positive up]: the loading law on the tip's own
    cross-section while it cuts virgin material (``x_tip_m >= x_tip_max_m``, moving down), else 0;
    for a liquid, drag ``1/2 rho C_d A v^2`` while moving down in it."""
    p = params
    if x_tip_m <= 0.0 or v_m_s <= 0.0:
        return 0.0
    if p[KIND] > 0.5:
        return 0.5 * p[DENSITY] * p[DRAG_COEFFICIENT] * tip_area_m2 * v_m_s * v_m_s
    if x_tip_m < x_tip_max_m:
        return 0.0
    return tip_area_m2 * (bearing_strength(x_tip_m, p) + p[DYNAMIC_COEFFICIENT] * p[DENSITY] * v_m_s * v_m_s)


@numba.njit(cache=True)
def stored_energy(x_m, x_max_m, f_max_n, params):
    """Recoverable energy held by the surface [J]: elastic branch (soil) or buoyancy (liquid)."""
    if params[KIND] > 0.5:
        return buoyancy_energy(x_m, params)
    if x_m >= x_max_m or x_m <= 0.0:
        return 0.0
    k = unload_stiffness(x_max_m, params)
    f = f_max_n - k * (x_max_m - x_m)
    return 0.5 * f * f / k if f > 0.0 else 0.0


# Columns of the per-run metrics array filled by simulate_drops.
M_PEAK, M_T_PEAK, M_WIDTH, M_XMAX, M_XEND, M_VEND, M_REBOUND, M_WORK, M_STORED = range(9)
N_METRICS = 9


@numba.njit(cache=True)
def pulse_width(a, n, dt, i_peak, level):
    """Time the sampled decel ``a[:n]`` stays above ``level`` around ``i_peak``, crossings interpolated."""
    i = i_peak
    while i > 0 and a[i - 1] >= level:
        i -= 1
    t_start = i * dt
    if i > 0:
        t_start -= dt * (a[i] - level) / (a[i] - a[i - 1])
    j = i_peak
    while j < n - 1 and a[j + 1] >= level:
        j += 1
    t_end = j * dt
    if j < n - 1:
        t_end += dt * (a[j] - level) / (a[j] - a[j + 1])
    return t_end - t_start


@numba.njit(cache=True)
def simulate_drops(params, mass, speed, gravity, dt, n_steps, stride, out_a, out_x, out_v, metrics):
    """Semi-implicit Euler drop of each run from x = 0 at ``speed`` down; fills outputs in place."""
    a = np.empty(n_steps + 1)
    for r in range(params.shape[0]):
        p = params[r]
        m = mass[r]
        x, v, x_max, f_max = 0.0, speed[r], 0.0, 0.0
        f_prev, x_prev, work = 0.0, 0.0, 0.0
        rebound, left, n_first = 0.0, False, n_steps + 1
        for n in range(n_steps + 1):
            f = soil_force(x, v, x_max, f_max, p)
            work += 0.5 * (f + f_prev) * (x - x_prev)
            a[n] = f / m
            if n % stride == 0:
                k = n // stride
                out_a[r, k], out_x[r, k], out_v[r, k] = a[n], x, v
            lost = x <= 0.0 if p[KIND] > 0.5 else f <= 0.0
            if not left and n > 0 and lost and v < 0.0:
                rebound, left, n_first = -v, True, n
            if n == n_steps:
                break
            f_prev, x_prev = f, x
            v += (gravity - f / m) * dt
            x += v * dt
            x_max, f_max = soil_state(x, v, x_max, f_max, p)
        i_peak = np.argmax(a[:n_first])
        metrics[r, M_PEAK] = a[i_peak]
        metrics[r, M_T_PEAK] = i_peak * dt
        metrics[r, M_WIDTH] = pulse_width(a, n_first, dt, i_peak, 0.1 * a[i_peak])
        metrics[r, M_XMAX] = x_max
        metrics[r, M_XEND] = x
        metrics[r, M_VEND] = v
        metrics[r, M_REBOUND] = rebound
        metrics[r, M_WORK] = work
        metrics[r, M_STORED] = stored_energy(x, x_max, f_max, p)
