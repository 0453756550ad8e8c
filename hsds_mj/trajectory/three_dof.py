"""3-DoF point-mass entry and descent over a rotating Titan (the HSDS "DTAT" upstream solution).

State ``[x, y, z, vx, vy, vz, m]`` in the Titan-equatorial inertial frame of the interface epoch (see
:mod:`hsds_mj.trajectory.setup`), SI units. Forces: zonal gravity (J2, J3) and aerodynamic drag (and lift
at a trim angle of attack) relative to the air, which co-rotates with Titan plus the scenario's winds.
Integration: SciPy DOP853 (8th-order Dormand-Prince with dense output), one leg between every pair of
discontinuities of the vehicle model, with event location for peak deceleration, s0, 1 km and impact.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from ..constants import R_TITAN_M
from ..environment.frames import bodyfixed_to_latlonalt
from ..environment.gravity import gravity_accel_xyz
from ..errors import SimulationError
from ..scenario.schema import Scenario
from ..vehicle.configuration import DescentVehicle
from .result import EVENT_ORDER, PHASES, TRUTH_COLUMNS, FlightResult
from .setup import SKIP_OUT_MARGIN_M, FlightEnvironment, build_environment, entry_state_q, seed_streams, skip_out_error


class _Air:
    """Fast scalar lookups on the uniform atmosphere and wind tables (the tables' own interpolation
    rules: log-linear for density and mean free path, linear for the rest)."""

    def __init__(self, env: FlightEnvironment):
        atm, w = env.atmosphere, env.winds
        self.z0, self.dz = float(atm.altitude_m[0]), float(atm.altitude_m[1] - atm.altitude_m[0])
        self.n = len(atm.altitude_m)
        self.lrho = np.log(atm.density_kg_m3).tolist()
        self.llam = np.log(atm.mean_free_path_m).tolist()
        self.a = atm.speed_of_sound_m_s.tolist()
        self.wz0, self.wdz = float(w.altitude_m[0]), float(w.altitude_m[1] - w.altitude_m[0])
        self.wn = len(w.altitude_m)
        self.we, self.wnn, self.wu = w.east_m_s.tolist(), w.north_m_s.tolist(), w.up_m_s.tolist()

    @staticmethod
    def _cell(h, z0, dz, n):
        s = (h - z0) / dz
        i = min(max(int(math.floor(s)), 0), n - 2)
        return i, s - i

    def air(self, h):
        """(density, speed of sound, mean free path) at altitude h above the reference sphere."""
        i, f = self._cell(h, self.z0, self.dz, self.n)
        rho = math.exp(self.lrho[i] + f * (self.lrho[i + 1] - self.lrho[i]))
        lam = math.exp(self.llam[i] + f * (self.llam[i + 1] - self.llam[i]))
        fa = min(max(f, 0.0), 1.0)
        return rho, self.a[i] + fa * (self.a[i + 1] - self.a[i]), lam

    def wind(self, h):
        i, f = self._cell(h, self.wz0, self.wdz, self.wn)
        f = min(max(f, 0.0), 1.0)
        return (self.we[i] + f * (self.we[i + 1] - self.we[i]),
                self.wnn[i] + f * (self.wnn[i + 1] - self.wnn[i]),
                self.wu[i] + f * (self.wu[i + 1] - self.wu[i]))


@dataclass
class _Leg:
    phase: int
    t_start: float
    sol: object


class ThreeDof:
    """The equations of motion of one scenario. ``aero=False`` switches the atmosphere off and
    ``gravity`` replaces the field (analytic tests)."""

    def __init__(self, scenario: Scenario, env: FlightEnvironment, aero: bool = True, gravity=gravity_accel_xyz):
        self.sc, self.env, self.aero_on, self.gravity = scenario, env, aero, gravity
        self.vehicle = DescentVehicle(scenario.vehicle, scenario.events, env.aero)
        self.air = _Air(env)
        self.omega = env.omega_rad_s
        self.lref = env.aero.entry_length_m
        self.t0 = math.inf        # seconds after the interface, set when s0 is found
        self.sigma_abl = 0.0      # ablation coefficient [s^2/m^2], set from the entry state

    # --- forces ------------------------------------------------------------------------------
    def aero_state(self, t, y, phase):
        """Air-relative quantities and the aerodynamic acceleration at (t, y)."""
        x, yy, z, vx, vy, vz, m = y
        r = math.sqrt(x * x + yy * yy + z * z)
        h = r - R_TITAN_M
        rho, a_snd, lam = self.air.air(h)
        we, wn, wu = self.air.wind(h)
        ux, uy, uz = x / r, yy / r, z / r                 # up
        rho_xy = math.hypot(x, yy)
        ex, ey = -yy / rho_xy, x / rho_xy                 # east (z-component 0)
        nx, ny, nz = uy * 0.0 - uz * ey, uz * ex - ux * 0.0, ux * ey - uy * ex   # north = up x east
        ax_ = -self.omega * yy + we * ex + wn * nx + wu * ux
        ay_ = self.omega * x + we * ey + wn * ny + wu * uy
        az_ = wn * nz + wu * uz
        rx, ry, rz = vx - ax_, vy - ay_, vz - az_
        vrel = math.sqrt(rx * rx + ry * ry + rz * rz)
        mach = vrel / a_snd
        kn = lam / self.lref
        q = 0.5 * rho * vrel * vrel
        cda, cla = self.vehicle.areas(phase, t - self.t0, mach, kn) if self.aero_on else (0.0, 0.0)
        k = q / m / max(vrel, 1e-12)
        dx, dy, dz = -k * cda * rx, -k * cda * ry, -k * cda * rz
        if cla != 0.0:
            # lift perpendicular to the relative velocity, in the plane of it and local up, upward
            dot = (ux * rx + uy * ry + uz * rz) / vrel
            lx, ly, lz = ux - dot * rx / vrel, uy - dot * ry / vrel, uz - dot * rz / vrel
            ln = math.sqrt(lx * lx + ly * ly + lz * lz)
            kl = q * cla / m / ln
            dx, dy, dz = dx + kl * lx, dy + kl * ly, dz + kl * lz
        return dict(h=h, rho=rho, a=a_snd, lam=lam, vrel=vrel, mach=mach, kn=kn, q=q, cda=cda,
                    accel=(dx, dy, dz), wind=(we, wn, wu), up=(ux, uy, uz))

    def rhs(self, t, y, phase):
        s = self.aero_state(t, y, phase)
        gx, gy, gz = self.gravity(y[0], y[1], y[2])
        dx, dy, dz = s["accel"]
        dm = -self.sigma_abl * s["q"] * s["cda"] * s["vrel"] if phase == 0 else 0.0
        return [y[3], y[4], y[5], gx + dx, gy + dy, gz + dz, dm]

    def sensed_decel(self, t, y, phase):
        ax, ay, az = self.aero_state(t, y, phase)["accel"]
        return math.sqrt(ax * ax + ay * ay + az * az)

    def altitude(self, y):
        return math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2) - R_TITAN_M - self.env.terrain_height_m


def _solve(model: ThreeDof, phase, t_a, t_b, y, events=()):
    sim = model.sc.simulation
    atol = np.array([sim.atol_m] * 3 + [sim.atol_m * 1e-3] * 3 + [1e-9])
    sol = solve_ivp(model.rhs, (t_a, t_b), y, method="DOP853", rtol=sim.rtol, atol=atol, dense_output=True,
                    events=list(events), args=(phase,))
    if sol.status < 0 or not np.all(np.isfinite(sol.y[:, -1])):
        raise SimulationError(sol.t[-1], PHASES[phase][0], sol.message)
    return sol


def _event(fun, direction, terminal=True):
    fun.direction, fun.terminal = direction, terminal
    return fun


def entry_model(scenario: Scenario, env: FlightEnvironment, aero: bool = True, gravity=gravity_accel_xyz):
    """The model and its state vector at the interface, with the ablation coefficient set."""
    model = ThreeDof(scenario, env, aero, gravity)
    r0, v0 = entry_state_q(scenario, env)
    y = np.concatenate([r0, v0, [scenario.vehicle.mass_entry_kg]])
    # Ablation: dm/dt = -sigma D v (the classical law in S1's sigma form). First guess: sigma such that an
    # all-drag deceleration from the interface airspeed to rest loses ablation_mass_kg (S1: 9.7 kg);
    # fly_entry then refits it to the entry actually flown (the drag also absorbs the potential energy).
    m0 = scenario.vehicle.mass_entry_kg
    model.sigma_abl = 2.0 * math.log(m0 / (m0 - scenario.vehicle.ablation_mass_kg)) / \
        model.aero_state(0.0, y, 0)["vrel"] ** 2
    return model, y


def fly_entry(model: ThreeDof, y, ablation_rtol: float = 1e-4):
    """Integrate the entry configuration from the interface to s0; returns (solution, event times).
    The ablation coefficient is refitted (secant on log mass ratio, a few flights) until the mass lost
    by s0 equals the scenario's ablation_mass_kg within ``ablation_rtol``."""
    ev, sim, veh = model.sc.events, model.sc.simulation, model.sc.vehicle
    s0_ev = _event(lambda t, y_, p: model.sensed_decel(t, y_, p) - ev.s0_decel_threshold_m_s2, -1)
    crash = _event(lambda t, y_, p: model.altitude(y_), -1)
    ceiling = model.altitude(y) + SKIP_OUT_MARGIN_M
    skip = _event(lambda t, y_, p: model.altitude(y_) - ceiling, 1)
    target = math.log(veh.mass_entry_kg / (veh.mass_entry_kg - veh.ablation_mass_kg))
    for _ in range(6):
        sol = _solve(model, 0, 0.0, sim.max_duration_s, y, [s0_ev, crash, skip])
        if sol.t_events[2].size:
            raise skip_out_error(model.sc, float(sol.t_events[2][0]))
        got = math.log(y[6] / sol.y[6, -1])
        if sol.t_events[0].size == 0 or abs(got / target - 1.0) < ablation_rtol:
            break
        model.sigma_abl *= target / got
    if sol.t_events[0].size == 0:
        raise SimulationError(sol.t[-1], "entry", "no s0: the deceleration never fell below "
                              f"{ev.s0_decel_threshold_m_s2} m/s² after its peak before the surface")
    times = {"entry_interface": 0.0, "s0": float(sol.t_events[0][0])}
    # peak sensed deceleration: coarse scan of the dense output, then Brent refinement
    ts = np.linspace(0.0, times["s0"], 4001)
    dec = [model.sensed_decel(t, sol.sol(t), 0) for t in ts]
    i = int(np.argmax(dec))
    res = minimize_scalar(lambda t: -model.sensed_decel(t, sol.sol(t), 0),
                          bounds=(ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]), method="bounded",
                          options={"xatol": 1e-6})
    times["peak_deceleration"] = float(res.x)
    return sol, times


