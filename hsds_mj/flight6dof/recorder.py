"""The records of a 6-DoF mission: one row per output sample (the layout below, read by truth.py into the
contract's truth through :mod:`hsds_mj.trajectory.truth`) and, through the impact, one row per step
(FINE_COLUMNS)."""
from __future__ import annotations

import numpy as np

from ..physics.kinematics import site_specific_force
from . import callback as cb
from .model import BODIES, FlightModel

NB = len(BODIES)
# record layout (Recorder.sample): time, phase, attached mass; anchor and axes of the frame; MuJoCo's qpos,
# qvel and qacc (a body's slices at its Body.qposadr and Body.dofadr); the callback's recorded userdata;
# the surface contact force on the DM (normal, tangential); the foredome's clearance; the DM's specific force
# (world axes); a parked flag per body
C_T, C_PHASE, C_MASS = 0, 1, 2
C_O = 3
C_R = 6
C_QPOS = 15
C_QVEL = C_QPOS + 7 * NB
C_QACC = C_QVEL + 6 * NB
C_UD = C_QACC + 6 * NB
N_UD = cb.N_UD_RECORD
C_CONTACT = C_UD + N_UD
C_CLEARANCE = C_CONTACT + 2
C_F = C_CLEARANCE + 1
C_PARKED = C_F + 3
N_REC = C_PARKED + NB

#: Columns of the per-step impact records (one row per step from fine_clearance_m to the end of the pulse
#: window): quantities of the step's start state (qacc and the surface-law diagnostics are computed there).
FINE_COLUMNS = ("time_s", "penetration_m", "soil_force_n", "tip_force_n", "hasi_piezo_fx_m_s2",
                "hasi_piezo_fy_m_s2", "hasi_piezo_fz_m_s2", "ssp_acci_fx_m_s2", "ssp_tip_fx_m_s2", "contact_normal_n")
FINE_PIEZO = 4


class Recorder:
    """``rows``: the sampled records (N_REC columns); ``fine``: the per-step impact records (FINE_COLUMNS)."""

    def __init__(self, fm: FlightModel):
        self.d = fm.data
        m = fm.model
        self._sites = tuple(m.site_pos[fm.site_id[name]] for name in ("hasi_piezo", "ssp_acci", "ssp_penetrometer"))
        self.rows: list[np.ndarray] = []
        self.fine: list[np.ndarray] = []

    def sample(self, phase, mass, frame, contact, clearance, f_world, parked):
        """Record the present state: ``phase``, attached ``mass`` [kg], the ``frame``, the surface ``contact``
        force (normal, tangential) [N], the foredome's ``clearance`` [m], the DM's specific force ``f_world``
        [m/s^2] and the ``parked`` body indices."""
        d = self.d
        self.rows.append(np.concatenate([[d.time, phase, mass], frame.o, frame.R.ravel(), d.qpos, d.qvel, d.qacc,
                                         d.userdata[:cb.N_UD_RECORD], contact, [clearance], f_world,
                                         [float(i in parked) for i in range(NB)]]))

    def fine_sample(self, t, penetration, soil_on, f_b, w, alpha, contact_normal):
        """Record one impact step: time, penetration, the surface law's forces (0 with the law off), the
        specific force at the HASI piezo (3 axes), SSP ACC-I and tip sites (axial) from the DM's specific
        force ``f_b``, rate ``w`` and angular acceleration ``alpha`` (DM axes), the contact normal force."""
        ud = self.d.userdata
        f_piezo, f_acci, f_tip = (site_specific_force(f_b, alpha, w, s) for s in self._sites)
        self.fine.append(np.array([t, penetration, ud[cb.U_SOIL_F] if soil_on else 0.0,
                                   ud[cb.U_TIP_F] if soil_on else 0.0, *f_piezo, f_acci[0], f_tip[0], contact_normal]))

    def array(self) -> np.ndarray:
        """The sampled records (rows: samples, columns: the layout above)."""
        return np.array(self.rows)

    def fine_frame(self) -> np.ndarray:
        """The per-step impact records (rows: steps, columns: FINE_COLUMNS)."""
        return np.array(self.fine).reshape(-1, len(FINE_COLUMNS))
