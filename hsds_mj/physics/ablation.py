"""Ablation of the heat shield (the one home of the rule).

dm/dt = −σ D v: the classical single-parameter ablation law in S1's σ form, with the drag force D [N]
and the airspeed v [m/s], so that σ [s²/m²] is the ablation coefficient. Written dm/m = −σ dW with
W = ∫ D v / m dt the drag work per unit mass [J/kg], it integrates exactly to ln(m0/m) = σ W.

The calibration (one rule for every engine): σ is set so that the scenario's ablation mass (S1: 9.7 kg)
is gone when the entry has done the drag work W by s0, σ = ln(m0 / (m0 − Δm)) / W. Each caller supplies
W: the 3-DoF from its flown entry (iterated, since W depends weakly on σ), the 6-DoF takes the 3-DoF's σ
(the upstream solution), the reconstruction from the measured arc; W = v0²/2 (an all-drag stop) is
the first guess.
"""
from __future__ import annotations

import math

import numba


@numba.njit(cache=True)
def ablation_rate_kg_s(sigma_s2_m2, drag_n, airspeed_m_s):
    """dm/dt [kg/s] of the ablating heat shield."""
    return -sigma_s2_m2 * drag_n * airspeed_m_s


def ablation_coefficient_s2_m2(mass_kg, lost_kg, drag_work_j_kg):
    """σ [s²/m²] with which a body of ``mass_kg`` loses ``lost_kg`` over the drag work ``drag_work_j_kg``
    per unit mass (module docstring)."""
    return math.log(mass_kg / (mass_kg - lost_kg)) / drag_work_j_kg