def integrate(scenario: Scenario, env: FlightEnvironment):
    """Fly the scenario from the interface to impact. Returns (model, legs, event times in s after the
    interface)."""
    ev, sim = scenario.events, scenario.simulation
    model, y = entry_model(scenario, env)
    sol, times = fly_entry(model, y)
    legs = [_Leg(0, 0.0, sol)]
    model.t0 = times["s0"] + ev.t0_delay_s
    times["t0"] = model.t0
    crash = _event(lambda t, y_, p: model.altitude(y_), -1)

    # the timer sequence after t0: one leg between consecutive discontinuities
    t0 = model.t0
    marks = [(0, times["s0"], t0)]
    seq = [(1, 0.0, ev.pilot_inflated_s), (1, ev.pilot_inflated_s, ev.back_cover_release_s),
           (2, ev.back_cover_release_s, ev.main_inflated_s), (2, ev.main_inflated_s, ev.front_shield_release_s),
           (3, ev.front_shield_release_s, ev.main_release_s), (4, ev.main_release_s, ev.stabiliser_inflated_s),
           (4, ev.stabiliser_inflated_s, sim.max_duration_s)]
    marks += [(p, t0 + a, t0 + b) for p, a, b in seq]
    y = sol.y[:, -1]
    armed = _event(lambda t, y_, p: model.altitude(y_) - ev.impact_mode_altitude_m, -1, terminal=False)
    for n, (phase, ta, tb) in enumerate(marks):
        evs = [armed, crash]
        s = _solve(model, phase, ta, tb, y, evs)
        legs.append(_Leg(phase, ta, s))
        if s.t_events[0].size and "impact_mode_armed" not in times:
            times["impact_mode_armed"] = float(s.t_events[0][0])
        if s.t_events[1].size:
            times["impact"] = float(s.t_events[1][0])
            if n < len(marks) - 1:
                raise SimulationError(times["impact"], PHASES[phase][0],
                                      "reached the surface before the stabiliser phase")
            break
        y = s.y[:, -1]
        if n + 1 < len(marks) and marks[n + 1][0] != phase:
            y = y.copy()
            fixed = model.vehicle.phase_mass_kg(marks[n + 1][0])
            if fixed is not None:
                y[6] = fixed
    else:
        raise SimulationError(marks[-1][2], "stabiliser", "no impact before simulation.max_duration_s")
    names = {"pilot_inflated": ev.pilot_inflated_s, "back_cover_release": ev.back_cover_release_s,
             "main_inflated": ev.main_inflated_s, "front_shield_release": ev.front_shield_release_s,
             "main_release": ev.main_release_s, "stabiliser_inflated": ev.stabiliser_inflated_s}
    times.update({k: t0 + v for k, v in names.items()})
    times["end"] = times["impact"] + ev.end_after_impact_s
    return model, legs, times


