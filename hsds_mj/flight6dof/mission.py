"""The mission in MuJoCo: phase machine, deployments, jettisons, event logic, timestep by phase, guards.

The run advances in chunks (one output sample each: 20 Hz in entry and near events, 100 Hz while the
timestep is 1 ms, 1 kHz through the impact, 1 Hz otherwise) of ``mj_step(nstep=n)`` with the timestep
stretched so that chunk ends fall on the output grid and on the timer events. After each chunk: MuJoCo
warning counters and finiteness are checked (SimulationError), the state is recorded, events fire,
released bodies far away are parked, masses (ablation, canopy added mass) are updated, and the local
frame is re-centred under the probe.

Frame (docs/flight6dof.md): Titan-fixed, axes east-north-up at an anchor point re-centred to the probe
every ``recentre_m``; coordinates stay within a few km of the origin (float32-safe for rendering), the
co-rotating atmosphere is at rest, and the surface is a static plane. The callback adds Coriolis and
centrifugal forces; the gyroscopic effect of Titan's rotation on the bodies' attitude (Omega/omega ~ 6e-6)
is neglected.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ..constants import GM_TITAN_M3_S2, R_TITAN_M
from ..environment.gravity import gravity_accel_xyz
from ..environment.frames import bodyfixed_to_latlonalt, enu_matrix
from ..errors import SimulationError
from ..scenario.schema import Scenario
from ..trajectory.result import PHASES
from ..environment.flight import (SKIP_OUT_MARGIN_M, FlightEnvironment, build_environment, entry_state_q, seed_streams,
                               skip_out_error)
from . import callback as cb
from .model import BODIES, COVER, DM, MAIN, N_RIM, PILOT, SHIELD, STAB, FlightModel, Params

PHASE_NAMES = tuple(p[0] for p in PHASES)


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
ENTRY, PILOT_PHASE, MAIN_PHASE, MAIN_NO_SHIELD, STABILISER, SURFACE = range(6)
#: Columns of Mission.fine_rec (one row per step from fine_clearance_m to the end of the pulse window).
FINE_COLUMNS = ("time_s", "penetration_m", "soil_force_n", "tip_force_n", "hasi_piezo_fx_m_s2",
                "hasi_piezo_fy_m_s2", "hasi_piezo_fz_m_s2", "ssp_acci_fx_m_s2", "ssp_tip_fx_m_s2", "contact_normal_n")
FINE_PIEZO = 4


@dataclass(frozen=True)
class Timesteps:
    """Timestep by phase [s] (DESIGN: ~5 ms entry and main descent, 1 ms around deployments, >= 20 ms under
    the stabiliser, 0.2-0.5 ms impact; 0.1 ms through the impact second here, so that the SSP's 10 kHz
    record, FACTS §6, is sampled step by step) and output spacing [s]; ``scale`` multiplies every timestep."""

    entry_s: float = 5.0e-3
    deploy_s: float = 1.0e-3
    main_s: float = 5.0e-3
    stabiliser_s: float = 20.0e-3
    approach_s: float = 0.5e-3          # below impact_altitude_m
    impact_s: float = 1.0e-4            # from fine_clearance_m above the surface to pulse_window_s after contact
    surface_s: float = 2.0e-3
    deploy_window_s: float = 40.0        # 1 ms from t0 for this long (covers the shield release at +32.5 s)
    release_window_s: float = 10.0       # 1 ms from the main release for this long
    impact_altitude_m: float = 30.0      # approach timestep below this altitude of the DM CoM
    fine_clearance_m: float = 0.3        # impact timestep (and per-step impact records) below this clearance
    pulse_window_s: float = 1.0          # ... until this long after first contact (SSP ~1 s record, FACTS §6)
    scale: float = 1.0
    sample_s: float = 1.0                # contract: >= 1 Hz
    event_sample_s: float = 0.05         # contract: >= 20 Hz within 60 s of events
    fine_sample_s: float = 0.01          # while dt <= 1 ms
    impact_sample_s: float = 1.0e-3      # through the impact pulse
    buffer_sample_s: float = 2.5e-3      # below impact_altitude_m and to buffer_end_s after contact: HASI
    buffer_end_s: float = 5.5            # piezo impact buffer, 200 Hz from -0.5 to +5.5 s (FACTS §6)
    event_window_s: float = 60.0
    dense_altitude_m: float = 1500.0     # below this, 20 Hz (1 km arming and impact within 60 s)


@dataclass(frozen=True)
class Chunk:
    """One output interval: from ``t`` to ``t_stop`` [s] in ``n`` steps (``fine``: single recorded steps),
    ending on timer event ``name`` when ``t_stop`` reaches ``t_timer``."""

    t: float
    t_stop: float
    n: int
    fine: bool
    t_timer: float
    name: str | None


class Mission:
    """One 6-DoF flight. ``run()`` flies the default mission; tests use ``configure``/``place_train`` and
    ``run_until`` for single phases started from a given state. Creating one installs the compiled
    passive callback, which MuJoCo holds process-wide: ``simulate_6dof`` removes it when done; direct
    users call ``mujoco.set_mjcb_passive(None)`` before stepping other models."""

    def __init__(self, scenario: Scenario, env: FlightEnvironment | None = None, params: Params = Params(),
                 timesteps: Timesteps = Timesteps(), recentre_m: float = 1000.0):
        self.sc, self.params, self.ts, self.recentre_m = scenario, params, timesteps, recentre_m
        self.env = env or build_environment(scenario, seed_streams(scenario.info.master_seed))
        self.fm = FlightModel(scenario, self.env, params)
        self.m, self.d = self.fm.model, self.fm.data
        mujoco.set_mjcb_passive(cb.mjcb_passive.ctypes)
        self.phase = ENTRY
        self.times: dict[str, float] = {}
        self.timers = True
        self.attached = {DM, SHIELD, COVER, PILOT, MAIN, STAB}
        self.parked: set[int] = set()
        self.steps = 0
        self.rec: list[np.ndarray] = []
        self.peak = (0.0, 0.0)                   # (decel, time) of the largest sensed deceleration so far
        self._prev = None                        # (time, decel) of the previous sample
        self._first_contact = math.inf
        self._warn0 = self.d.warning.number.copy()
        self.sigma_abl = 0.0
        self.t0 = math.inf
        self._h0 = math.inf                       # interface altitude (set by begin): the skip-out check
        self.ground_set = False
        self.impact_speed = self.penetration = None
        self.plane = None                        # undisturbed surface: (point, upward normal), world
        self.crater = None                       # after the hand-off: dict(center, depth_m, radius_m, time_s)
        self.fine_rec: list[np.ndarray] = []     # per-step impact records (FINE_COLUMNS)
        self._anchor(*self._entry_anchor())

    # --- frame --------------------------------------------------------------------------------
    def _entry_anchor(self):
        r_q, v_q = entry_state_q(self.sc, self.env)
        mq = self.env.bodyfixed_from_q(0.0)
        r_bf = mq @ r_q
        v_bf = mq @ v_q - np.cross([0.0, 0.0, self.env.omega_rad_s], r_bf)
        return r_bf, v_bf

    def _anchor(self, o_bf, v_bf=None):
        """Set the anchor (and, at the start, the entry state of the whole stowed train)."""
        lat, lon, _ = bodyfixed_to_latlonalt(o_bf)
        self.o = np.asarray(o_bf, float).copy()
        self.R = enu_matrix(lat, lon)
        t = self.fm.table
        t[cb.H_ORIGIN:cb.H_ORIGIN + 3] = self.o
        t[cb.H_RWB:cb.H_RWB + 9] = self.R.ravel()
        if v_bf is not None:
            v_w = self.R @ v_bf
            h = np.linalg.norm(o_bf) - R_TITAN_M
            v_rel = v_w - self.wind_world(h, o_bf)
            self.set_train(np.zeros(3), v_w, self.entry_attitude(v_rel, self.sc.entry.aoa_deg),
                           np.array([self.sc.entry.spin_rpm * math.pi / 30.0, 0.0, 0.0]))

    def wind_world(self, h_m, r_bf):
        e, n, u = self.env.winds.enu(h_m)
        lat, lon, _ = bodyfixed_to_latlonalt(r_bf)
        return self.R @ (enu_matrix(lat, lon).T @ np.array([float(e), float(n), float(u)]))

    @staticmethod
    def entry_attitude(v_rel_w, aoa_deg):
        """Body axes (columns, world) with the nose (-x) on the airspeed vector tilted by ``aoa_deg`` in the
        vertical plane."""
        vhat = v_rel_w / np.linalg.norm(v_rel_w)
        x = -vhat
        axis = np.cross(vhat, [0.0, 0.0, 1.0])
        if np.linalg.norm(axis) < 1e-9:
            axis = np.array([1.0, 0.0, 0.0])
        axis /= np.linalg.norm(axis)
        a = math.radians(aoa_deg)
        x = x * math.cos(a) + np.cross(axis, x) * math.sin(a) + axis * np.dot(axis, x) * (1 - math.cos(a))
        y = np.cross(axis, x)
        y /= np.linalg.norm(y)
        return np.column_stack([x, y, np.cross(x, y)])

    def set_train(self, p_dm, v_dm, rot_dm, w_local):
        """Place every body rigidly with the DM (stowed offsets), moving with it."""
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, rot_dm.ravel())
        w_w = rot_dm @ w_local
        for i, name in enumerate(BODIES):
            s = rot_dm @ self.fm.stowed_pos_of(name)
            self.d.qpos[7 * i:7 * i + 3] = p_dm + s
            self.d.qpos[7 * i + 3:7 * i + 7] = q
            self.d.qvel[6 * i:6 * i + 3] = v_dm + np.cross(w_w, s)
            self.d.qvel[6 * i + 3:6 * i + 6] = w_local
        mujoco.mj_forward(self.m, self.d)

    def recentre(self):
        """Move the anchor under the DM: a constant rigid change of the Titan-fixed frame."""
        o_old, r_old = self.o.copy(), self.R.copy()
        self._anchor(r_old.T @ self.d.qpos[0:3] + o_old)
        rel = self.R @ r_old.T
        qrel = np.empty(4)
        mujoco.mju_mat2Quat(qrel, rel.ravel())
        shift = self.R @ (o_old - self.o)
        for i in range(len(BODIES)):
            self.d.qpos[7 * i:7 * i + 3] = rel @ self.d.qpos[7 * i:7 * i + 3] + shift
            qb = self.d.qpos[7 * i + 3:7 * i + 7].copy()
            mujoco.mju_mulQuat(self.d.qpos[7 * i + 3:7 * i + 7], qrel, qb)
            self.d.qvel[6 * i:6 * i + 3] = rel @ self.d.qvel[6 * i:6 * i + 3]
        for g in [self.fm.ground_mocap] + self.fm.rim_mocap:
            self.d.mocap_pos[g] = rel @ self.d.mocap_pos[g] + shift
            qg = self.d.mocap_quat[g].copy()
            mujoco.mju_mulQuat(self.d.mocap_quat[g], qrel, qg)
        if self.plane is not None:
            self._set_plane(rel @ self.plane[0] + shift, rel @ self.plane[1])
        mujoco.mj_forward(self.m, self.d)

    # --- state helpers ------------------------------------------------------------------------
    def r_bf(self, i=DM):
        return self.R.T @ self.d.qpos[7 * i:7 * i + 3] + self.o

    def altitude(self, i=DM):
        """Height of body i's CoM above the local terrain [m]."""
        return float(np.linalg.norm(self.r_bf(i)) - R_TITAN_M - self.env.terrain_height_m)

    def rot(self, i=DM):
        r = np.empty(9)
        mujoco.mju_quat2Mat(r, self.d.qpos[7 * i + 3:7 * i + 7])
        return r.reshape(3, 3)

    def specific_force_world(self):
        """Specific force at the DM CoM (inertial acceleration minus gravitation), world axes [m/s^2]."""
        rb = self.r_bf()
        g_w = self.R @ np.array(gravity_accel_xyz(rb[0], rb[1], rb[2]))
        om = self.env.omega_rad_s * self.R[:, 2]
        rc = self.R @ rb
        v = self.d.qvel[0:3]
        return self.d.qacc[0:3] + 2.0 * _cross(om, v) + _cross(om, _cross(om, rc)) - g_w

    # --- configuration changes ----------------------------------------------------------------
    def _kick(self, i, speed, carriers):
        """Eject body i along the DM's +x at ``speed`` relative, with the reaction on ``carriers``."""
        xw = self.rot(DM)[:, 0]
        mi = self.fm.physical_mass(i)
        mc = sum(self.fm.physical_mass(j) for j in carriers)
        self.d.qvel[6 * i:6 * i + 3] += speed * xw * mc / (mc + mi)
        for j in carriers:
            self.d.qvel[6 * j:6 * j + 3] -= speed * xw * mi / (mc + mi)

    def _deploy(self, i, t, speed, carriers):
        t_tab = self.fm.table
        b = self.fm.body(i)
        self.d.eq_active[self.fm.eq_id[("w_pilot", "w_main", "w_stab")[i - PILOT]]] = 0
        t_tab[b + cb.B_AERO_ON] = 1.0
        t_tab[b + cb.B_T_DEPLOY] = t
        mass = self.fm.physical_mass(i)
        self.fm.set_mass(i, mass, 0.0, self.fm.deployed_inertia[BODIES[i]])
        t_tab[b + cb.B_ANG_DAMP] = self.fm.deployed_inertia[BODIES[i]][1] / self.params.canopy_damping_time_s
        self.fm.commit()
        self._kick(i, speed, carriers)

    def _release(self, i):
        """Free a stowed rigid part: weld off, own aerodynamics on."""
        self.d.eq_active[self.fm.eq_id[{SHIELD: "w_shield", COVER: "w_cover"}[i]]] = 0
        self.fm.table[self.fm.body(i) + cb.B_AERO_ON] = 1.0
        inertia = self.m.body_inertia[self.fm.body_id[BODIES[i]]]
        self.fm.table[self.fm.body(i) + cb.B_ANG_DAMP] = inertia[1] / self.params.canopy_damping_time_s
        self.attached.discard(i)

    def _update_entry_ref(self):
        """Aero reference of the DM while the shield is on: the CoM of the bodies still welded to it."""
        welded = [j for j in (DM, SHIELD, STAB, MAIN, COVER, PILOT) if j in self.attached and
                  (j == DM or self.d.eq_active[self.fm.eq_id[("", "w_shield", "w_cover", "w_pilot", "w_main",
                                                              "w_stab")[j]]])]
        ms = [self.fm.physical_mass(j) for j in welded]
        cm = sum(mj * self.fm.stowed_pos_of(BODIES[j]) for mj, j in zip(ms, welded)) / sum(ms)
        self.fm.table[cb.H_ENTRY_REF:cb.H_ENTRY_REF + 3] = cm

    def fire(self, name, t):
        """Apply the configuration change of timer event ``name`` at time t [s after the interface]."""
        p, v = self.params, self.sc.vehicle
        self.times[name] = t
        if name == "t0":
            self._deploy(PILOT, t, p.mortar_speed_m_s, [DM, SHIELD, COVER, MAIN, STAB])
            self.phase = PILOT_PHASE
        elif name == "back_cover_release":
            self._release(COVER)
            self.attached.discard(PILOT)
            self._deploy(MAIN, t, p.main_extraction_m_s, [DM, SHIELD, STAB])
            self.fm.set_mass(SHIELD, v.mass_after_back_cover_kg - v.mass_after_front_shield_kg)
            self._update_entry_ref()
            self.phase = MAIN_PHASE
        elif name == "front_shield_release":
            self._release(SHIELD)
            self.fm.table[cb.H_ENTRY_MODE] = 0.0
            self.fm.table[cb.H_VANE_ON] = 1.0
            self.phase = MAIN_NO_SHIELD
        elif name == "main_release":
            self.fm.release_line(1)
            self.attached.discard(MAIN)
            self._deploy(STAB, t, p.stab_extraction_m_s, [DM])
            self.phase = STABILISER

    def configure(self, phase: int, t_s: float):
        """Put the train in the configuration of ``phase`` at time ``t_s``, every canopy of it long inflated,
        and switch the timers off (single-phase runs)."""
        order = ("t0", "back_cover_release", "front_shield_release", "main_release")
        for name in order[:phase]:
            self.fire(name, t_s - 1.0e4)
        if phase >= MAIN_NO_SHIELD:
            for i in (SHIELD, COVER, PILOT) + ((MAIN,) if phase >= STABILISER else ()):
                self.park(i)
        self.timers = False
        self.d.time = t_s
        self.t0 = -math.inf

    def place_train(self, altitude_m: float, speed_m_s: float, tilt_deg: float = 0.0, spin_rpm: float = 0.0,
                    drift_m_s: tuple = (0.0, 0.0), tilt_azimuth_deg: float = 90.0):
        """DM at ``altitude_m`` above the anchor, falling at ``speed_m_s`` and drifting at ``drift_m_s``
        (east, north), its axis leaning ``tilt_deg`` from the vertical toward the compass azimuth
        ``tilt_azimuth_deg`` (from north through east; 90: east), the deployed canopy of the phase straight
        above it on its taut line."""
        o = self.o / np.linalg.norm(self.o) * (R_TITAN_M + self.env.terrain_height_m + altitude_m)
        self._anchor(o)
        rot = np.eye(3)[:, [2, 0, 1]]       # DM x up, y east, z north
        a, psi = math.radians(tilt_deg), math.radians(tilt_azimuth_deg)
        k = np.array([-math.cos(psi), math.sin(psi), 0.0])      # up x lean direction: turns up toward it
        kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        rot = (np.eye(3) + math.sin(a) * kx + (1.0 - math.cos(a)) * kx @ kx) @ rot
        v = np.array([drift_m_s[0], drift_m_s[1], -speed_m_s])
        self.set_train(np.zeros(3), v, rot, np.array([spin_rpm * math.pi / 30.0, 0.0, 0.0]))
        canopy = MAIN if self.phase < STABILISER else STAB
        j = 1 if canopy == MAIN else 2
        _, _, length = self.fm.line_constants(j)
        top = rot @ self.fm.model.site_pos[self.fm.site_id["dm_riser"]]
        self.d.qpos[7 * canopy:7 * canopy + 3] = top + np.array([0.0, 0.0, length])
        self.d.qvel[6 * canopy:6 * canopy + 6] = np.concatenate([v, np.zeros(3)])
        mujoco.mj_forward(self.m, self.d)

    def park(self, i):
        """Freeze a released body: no forces, no motion (it no longer interacts with the probe)."""
        self.fm.table[self.fm.body(i) + cb.B_ACTIVE] = 0.0
        self.d.qvel[6 * i:6 * i + 6] = 0.0
        self.parked.add(i)
        self.attached.discard(i)
        if i == COVER or i == PILOT:
            self.fm.release_line(0)
            for j in (COVER, PILOT):
                if j not in self.parked:
                    self.park(j)

    def _park_far(self):
        p = self.d.qpos[0:3]
        for i in (SHIELD, COVER, PILOT, MAIN):
            if i in self.parked or i in self.attached:
                continue
            if np.linalg.norm(self.d.qpos[7 * i:7 * i + 3] - p) > self.params.park_distance_m:
                self.park(i)

    def _added_mass(self):
        """Canopy added mass from the local density and inflation (inertia only)."""
        v, c = self.sc.vehicle, self.params.canopy_added_mass_coef
        for i, j, dia in ((PILOT, 0, v.pilot_diameter_m), (MAIN, 1, v.main_diameter_m),
                          (STAB, 2, v.stabiliser_diameter_m)):
            if i in self.parked or self.fm.table[self.fm.body(i) + cb.B_AERO_ON] == 0.0:
                continue
            rho = float(self.d.userdata[cb.U_RHO])      # at the DM, 10-25 m below (E: < 0.1 %)
            frac = max(self.d.userdata[cb.U_INFL + j], 0.0)
            ma = c * rho * 4.0 / 3.0 * math.pi * (0.5 * dia) ** 3 * min(frac, 1.0) ** 1.5
            m_phys = self.fm.physical_mass(i)
            if abs(ma - self.fm.table[self.fm.body(i) + cb.B_ADDED]) > 1.0e-3 * (m_phys + ma):
                self.fm.set_mass(i, m_phys, ma, self.fm.deployed_inertia[BODIES[i]])

    # --- stepping -----------------------------------------------------------------------------
    def dt_nominal(self, t):
        ts, t0 = self.ts, self.t0
        if self.phase == SURFACE:
            dt = ts.impact_s if t < self._first_contact + ts.pulse_window_s else ts.surface_s
        elif self.ground_set and self.dome_clearance() < ts.fine_clearance_m:
            dt = ts.impact_s
        elif self.ground_set and self.altitude() < ts.impact_altitude_m:
            dt = ts.approach_s
        elif t0 <= t < t0 + ts.deploy_window_s:
            dt = ts.deploy_s
        elif self.phase == STABILISER:
            tr = self.times.get("main_release", -math.inf)
            dt = ts.deploy_s if t < tr + ts.release_window_s else ts.stabiliser_s
        elif self.phase == ENTRY:
            dt = ts.entry_s
        else:
            tr = self.t0 + self.sc.events.main_release_s
            dt = ts.deploy_s if tr - 0.5 <= t < tr else ts.main_s
        return dt * ts.scale

    def sample_spacing(self, t, dt):
        ts = self.ts
        if self.phase == SURFACE and t < self._first_contact + ts.pulse_window_s:
            return ts.impact_sample_s
        if self.phase == SURFACE and t < self._first_contact + ts.buffer_end_s or \
                self.phase != SURFACE and self.ground_set and self.altitude() < ts.impact_altitude_m:
            return ts.buffer_sample_s
        if dt <= ts.deploy_s * ts.scale:
            return ts.fine_sample_s
        if self.phase == ENTRY or self.altitude() < ts.dense_altitude_m:
            return ts.event_sample_s
        if any(abs(t - te) < ts.event_window_s for te in self._known_events(t)):
            return ts.event_sample_s
        return ts.sample_s

    def _known_events(self, t):
        ev = self.sc.events
        known = list(self.times.values())
        if self.t0 < math.inf:
            known += [self.t0 + s for s in (ev.main_release_s, ev.stabiliser_inflated_s)]
        return known

    def _next_timer(self, t):
        if not self.timers or self.t0 == math.inf:
            return math.inf, None
        ev = self.sc.events
        for name, off in (("t0", 0.0), ("pilot_inflated", ev.pilot_inflated_s),
                          ("back_cover_release", ev.back_cover_release_s), ("main_inflated", ev.main_inflated_s),
                          ("front_shield_release", ev.front_shield_release_s), ("main_release", ev.main_release_s),
                          ("stabiliser_inflated", ev.stabiliser_inflated_s)):
            if name not in self.times:
                return self.t0 + off, name
        return math.inf, None

    def chunk(self, t_end=math.inf):
        """Advance one output interval (stopping on timers and ``t_end``), then check and record."""
        c = self.plan_chunk(t_end)
        self.step_chunk(c)
        self.finish_chunk(c)

    def begin(self):
        """What ``run`` does before its first chunk: the entry references kept, the interface recorded."""
        self._r0_bf = self.r_bf()
        self._h0 = self.altitude()
        self._v0 = float(np.linalg.norm(self.d.qvel[0:3] - self.wind_world(self.altitude(), self.r_bf())))
        self.times["entry_interface"] = 0.0
        self._rec_alt_prev, self._rec_apex_prev, self._v_prev = self.altitude(), math.inf, self.d.qvel[0:3].copy()
        self.record(self.specific_force_world())

    def begin_drop(self):
        """What a single-phase drop does before its first chunk (after place_train and place_ground): the
        contact-detection references taken from the placed state."""
        self._rec_alt_prev, self._rec_apex_prev, self._v_prev = self.altitude(), self.dome_clearance(), \
            self.d.qvel[0:3].copy()

    def chunk_end(self) -> float | None:
        """The ``t_end`` of ``run``'s next chunk (``end`` once known, else max_duration_s), None once the
        flight is over; SimulationError at max_duration_s without an impact."""
        if "end" in self.times:
            return self.times["end"] if self.d.time < self.times["end"] - 1e-9 else None
        if self.d.time >= self.sc.simulation.max_duration_s - 1e-9:
            raise SimulationError(self.d.time, PHASE_NAMES[self.phase], "no impact before max_duration_s")
        return self.sc.simulation.max_duration_s

    def conclude(self) -> Mission:
        """What ``run`` does after its last chunk."""
        self.times["peak_deceleration"] = self.peak[1]
        return self

    def plan_chunk(self, t_end=math.inf) -> Chunk:
        """The next output interval (stopping on timers and ``t_end``); sets the timestep that steps it."""
        t = self.d.time
        dt = self.dt_nominal(t)
        spacing = self.sample_spacing(t, dt)
        t_next = (math.floor(t / spacing + 1e-9) + 1) * spacing
        t_timer, name = self._next_timer(t)
        t_stop = min(t_next, t_timer, t_end)
        n = max(1, math.ceil((t_stop - t) / dt - 1e-9))
        self.m.opt.timestep = (t_stop - t) / n
        fine = self.ground_set and dt <= self.ts.impact_s * self.ts.scale * (1.0 + 1e-9)
        return Chunk(t, t_stop, n, fine, t_timer, name)

    def step_chunk(self, c: Chunk):
        """The MuJoCo steps of chunk ``c`` (single recorded steps through the impact). Touches only this
        mission's model and data, so missions may step at the same time on different threads."""
        if c.fine:
            self._fine_steps(c.n)
        else:
            mujoco.mj_step(self.m, self.d, nstep=c.n)

    def finish_chunk(self, c: Chunk):
        """After the steps of chunk ``c``: guards, timer events, event logic and the record."""
        self.d.time = c.t_stop
        self.steps += c.n
        self.guard()
        mujoco.mj_forward(self.m, self.d)
        if c.name is not None and c.t_stop >= c.t_timer:
            self.fire(c.name, c.t_stop)
        self.after_chunk(c.t, c.t_stop)

    def _fine_steps(self, n):
        """``n`` single steps, each recorded (FINE_COLUMNS, quantities of the step's start state: qacc and
        the surface-law diagnostics are computed there), with the hand-off checked after each."""
        ud = self.d.userdata
        s_piezo = self.m.site_pos[self.fm.site_id["hasi_piezo"]]
        s_acci = self.m.site_pos[self.fm.site_id["ssp_acci"]]
        s_tip = self.m.site_pos[self.fm.site_id["ssp_penetrometer"]]
        rb = self.r_bf()
        g_w = self.R @ np.array(gravity_accel_xyz(rb[0], rb[1], rb[2]))
        om = self.env.omega_rad_s * self.R[:, 2]
        centrifugal = _cross(om, _cross(om, self.R @ rb))
        for _ in range(n):
            t, pen = self.d.time, -self.dome_clearance()
            soil_on = self.fm.table[cb.H_SOIL_ON] != 0.0
            mujoco.mj_step(self.m, self.d)
            rot = self.rot(DM)
            f_b = rot.T @ (self.d.qacc[0:3] + 2.0 * _cross(om, self.d.qvel[0:3]) + centrifugal - g_w)
            w, alpha = self.d.qvel[3:6], self.d.qacc[3:6]
            f_piezo, f_acci, f_tip = (f_b + _cross(alpha, s) + _cross(w, _cross(w, s)) for s in (s_piezo, s_acci, s_tip))
            self.fine_rec.append(np.array([t, pen, ud[cb.U_SOIL_F] if soil_on else 0.0, ud[cb.U_TIP_F] if soil_on else 0.0,
                                           *f_piezo, f_acci[0], f_tip[0], self.contact_force()[0]]))
            if soil_on:
                self._check_handoff()

    def _check_handoff(self):
        """End of the pulse: the surface law lets go (force back to 0 while rising) or the probe turns down
        again still in contact. Liquids never hand off. Then MuJoCo contacts take over (``hand_off``)."""
        ud = self.d.userdata
        if self.fm.soil.kind == "liquid" or ud[cb.U_XMAX] <= 0.0:
            return
        rising = ud[cb.U_SOIL_V] < 0.0
        if rising:
            self._rose = True
        if (ud[cb.U_SOIL_F] <= 0.0 and rising) or (getattr(self, "_rose", False) and not rising):
            self.hand_off()

    def hand_off(self):
        """Keep the crater and give the surface to MuJoCo contacts: the ground plane lowered to the crater
        floor (the foredome's lowest point now), and the rim: 16 boxes, tops on the undisturbed surface,
        inner edges tangent to the rim circle of the foredome's imprint: the cap's, a = sqrt(2 R d - d^2),
        or the DM radius r once the cap is buried (d > R - sqrt(R^2 - r^2): clay, a heavy probe), the
        collision hull's side wall then standing in the hole. Friction is the preset's (model.py)."""
        p0, n = self.plane
        depth = max(-self.dome_clearance(), 0.0)
        c = self.d.qpos[0:3] + self.rot(DM)[:, 0] * self.fm.dome_center_x
        centre = c - np.dot(c - p0, n) * n                  # on the undisturbed surface
        r_nose = self.fm.soil.nose_radius_m
        radius = min(math.sqrt(max(2.0 * r_nose * depth - depth * depth, 0.0)), self.fm.soil.body_radius_m)
        rot = self.surface_axes(n)
        g = self.fm.ground_mocap
        self.d.mocap_pos[g] = centre - depth * n
        mujoco.mju_mat2Quat(self.d.mocap_quat[g], rot.ravel())
        half = self.m.geom_size[self.fm.rim_geom[0]]
        for k, body in enumerate(self.fm.rim_mocap):
            phi = 2.0 * math.pi * k / N_RIM
            u = math.cos(phi) * rot[:, 0] + math.sin(phi) * rot[:, 1]
            self.d.mocap_pos[body] = centre + (radius + half[0]) * u - half[2] * n
            mujoco.mju_mat2Quat(self.d.mocap_quat[body], np.column_stack([u, np.cross(n, u), n]).ravel())
        for geom in self.fm.surface_geoms:
            # the broad phase filters on the per-body OR of the geoms' bits, set at compile time
            self.m.geom_conaffinity[geom] = self.m.body_conaffinity[self.m.geom_bodyid[geom]] = 1
        self.fm.table[cb.H_SOIL_ON] = 0.0
        self.crater = {"center": centre, "depth_m": depth, "radius_m": radius, "time_s": float(self.d.time),
                       "rebound_m_s": max(float(np.dot(self.d.qvel[0:3], n)), 0.0)}
        mujoco.mj_forward(self.m, self.d)

    def guard(self):
        w = self.d.warning.number
        if np.any(w > self._warn0):
            names = [mujoco.mjtWarning(k).name for k in np.nonzero(w > self._warn0)[0]]
            raise SimulationError(self.d.time, PHASE_NAMES[self.phase], f"MuJoCo warning {', '.join(names)}")
        if not (np.all(np.isfinite(self.d.qpos)) and np.all(np.isfinite(self.d.qvel))):
            raise SimulationError(self.d.time, PHASE_NAMES[self.phase], "non-finite state")

    def after_chunk(self, t_prev, t):
        """Event detection, ablation, parking, added mass, ground placement, re-centring, recording."""
        f = self.specific_force_world()
        decel = float(np.linalg.norm(f))
        ev = self.sc.events
        if self.phase == ENTRY and self.timers:
            if decel > self.peak[0]:
                self.peak = (decel, t)
            self._ablate(t - t_prev)
            if (self.t0 == math.inf and self.peak[0] > ev.s0_decel_threshold_m_s2 and self._prev is not None
                    and decel < ev.s0_decel_threshold_m_s2 <= self._prev[1]):
                tp, dp = self._prev
                s0 = tp + (dp - ev.s0_decel_threshold_m_s2) / (dp - decel) * (t - tp)
                self.times["s0"] = s0
                self.t0 = s0 + ev.t0_delay_s
        self._prev = (t, decel)
        if self.phase == ENTRY and self.t0 == math.inf and self.altitude() > self._h0 + SKIP_OUT_MARGIN_M:
            raise skip_out_error(self.sc, t)
        if self.phase >= MAIN_PHASE:
            self._park_far()
        self._added_mass()
        h = self.altitude()
        if self.phase == STABILISER and h < ev.impact_mode_altitude_m and "impact_mode_armed" not in self.times \
                and self.timers:
            hp = self._rec_alt_prev
            self.times["impact_mode_armed"] = t_prev + (hp - ev.impact_mode_altitude_m) / (hp - h) * (t - t_prev)
        if self.phase == STABILISER and h < ev.impact_mode_altitude_m and self.timers and \
                self.dome_clearance() > self.ts.fine_clearance_m:
            self.place_ground()
        apex = self.dome_clearance()
        if self.phase != SURFACE and self.ground_set and apex <= 0.0:
            ap = self._rec_apex_prev
            self._first_contact = t_prev + ap / (ap - apex) * (t - t_prev) if ap > apex else t
            self.times["impact"] = self._first_contact
            self.impact_speed = float(np.linalg.norm(self._v_prev))
            self.phase = SURFACE
            self.times["end"] = self._first_contact + ev.end_after_impact_s
        if self.phase == SURFACE and self.crater is None and self.fm.soil.kind != "liquid" and \
                t >= self._first_contact + self.ts.pulse_window_s:
            self.hand_off()
        if self.phase == SURFACE:
            self.penetration = float(self.d.userdata[cb.U_XMAX])
            if STAB in self.attached and self.altitude(STAB) <= 0.0:
                # the stabiliser canopy has come down on the surface: it lies there, its line slack
                self.fm.release_line(2)
                self.park(STAB)
        self._rec_alt_prev, self._rec_apex_prev, self._v_prev = h, apex, self.d.qvel[0:3].copy()
        self.fm.commit()
        self.record(f)
        if np.linalg.norm(self.d.qpos[0:3]) > self.recentre_m and self.phase != SURFACE:
            self.recentre()

    def _ablate(self, dt):
        """Entry ablation from the front shield, dm/dt = -sigma D v (the 3-DoF law, S1's sigma form):
        m = m0 exp(-sigma W) with W the drag work per unit mass, sigma such that the scenario's
        ablation_mass_kg is gone when W reaches W_ref = v0^2/2 + GM (1/r_ref - 1/r0), r_ref at
        ``Params.ablation_ref_altitude_m`` (E: T0 near 160 km, FACTS §3b), i.e. by about s0."""
        m0, dm = self.fm.mass.entry, self.sc.vehicle.ablation_mass_kg
        if self.sigma_abl == 0.0:
            r0 = float(np.linalg.norm(self._r0_bf))
            r_ref = R_TITAN_M + self.params.ablation_ref_altitude_m
            w_ref = 0.5 * self._v0 ** 2 + GM_TITAN_M3_S2 * (1.0 / r_ref - 1.0 / r0)
            self.sigma_abl = math.log(m0 / (m0 - dm)) / w_ref
            self.work = 0.0
        m_now = sum(self.fm.physical_mass(i) for i in range(len(BODIES)))
        drag = float(np.linalg.norm(self.d.userdata[cb.U_FAERO_B:cb.U_FAERO_B + 3]))
        self.work += drag / m_now * float(self.d.userdata[cb.U_AIRSPEED]) * dt
        lost = m0 * (1.0 - math.exp(-self.sigma_abl * self.work))
        self.fm.set_mass(SHIELD, self.fm.mass.shield_entry - lost)

    def fine_frame(self):
        """The per-step impact records as an array (rows: steps, columns: FINE_COLUMNS)."""
        return np.array(self.fine_rec).reshape(-1, len(FINE_COLUMNS))

    def first_pulse_peak(self):
        """Largest axial specific force at the HASI piezo site from first contact to the hand-off [m/s^2]."""
        f = self.fine_frame()
        first = f[(f[:, 0] >= self._first_contact) & (f[:, 0] < self.crater_time())]
        return float(np.max(first[:, FINE_PIEZO])) if len(first) else None

    def crater_time(self):
        """When MuJoCo contacts took over [s] (inf before)."""
        return math.inf if self.crater is None else self.crater["time_s"]

    @staticmethod
    def surface_axes(n):
        """Columns: horizontal east-like and north-like unit vectors and the normal ``n`` (world axes)."""
        e = np.cross([0.0, 1.0, 0.0], n) if abs(n[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], n)
        e /= np.linalg.norm(e)
        return np.column_stack([e, np.cross(n, e), n])

    def _set_plane(self, point, normal):
        self.plane = (np.asarray(point, float).copy(), np.asarray(normal, float).copy())
        self.fm.table[cb.H_PLANE:cb.H_PLANE + 3] = self.plane[0]
        self.fm.table[cb.H_PLANE + 3:cb.H_PLANE + 6] = self.plane[1]

    def place_ground(self):
        """The undisturbed surface: the plane tangent to the terrain sphere under the DM, where the surface
        law of the scenario's preset acts (callback) until the pulse ends; the MuJoCo ground plane waits
        there, not collidable, for the hand-off."""
        rb = self.r_bf()
        up_bf = rb / np.linalg.norm(rb)
        p_bf = up_bf * (R_TITAN_M + self.env.terrain_height_m)
        n = self.R @ up_bf
        self._set_plane(self.R @ (p_bf - self.o), n)
        g = self.fm.ground_mocap
        self.d.mocap_pos[g] = self.plane[0]
        mujoco.mju_mat2Quat(self.d.mocap_quat[g], self.surface_axes(n).ravel())
        self.d.userdata[cb.U_XMAX:cb.U_TIP_XMAX + 1] = 0.0
        self.fm.table[cb.H_SOIL_ON] = 1.0
        self.ground_set = True
        mujoco.mj_forward(self.m, self.d)

    def dome_clearance(self):
        """Height of the foredome's lowest point above the undisturbed surface [m] (inf before the plane
        is placed; negative: penetration)."""
        if not self.ground_set:
            return math.inf
        p0, n = self.plane
        return self.fm.clearance(float(np.dot(self.d.qpos[0:3] - p0, n)), float(np.dot(self.rot(DM)[:, 0], n)))

    def contact_force(self):
        """(normal, tangential) MuJoCo contact force of the surface (ground, crater rim) on the DM [N]."""
        fn = ft = 0.0
        f6 = np.empty(6)
        for k in range(self.d.ncon):
            c = self.d.contact[k]
            if self.fm.dm_contact_geom in (c.geom1, c.geom2) and (c.geom1 in self.fm.surface_geoms
                                                                 or c.geom2 in self.fm.surface_geoms):
                mujoco.mj_contactForce(self.m, self.d, k, f6)
                fn += f6[0]
                ft += math.hypot(f6[1], f6[2])
        return fn, ft

    def record(self, f_world):
        mass = sum(self.fm.physical_mass(i) for i in self.attached)
        row = np.concatenate([[self.d.time, self.phase, mass], self.o, self.R.ravel(), self.d.qpos, self.d.qvel,
                              self.d.qacc, self.d.userdata[:cb.N_UD_RECORD],
                              self.contact_force(), [self.dome_clearance()], f_world,
                              [float(i in self.parked) for i in range(len(BODIES))]])
        self.rec.append(row)

    def run_until(self, t_end, stop=None):
        """Chunk until ``t_end`` [s after the interface] or until ``stop(self)`` is true."""
        while self.d.time < t_end - 1e-9:
            self.chunk(t_end)
            if stop is not None and stop(self):
                break

    def run(self, progress=None):
        """Fly from the interface to ``end``; ``progress(t_s)`` is called every 600 s of flight if given."""
        self.begin()
        last = 0.0
        while (t_end := self.chunk_end()) is not None:
            self.chunk(t_end)
            if progress is not None and self.d.time - last > 600.0:
                last = self.d.time
                progress(last)
        return self.conclude()
