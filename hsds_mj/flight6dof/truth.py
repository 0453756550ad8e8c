"""Truth, bodies, loads and sensor-site frames of a 6-DoF mission, from its per-sample records (recorder.py
layout); the truth through the engines' one builder, :func:`hsds_mj.trajectory.truth.truth_table`."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..environment.frames import bodyfixed_to_latlonalt
from ..physics.kinematics import site_specific_force
from ..physics.quaternion import matrix_to_quat, quat_to_matrix
from ..surface.soil import PENETROMETER_SENSOR_MASS_KG
from ..trajectory.truth import inertial_states, truth_table
from . import callback as cb
from .events import SURFACE
from .model import LINES, SENSOR_SITES
from .recorder import C_CLEARANCE, C_CONTACT, C_F, C_MASS, C_O, C_PARKED, C_PHASE, C_QACC, C_QPOS, C_QVEL, C_R, C_T, C_UD, \
    FINE_COLUMNS, N_UD


def frames(mission) -> dict:
    """truth (contract columns), bodies, loads and sites DataFrames of a flown Mission."""
    rec = mission.recorder.array()
    env = mission.env
    t = rec[:, C_T]
    phase = rec[:, C_PHASE].astype(int)
    o = rec[:, C_O:C_O + 3]
    rwb = rec[:, C_R:C_R + 9].reshape(-1, 3, 3)
    qpos = rec[:, C_QPOS:C_QVEL]
    qvel = rec[:, C_QVEL:C_QACC]
    qacc = rec[:, C_QACC:C_UD]
    ud = rec[:, C_UD:C_UD + N_UD]
    t0 = mission.times.get("t0", math.nan)

    def to_bf(v_w):
        return np.einsum("nji,nj->ni", rwb, v_w)

    # DM centre of mass
    dm = mission.dm
    r_bf = to_bf(qpos[:, dm.qposadr:dm.qposadr + 3]) + o
    v_bf = to_bf(qvel[:, dm.dofadr:dm.dofadr + 3])
    _, _, h = bodyfixed_to_latlonalt(r_bf)
    r_q, v_q = inertial_states(env, t, r_bf, v_bf)
    rot_dm = quat_to_matrix(qpos[:, dm.qposadr + 3:dm.qposadr + 7])
    f_b = np.einsum("nji,nj->ni", rot_dm, rec[:, C_F:C_F + 3])     # specific force, DM axes
    up = r_bf / np.linalg.norm(r_bf, axis=1, keepdims=True)
    surface = phase == SURFACE
    truth = truth_table(env, t, t0, phase, r_bf, r_q, v_q, h, airspeed=ud[:, cb.U_AIRSPEED],
                        vertical_speed=np.sum(v_bf * up, axis=1), mach=np.where(surface, 0.0, ud[:, cb.U_MACH]),
                        dynamic_pressure=np.where(surface, 0.0, ud[:, cb.U_Q]), axial_accel=f_b[:, 0],
                        lateral_accel_y=f_b[:, 1], lateral_accel_z=f_b[:, 2], aoa_deg=np.degrees(ud[:, cb.U_AOA]),
                        spin_rpm=qvel[:, dm.dofadr + 3] * 30.0 / math.pi, wind_enu=env.winds.enu(h),
                        mass=rec[:, C_MASS], knudsen=ud[:, cb.U_KN], ground_speed=np.linalg.norm(v_bf, axis=1))

    # every body: Titan-fixed position and velocity, attitude relative to Titan-fixed axes, body rates
    rows = []
    for b in mission.bodies:
        p_bf = to_bf(qpos[:, b.qposadr:b.qposadr + 3]) + o
        vb = to_bf(qvel[:, b.dofadr:b.dofadr + 3])
        q_bf = matrix_to_quat(np.einsum("nji,njk->nik", rwb, quat_to_matrix(qpos[:, b.qposadr + 3:b.qposadr + 7])))
        w = qvel[:, b.dofadr + 3:b.dofadr + 6]
        rows.append(pd.DataFrame({
            "et_s": env.et0_s + t, "time_from_t0_s": t - t0, "body": b.name,
            "x_bodyfixed_m": p_bf[:, 0], "y_bodyfixed_m": p_bf[:, 1], "z_bodyfixed_m": p_bf[:, 2],
            "vx_bodyfixed_m_s": vb[:, 0], "vy_bodyfixed_m_s": vb[:, 1], "vz_bodyfixed_m_s": vb[:, 2],
            "qw": q_bf[:, 0], "qx": q_bf[:, 1], "qy": q_bf[:, 2], "qz": q_bf[:, 3],
            "wx_rad_s": w[:, 0], "wy_rad_s": w[:, 1], "wz_rad_s": w[:, 2],
            "parked": rec[:, C_PARKED + b.index].astype(bool)}))
    bodies = pd.concat(rows, ignore_index=True)

    loads = pd.DataFrame({"et_s": env.et0_s + t, "time_from_t0_s": t - t0})
    for j, (name, *_rest) in enumerate(LINES):
        loads[f"{name[2:]}_line_tension_n"] = ud[:, cb.U_TENSION + j]
    loads["contact_normal_n"] = rec[:, C_CONTACT]
    loads["contact_tangential_n"] = rec[:, C_CONTACT + 1]
    loads["soil_force_n"] = ud[:, cb.U_SOIL_F] * (rec[:, C_PHASE] == SURFACE) * (t < mission.crater_time())
    loads["penetration_m"] = -rec[:, C_CLEARANCE]
    loads["canopy_drag_pilot_n"] = ud[:, cb.U_DRAG]
    loads["canopy_drag_main_n"] = ud[:, cb.U_DRAG + 1]
    loads["canopy_drag_stab_n"] = ud[:, cb.U_DRAG + 2]

    # specific force at each sensor site, sensor axes = DM axes (physics/kinematics.py)
    sites = pd.DataFrame({"et_s": env.et0_s + t, "time_from_t0_s": t - t0})
    w = qvel[:, dm.dofadr + 3:dm.dofadr + 6]
    alpha = qacc[:, dm.dofadr + 3:dm.dofadr + 6]
    m = mission.m
    for name in SENSOR_SITES:
        s = m.site_pos[mission.fm.site_id[name]]
        f = site_specific_force(f_b, alpha, w, s)
        for k, ax in enumerate("xyz"):
            sites[f"{name}_f{ax}_m_s2"] = f[:, k]
    return {"truth": truth, "bodies": bodies, "loads": loads, "sites": sites,
            "peak_line_tension_n": dict(zip((n[0][2:] for n in LINES), ud[-1, cb.U_TENSION_MAX:].tolist()))}


def impact_frames(mission, sites: pd.DataFrame) -> dict:
    """The impact records of a landed mission (times from first contact, s):

    * ``impact`` (FlightResult.impact), every step (10 kHz at the default 0.1 ms) over the pulse window:
      ``decel_m_s2``, the specific force along the probe axis at the HASI piezo site (the 3-DoF frame's
      convention: the surface force over the mass, reading g at rest); ``penetration_m``, the foredome's
      lowest point below the undisturbed surface; ``penetrometer_force_n``, the SSP ACC-E transducer:
      the soil force on the tip less its 15 g sensor mass (FACTS §6) times the axial specific force there;
    * ``ssp_impact``: the same steps, ``acc_e_force_n`` and the SSP ACC-I axial specific force;
    * ``hasi_piezo_impact``: the piezo site's three axes at the record rate (>= 200 Hz) from -0.5 to
      +5.5 s, the HASI impact buffer (FACTS §6).
    """
    t_imp = mission.times.get("impact")
    if t_imp is None:
        return {}
    f = mission.fine_frame()
    c = {name: k for k, name in enumerate(FINE_COLUMNS)}
    keep = (f[:, 0] >= t_imp - 1e-9) & (f[:, 0] <= t_imp + mission.ts.pulse_window_s + 1e-9)
    f = f[keep]
    tau = f[:, 0] - t_imp
    acc_e = f[:, c["tip_force_n"]] - PENETROMETER_SENSOR_MASS_KG * f[:, c["ssp_tip_fx_m_s2"]]
    impact = pd.DataFrame({"time_from_impact_s": tau, "decel_m_s2": f[:, c["hasi_piezo_fx_m_s2"]],
                           "penetration_m": f[:, c["penetration_m"]], "penetrometer_force_n": acc_e})
    ssp = pd.DataFrame({"time_from_impact_s": tau, "acc_e_force_n": acc_e,
                        "acc_i_m_s2": f[:, c["ssp_acci_fx_m_s2"]]})
    t_rec = mission.recorder.array()[:, C_T] - t_imp
    i0 = max(int(np.searchsorted(t_rec, -0.5, side="right")) - 1, 0)
    i1 = int(np.searchsorted(t_rec, 5.5, side="left")) + 1
    win = np.zeros(len(t_rec), bool)
    win[i0:i1] = True                                   # the samples bracketing the buffer
    piezo = pd.DataFrame({"time_from_impact_s": t_rec[win]})
    for ax in "xyz":
        piezo[f"f{ax}_m_s2"] = sites[f"hasi_piezo_f{ax}_m_s2"].to_numpy()[win]
    return {"impact": impact, "ssp_impact": ssp, "hasi_piezo_impact": piezo}