def output_times(times: dict, rate_hz: float, event_rate_hz: float, window_s: float = 60.0) -> np.ndarray:
    """The truth's sample times: ``rate_hz`` everywhere and ``event_rate_hz`` within ``window_s`` of
    every event, on grids anchored at the interface, plus the event epochs themselves."""
    end = times["end"]
    grid = [np.arange(0.0, end, 1.0 / rate_hz)]
    for t in times.values():
        a, b = max(0.0, t - window_s), min(end, t + window_s)
        grid.append(np.arange(math.ceil(a * event_rate_hz), math.floor(b * event_rate_hz) + 1) / event_rate_hz)
    grid.append(np.array(sorted(times.values())))
    return np.unique(np.round(np.concatenate(grid), 9))


def _state_at(legs, t):
    """Phase and state at t from the dense outputs (the last leg that starts at or before t)."""
    for leg in reversed(legs):
        if t >= leg.t_start - 1e-12:
            return leg.phase, leg.sol.sol(min(t, leg.sol.t[-1]))
    return legs[0].phase, legs[0].sol.sol(t)


def tabulate(model: ThreeDof, legs, times: dict, et_grid_s=None) -> pd.DataFrame:
    """The truth table (:data:`TRUTH_COLUMNS`) at the output times."""
    env, sc = model.env, model.sc
    ts = output_times(times, sc.simulation.output_rate_hz, sc.simulation.event_output_rate_hz) \
        if et_grid_s is None else np.asarray(et_grid_s)
    t_imp = times.get("impact", math.inf)
    _, y_imp = _state_at(legs, t_imp) if t_imp < math.inf else (None, None)
    if y_imp is not None:
        r_imp_bf = env.bodyfixed_from_q(t_imp) @ y_imp[:3]
    rows = []
    for t in ts:
        if t > t_imp:
            r_q = env.bodyfixed_from_q(t).T @ r_imp_bf
            v_q = np.cross([0.0, 0.0, model.omega], r_q)
            y = np.concatenate([r_q, v_q, [y_imp[6]]])
            phase = 5
        else:
            phase, y = _state_at(legs, t)
        s = model.aero_state(t, y, phase)
        acc = math.sqrt(sum(c * c for c in s["accel"])) if phase < 5 else 0.0
        vert = float(np.dot(y[3:6], s["up"]))
        ground = math.hypot(math.hypot(y[3] + model.omega * y[1], y[4] - model.omega * y[0]), y[5])
        rows.append((t, phase, *y, s["h"], s["vrel"], vert, s["mach"] if phase < 5 else 0.0,
                     s["q"] if phase < 5 else 0.0, acc, *s["wind"], s["kn"], ground))
    a = np.array([r[:1] + r[2:] for r in rows], dtype=float)
    t, y, h = a[:, 0], a[:, 1:8], a[:, 8]
    phase = np.array([r[1] for r in rows])
    r_bf = np.einsum("nij,nj->ni", env.bodyfixed_from_q(t), y[:, :3])
    lat, lon, _ = bodyfixed_to_latlonalt(r_bf)
    r_eme, v_eme = y[:, :3] @ env.q_from_eme, y[:, 3:6] @ env.q_from_eme
    st = env.atmosphere.at(h)
    t0 = times.get("t0", math.nan)
    df = pd.DataFrame({
        "et_s": env.et0_s + t, "time_from_t0_s": t - t0, "phase": [PHASES[p][0] for p in phase],
        "altitude_m": h - env.terrain_height_m, "latitude_deg": lat, "longitude_deg": lon,
        "x_eme2000_m": r_eme[:, 0], "y_eme2000_m": r_eme[:, 1], "z_eme2000_m": r_eme[:, 2],
        "vx_eme2000_m_s": v_eme[:, 0], "vy_eme2000_m_s": v_eme[:, 1], "vz_eme2000_m_s": v_eme[:, 2],
        "airspeed_m_s": a[:, 9], "vertical_speed_m_s": a[:, 10], "mach": a[:, 11],
        "dynamic_pressure_pa": a[:, 12], "axial_accel_m_s2": a[:, 13],
        "aoa_deg": np.where(phase <= 1, sc.vehicle.trim_aoa_deg, 0.0),
        "spin_rate_rpm": np.where(phase < 5, sc.entry.spin_rpm, 0.0),
        "lateral_accel_y_m_s2": 0.0, "lateral_accel_z_m_s2": 0.0,
        "pressure_pa": st.pressure_pa, "temperature_k": st.temperature_k, "density_kg_m3": st.density_kg_m3,
        "speed_of_sound_m_s": st.speed_of_sound_m_s, "molar_mass_kg_mol": st.molar_mass_kg_mol,
        "x_ch4": st.x_ch4, "x_ar": st.x_ar, "wind_east_m_s": a[:, 14], "wind_north_m_s": a[:, 15],
        "wind_up_m_s": a[:, 16], "terrain_height_m": env.terrain_height_m, "mass_kg": y[:, 6],
        "knudsen": a[:, 17], "ground_speed_m_s": a[:, 18],
    })
    return df[list(TRUTH_COLUMNS)]


