"""Ablation of the heat shield (the one home of the rule).

dm/dt = −σ D v: the classical single-parameter ablation law in S1's σ form, with the drag force D [N]
and the airspeed v [m/s], so that σ [s²/m²] is the ablation coefficient. With D = −m dv/dt it integrates
to ln(m0/m) = σ (v0² − v²) / 2 for an all-drag deceleration (the first guess of the 3-DoF's calibration).
"""
from __future__ import annotations

import numba


@numba.njit(cache=True)
def ablation_rate_kg_s(sigma_s2_m2, drag_n, airspeed_m_s):
    """dm/dt [kg/s] of the ablating heat shield."""
    return -sigma_s2_m2 * drag_n * airspeed_m_s
