"""Impact of the Huygens descent module on a soil or a liquid: a scalar force law and a 1-DoF drop.

The law (docs/surface.md has the derivation and the sources):

* Geometry. The foredome is a spherical cap of radius ``nose_radius_m`` on a cylinder of radius
  ``body_radius_m``. At penetration ``x`` (m, positive down) the contact area is
  ``A(x) = pi (2 R x - x^2)`` up to the cap height ``h = R - sqrt(R^2 - r^2)``, then ``pi r^2``.
* Soil, virgin loading (``x >= x_max``): Poncelet-type ``F = A(x) (sigma(x) + c_dyn rho v^2)``, the
  dynamic term only while moving down. ``sigma`` is ``crust_strength_pa`` over ``crust_thickness_m``,
  then ``deep + (surface - deep) exp(-(x - h_crust) / strength_depth_m)``.
* Soil, unloading and reloading (``x < x_max``): elastic line from the turning point,
  ``F = max(0, F_max - k (x_max - x) + c_u v)`` with ``k = 2 E* a(x_max)`` (rigid flat punch of the
  crater radius ``a`` on an elastic half-space) and a dashpot ``c_u``. The crater ``x_max`` is kept.
* Liquid: slam ``v^2 dm_a/dx`` with the von Karman added mass ``m_a = C_s (4/3) rho a^3`` (entering
  only, while the wetted radius grows), drag ``1/2 rho C_d A v|v|`` and buoyancy ``rho g V(x)``.

The force is on the probe, positive up. ``soil_force`` is a pure scalar function of a flat float
array (layout below) so that a compiled MuJoCo passive callback can call it.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numba
import numpy as np

from hsds_mj.errors import InputError

#: Surface gravity used for the impact [m/s^2]; FACTS §7 gives GM/R^2 = 1.354 (D), 1.352 is the
#: value used by the impact tools (0.15 % lower, negligible beside the soil uncertainty; E).
GRAVITY_M_S2 = 1.352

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

KINDS = {"soil": 0.0, "liquid": 1.0}


@dataclass(frozen=True)
class SoilParams:
    """Parameters of the impact law, SI units; the array layout is ``ARRAY_FIELDS``.

    Material values have no defaults: they come from a preset (data/surfaces.toml). Soil-only fields
    are ignored by a liquid and the reverse. ``friction_coefficient``, ``rolling_friction_m`` and
    ``torsional_friction_m`` are for the later MuJoCo contact phase and are not in the array.
    """

    kind: str                                # "soil" | "liquid"
    density_kg_m3: float                     # soil bulk or liquid density
    crust_strength_pa: float                 # bearing strength of the top layer ...
    crust_thickness_m: float                 # ... over this thickness (0: no crust)
    surface_strength_pa: float               # bearing strength just below the crust ...
    deep_strength_pa: float                  # ... and at depth,
    strength_depth_m: float                  # ... with this e-folding depth between the two
    dynamic_coefficient: float               # Poncelet c_dyn of the rho v^2 term
    unload_modulus_pa: float                 # reduced modulus E* of the elastic branch
    unload_damping_n_s_m: float              # dashpot on the elastic branch
    slam_coefficient: float                  # multiplies the von Karman added mass (liquid)
    drag_coefficient: float                  # liquid drag coefficient on A(x)
    friction_coefficient: float              # sliding, MuJoCo phase
    rolling_friction_m: float                # rolling resistance length (torque / normal force), MuJoCo phase
    torsional_friction_m: float              # resistance to spinning on the contact (torque / normal force), same
    nose_radius_m: float = 1.75              # foredome radius, D/E: the presets' (docs/surface.md, "Foredome")
    body_radius_m: float = 0.65              # DM diameter 1.3 m, FACTS §1 (S30)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError("SoilParams", "kind", self.kind, f"one of {sorted(KINDS)}")
        for f in fields(self):
            if f.name == "kind":
                continue
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not np.isfinite(value):
                raise InputError("SoilParams", f.name, value, "a finite number")
            positive = f.name in ("nose_radius_m", "body_radius_m", "density_kg_m3", "strength_depth_m")
            if (value <= 0.0) if positive else (value < 0.0):
                raise InputError("SoilParams", f.name, value, "> 0" if positive else ">= 0")
        if self.body_radius_m > self.nose_radius_m:
            raise InputError("SoilParams", "body_radius_m", self.body_radius_m,
                             f"<= nose_radius_m ({self.nose_radius_m})")

    def to_array(self, gravity_m_s2: float = GRAVITY_M_S2) -> np.ndarray:
        """The flat float64 array read by :func:`soil_force` (layout: module constants)."""
        values = [KINDS[self.kind]] + [float(getattr(self, n)) for n in ARRAY_FIELDS[1:GRAVITY]]
        return np.array(values + [float(gravity_m_s2)], dtype=np.float64)

    def replace(self, **changes) -> "SoilParams":
        """A copy with some fields changed (validated)."""
        return SoilParams(**{**asdict(self), **changes})

    @classmethod
    def from_array(cls, array: np.ndarray, **contact) -> "SoilParams":
        """Inverse of :meth:`to_array` (the gravity slot is dropped); ``contact``: the contact-phase fields
        (friction_coefficient, rolling_friction_m, torsional_friction_m)."""
        kind = "liquid" if array[KIND] > 0.5 else "soil"
        values = {n: float(array[i]) for i, n in enumerate(ARRAY_FIELDS) if 0 < i < GRAVITY}
        return cls(kind=kind, **contact, **values)


#: Names of the array slots, in order (``kind`` and ``gravity_m_s2`` included).
ARRAY_FIELDS = ("kind", "nose_radius_m", "body_radius_m", "density_kg_m3", "crust_strength_pa",
                "crust_thickness_m", "surface_strength_pa", "deep_strength_pa", "strength_depth_m",
                "dynamic_coefficient", "unload_modulus_pa", "unload_damping_n_s_m", "slam_coefficient",
                "drag_coefficient", "gravity_m_s2")
#: The numeric law parameters (array slots between ``kind`` and ``gravity_m_s2``): what a fit may move.
FITTABLE = ARRAY_FIELDS[1:GRAVITY]


@numba.njit(cache=True)
def _cap_height(p):
    r_nose, r_body = p[NOSE_RADIUS], p[BODY_RADIUS]
    return r_nose - np.sqrt(r_nose * r_nose - r_body * r_body)


@numba.njit(cache=True)
def contact_area(x_m, p):
    """Cross-section of the foredome at penetration ``x_m`` [m^2]."""
    if x_m <= 0.0:
        return 0.0
    if x_m >= _cap_height(p):
        return np.pi * p[BODY_RADIUS] ** 2
    return np.pi * (2.0 * p[NOSE_RADIUS] * x_m - x_m * x_m)


@numba.njit(cache=True)
def displaced_volume(x_m, p):
    """Volume of the foredome below the undisturbed surface at penetration ``x_m`` [m^3]."""
    if x_m <= 0.0:
        return 0.0
    h = _cap_height(p)
    r_nose = p[NOSE_RADIUS]
    xc = min(x_m, h)
    v = np.pi * xc * xc * (3.0 * r_nose - xc) / 3.0
    if x_m > h:
        v += np.pi * p[BODY_RADIUS] ** 2 * (x_m - h)
    return v


@numba.njit(cache=True)
def _buoyancy_energy(x_m, p):
    """Potential energy stored by buoyancy, rho g times the integral of V from 0 to ``x_m`` [J]."""
    if x_m <= 0.0:
        return 0.0
    h = _cap_height(p)
    r_nose = p[NOSE_RADIUS]
    xc = min(x_m, h)
    u = np.pi * (r_nose * xc ** 3 / 3.0 - xc ** 4 / 12.0)
    if x_m > h:
        d = x_m - h
        u += displaced_volume(h, p) * d + np.pi * p[BODY_RADIUS] ** 2 * d * d / 2.0
    return p[DENSITY] * p[GRAVITY] * u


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
        if v_m_s > 0.0 and x_m < _cap_height(p):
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


#: SSP ACC-E penetrometer tip (FACTS §6: force transducer, 15 g sensor mass, 10 kHz over ~1 s). Tip:
#: a 16 mm diameter hemisphere (R, Lorenz et al. 1994, not re-checked), taken as a flat punch of its
#: cross-section (E); it reads the virgin soil ahead of the foredome (no elastic branch, E).
PENETROMETER_TIP_DIAMETER_M = 0.016
PENETROMETER_SENSOR_MASS_KG = 0.015
PENETROMETER_TIP_AREA_M2 = math.pi * 0.25 * PENETROMETER_TIP_DIAMETER_M ** 2
#: How far the tip stands ahead of the foredome (E: the MJCF site ssp_penetrometer, DM (-0.57, 0.20, 0),
#: against the 1.25 m foredome sphere at 0.20 m off the axis).
PENETROMETER_PROTRUSION_M = 0.056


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


def penetrometer_force(penetration_m, speed_m_s, specific_force_m_s2, params: np.ndarray) -> np.ndarray:
    """SSP ACC-E transducer force [N, compression positive] along a vertical 1-DoF profile: the tip force
    at depth ``penetration + PENETROMETER_PROTRUSION_M`` (virgin material only) less the 15 g sensor mass
    times the axial specific force (FACTS §6)."""
    x_tip = np.asarray(penetration_m, float) + PENETROMETER_PROTRUSION_M
    deepest = np.maximum.accumulate(x_tip)
    f = np.array([tip_force(xt, v, xm, PENETROMETER_TIP_AREA_M2, params)
                  for xt, v, xm in zip(x_tip, np.asarray(speed_m_s, float), deepest)])
    return f - PENETROMETER_SENSOR_MASS_KG * np.asarray(specific_force_m_s2, float)


@numba.njit(cache=True)
def stored_energy(x_m, x_max_m, f_max_n, params):
    """Recoverable energy held by the surface [J]: elastic branch (soil) or buoyancy (liquid)."""
    if params[KIND] > 0.5:
        return _buoyancy_energy(x_m, params)
    if x_m >= x_max_m or x_m <= 0.0:
        return 0.0
    k = unload_stiffness(x_max_m, params)
    f = f_max_n - k * (x_max_m - x_m)
    return 0.5 * f * f / k if f > 0.0 else 0.0


# Columns of the per-run metrics array filled by _simulate.
_M_PEAK, _M_T_PEAK, _M_WIDTH, _M_XMAX, _M_XEND, _M_VEND, _M_REBOUND, _M_WORK, _M_STORED = range(9)
_N_METRICS = 9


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
def _simulate(params, mass, speed, gravity, dt, n_steps, stride, out_a, out_x, out_v, metrics):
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
        metrics[r, _M_PEAK] = a[i_peak]
        metrics[r, _M_T_PEAK] = i_peak * dt
        metrics[r, _M_WIDTH] = pulse_width(a, n_first, dt, i_peak, 0.1 * a[i_peak])
        metrics[r, _M_XMAX] = x_max
        metrics[r, _M_XEND] = x
        metrics[r, _M_VEND] = v
        metrics[r, _M_REBOUND] = rebound
        metrics[r, _M_WORK] = work
        metrics[r, _M_STORED] = stored_energy(x, x_max, f_max, p)


@dataclass(frozen=True)
class ImpactResult:
    """A batch of 1-DoF drops; per-run arrays have the run as first axis. SI units.

    Peak, peak time and pulse width describe the first contact (until the probe first leaves the
    surface, or the whole run if it never does); later bounces are in the profiles only.
    ``decel_m_s2`` is the surface force over the mass (what an axial accelerometer reads, positive
    decelerating); ``pulse_width_s`` is the time it stays above 10 % of its peak around the peak
    (the 10 % points of shock-test practice, IEC 60068-2-27); ``rebound_speed_m_s`` the upward speed
    when the probe first leaves the surface (0 if it never does); ``soil_work_j`` the work done on
    the surface (quadrature of F dx); ``dissipated_j`` that work less the energy still stored.
    """

    time_s: np.ndarray
    decel_m_s2: np.ndarray
    penetration_m: np.ndarray
    velocity_m_s: np.ndarray
    mass_kg: np.ndarray
    speed_m_s: np.ndarray
    peak_decel_m_s2: np.ndarray
    peak_time_s: np.ndarray
    pulse_width_s: np.ndarray
    max_penetration_m: np.ndarray
    final_penetration_m: np.ndarray
    rebound_speed_m_s: np.ndarray
    soil_work_j: np.ndarray
    dissipated_j: np.ndarray
    kinetic_energy_lost_j: np.ndarray
    potential_energy_lost_j: np.ndarray


def as_param_matrix(params, gravity_m_s2: float = GRAVITY_M_S2) -> np.ndarray:
    """(N, N_PARAMS) float array from a SoilParams, a sequence of them, or raw arrays; gravity set."""
    if isinstance(params, SoilParams):
        params = [params]
    if isinstance(params, (list, tuple)) and params and isinstance(params[0], SoilParams):
        matrix = np.array([q.to_array(gravity_m_s2) for q in params])
    else:
        matrix = np.array(params, dtype=np.float64, ndmin=2).copy()
        if matrix.ndim != 2 or matrix.shape[1] != N_PARAMS:
            raise InputError("params", "shape", matrix.shape, f"(N, {N_PARAMS}) or SoilParams")
        matrix[:, GRAVITY] = gravity_m_s2
    return matrix


def simulate_impact(mass_kg, speed_m_s, params, gravity_m_s2: float = GRAVITY_M_S2, dt_s: float = 1e-5,
                    duration_s: float = 1.0, output_dt_s: float = 1e-4) -> ImpactResult:
    """Vertical drop onto the surface, from first contact at ``speed_m_s`` (downward) for ``duration_s``.

    ``params``, ``mass_kg`` and ``speed_m_s`` broadcast to N runs, all stepped in one compiled loop at
    ``dt_s``; profiles are kept every ``output_dt_s`` (10 kHz by default, the SSP ACC-E rate, FACTS
    §4), metrics come from every step.
    """
    matrix = as_param_matrix(params, gravity_m_s2)
    n_runs = np.broadcast_shapes((matrix.shape[0],), np.shape(mass_kg), np.shape(speed_m_s))
    if len(n_runs) != 1:
        raise InputError("simulate_impact()", "mass_kg/speed_m_s", np.shape(mass_kg), "scalars or 1-D arrays")
    matrix = np.ascontiguousarray(np.broadcast_to(matrix, n_runs + (N_PARAMS,)))
    mass = np.ascontiguousarray(np.broadcast_to(np.asarray(mass_kg, dtype=np.float64), n_runs))
    speed = np.ascontiguousarray(np.broadcast_to(np.asarray(speed_m_s, dtype=np.float64), n_runs))
    for key, value in (("mass_kg", mass), ("speed_m_s", speed)):
        if not np.all(np.isfinite(value)) or np.any(value <= 0.0):
            raise InputError("simulate_impact()", key, value, "finite and > 0")
    if not (dt_s > 0.0 and duration_s > dt_s and output_dt_s >= dt_s):
        raise InputError("simulate_impact()", "dt_s/duration_s/output_dt_s", (dt_s, duration_s, output_dt_s),
                         "0 < dt_s <= output_dt_s < duration_s")
    n_steps = int(round(duration_s / dt_s))
    stride = max(1, int(round(output_dt_s / dt_s)))
    n_out = n_steps // stride + 1
    out = [np.zeros((n_runs[0], n_out)) for _ in range(3)]
    metrics = np.zeros((n_runs[0], _N_METRICS))
    _simulate(matrix, mass, speed, float(gravity_m_s2), float(dt_s), n_steps, stride, *out, metrics)
    ke_lost = 0.5 * mass * (speed ** 2 - metrics[:, _M_VEND] ** 2)
    pe_lost = mass * gravity_m_s2 * metrics[:, _M_XEND]
    return ImpactResult(
        time_s=np.arange(n_out) * stride * dt_s, decel_m_s2=out[0], penetration_m=out[1], velocity_m_s=out[2],
        mass_kg=mass, speed_m_s=speed, peak_decel_m_s2=metrics[:, _M_PEAK], peak_time_s=metrics[:, _M_T_PEAK],
        pulse_width_s=metrics[:, _M_WIDTH], max_penetration_m=metrics[:, _M_XMAX],
        final_penetration_m=metrics[:, _M_XEND], rebound_speed_m_s=metrics[:, _M_REBOUND],
        soil_work_j=metrics[:, _M_WORK], dissipated_j=metrics[:, _M_WORK] - metrics[:, _M_STORED],
        kinetic_energy_lost_j=ke_lost, potential_energy_lost_j=pe_lost)