def event_table(times: dict, truth: pd.DataFrame, env: FlightEnvironment) -> pd.DataFrame:
    """events.csv: each event with its ET, time from t0 and altitude above the local surface."""
    t_rel = truth["et_s"].to_numpy() - env.et0_s
    rows = []
    for name in EVENT_ORDER:
        if name in times:
            t = times[name]
            alt = float(np.interp(t, t_rel, truth["altitude_m"].to_numpy()))
            rows.append((name, env.et0_s + t, t - times["t0"], alt))
    return pd.DataFrame(rows, columns=["event", "et_s", "time_from_t0_s", "altitude_m"])


def summarise(truth: pd.DataFrame, events: pd.DataFrame, dof: int, wall_time_s: float, steps: int,
              impact: dict | None = None) -> dict:
    """The contract's summary.json keys from a truth table and its events."""
    ev = dict(zip(events["event"], events["et_s"]))
    alt = dict(zip(events["event"], events["altitude_m"]))
    pre = truth[(truth["et_s"] <= ev["impact"]) & (truth["phase"] != "surface")]   # the flight up to touchdown
    i_pk = int(np.argmin(np.abs(truth["et_s"].to_numpy() - ev["peak_deceleration"])))
    t0_row = truth.iloc[int(np.argmin(np.abs(truth["et_s"].to_numpy() - ev["t0"])))]
    imp = pre.iloc[-1]
    lon0, lon1 = float(t0_row["longitude_deg"]), float(imp["longitude_deg"])
    dlon = (lon1 - lon0 + 180.0) % 360.0 - 180.0
    lat_mid = math.radians(0.5 * (float(t0_row["latitude_deg"]) + float(imp["latitude_deg"])))
    impact = impact or {}
    return {
        "t0_after_interface_s": ev["t0"] - ev["entry_interface"],
        "t0_altitude_m": alt["t0"],
        "peak_axial_decel_m_s2": float(truth["axial_accel_m_s2"].iloc[i_pk]),
        "peak_axial_decel_altitude_m": float(truth["altitude_m"].iloc[i_pk]),
        "descent_duration_s": ev["impact"] - ev["t0"],
        "impact_speed_m_s": impact.get("impact_speed_m_s", float(imp["ground_speed_m_s"])),
        "impact_peak_decel_m_s2": impact.get("impact_peak_decel_m_s2"),
        "penetration_m": impact.get("penetration_m"),
        "landing_latitude_deg": float(imp["latitude_deg"]),
        "landing_longitude_deg": float(imp["longitude_deg"]),
        "zonal_drift_km": math.radians(dlon) * R_TITAN_M * math.cos(lat_mid) / 1e3,
        "dof": dof, "wall_time_s": wall_time_s, "steps": int(steps),
    }


def simulate_3dof(scenario: Scenario, env: FlightEnvironment | None = None) -> FlightResult:
    """Fly ``scenario`` in 3-DoF from the interface to the surface. Deterministic for a scenario."""
    start = time.perf_counter()
    env = env or build_environment(scenario, seed_streams(scenario.info.master_seed))
    model, legs, times = integrate(scenario, env)
    truth = tabulate(model, legs, times)
    events = event_table(times, truth, env)
    steps = sum(len(leg.sol.t) - 1 for leg in legs)
    summary = summarise(truth, events, 3, time.perf_counter() - start, steps)
    return FlightResult(truth=truth, events=events, summary=summary,
                        extra={"nfev": sum(leg.sol.nfev for leg in legs)})
