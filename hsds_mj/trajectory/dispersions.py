"""Dispersed scenarios drawn from a scenario's ``[uncertainty]`` section, each from its own child of a
SeedSequence, so that sample k is reproducible on its own (campaigns rely on this)."""
from __future__ import annotations

import numpy as np

from ..environment.frames import bodyfixed_to_relative, enu_matrix, relative_to_bodyfixed
from ..environment.rotation import eme2000_to_bodyfixed_matrix, eme2000_to_bodyfixed_matrix_rate
from ..environment.timescales import utc_to_et
from ..scenario import scenario_with
from ..scenario.schema import Scenario

_MASS_KEYS = ("mass_entry_kg", "mass_after_back_cover_kg", "mass_after_front_shield_kg",
              "mass_under_stabiliser_kg")


def perturb_entry(scenario: Scenario, delta: np.ndarray) -> dict:
    """Entry overrides for a 6-vector ``delta`` (m, m/s) in the covariance frame of the scenario."""
    e, u = scenario.entry, scenario.uncertainty
    r_bf, v_bf = relative_to_bodyfixed(e.latitude_deg, e.longitude_deg, e.altitude_m, e.speed_m_s,
                                       e.fpa_deg, e.azimuth_deg)
    if u.entry_covariance_frame == "enu":
        m = enu_matrix(e.latitude_deg, e.longitude_deg)
        r_bf, v_bf = r_bf + m.T @ delta[:3], v_bf + m.T @ delta[3:6]
    else:
        et = utc_to_et(e.epoch_utc)
        rot = eme2000_to_bodyfixed_matrix(et, e.rotation_model)
        rdot = eme2000_to_bodyfixed_matrix_rate(et, e.rotation_model)
        dr = rot @ delta[:3]
        r_bf, v_bf = r_bf + dr, v_bf + rot @ delta[3:6] + rdot @ (rot.T @ dr)
    lat, lon, alt, speed, fpa, az = (float(x) for x in bodyfixed_to_relative(r_bf, v_bf))
    return {"entry.latitude_deg": lat, "entry.longitude_deg": lon, "entry.altitude_m": alt,
            "entry.speed_m_s": speed, "entry.fpa_deg": fpa, "entry.azimuth_deg": az}


def draw_inputs(scenario: Scenario, seed: np.random.SeedSequence) -> dict:
    """One draw of every dispersed input, as dotted scenario overrides."""
    rng = np.random.default_rng(seed)
    u, v = scenario.uncertainty, scenario.vehicle
    out = {}
    if u.entry_covariance:
        cov = np.asarray(u.entry_covariance, dtype=float)[:6, :6]
        out.update(perturb_entry(scenario, rng.multivariate_normal(np.zeros(6), cov, method="eigh")))
    out["atmosphere.density_scale"] = scenario.atmosphere.density_scale * float(
        np.exp(u.atmosphere_density_sigma * rng.standard_normal()))
    if u.atmosphere_models:
        out["atmosphere.model"] = str(rng.choice(list(u.atmosphere_models)))
    out["winds.scale"] = scenario.winds.scale * (1.0 + u.wind_scale_sigma * rng.standard_normal())
    out["vehicle.aero_scale"] = v.aero_scale * (1.0 + u.aero_cd_sigma * rng.standard_normal())
    out["vehicle.chute_cd_scale"] = v.chute_cd_scale * (1.0 + u.chute_cd_sigma * rng.standard_normal())
    dm = u.mass_sigma_kg * rng.standard_normal()
    out.update({f"vehicle.{k}": getattr(v, k) + dm for k in _MASS_KEYS})
    if u.surface_presets:
        out["surface.preset"] = str(rng.choice(list(u.surface_presets)))
    out["scenario.master_seed"] = int(rng.integers(0, 2**63 - 1))
    # drawn last, so that adding it left every earlier draw of a sample as it was
    out["winds.surface_meridional_m_s"] = scenario.winds.surface_meridional_m_s + \
        u.surface_wind_sigma_m_s * float(rng.standard_normal())
    return out


def sample_seed(seed: np.random.SeedSequence, k: int) -> np.random.SeedSequence:
    """The k-th child of ``seed``, without spawning state: the same k always gives the same child."""
    return np.random.SeedSequence(seed.entropy, spawn_key=tuple(seed.spawn_key) + (k,))


def dispersed_scenario(scenario: Scenario, seed: np.random.SeedSequence, k: int):
    """(overrides, scenario) of sample k."""
    overrides = draw_inputs(scenario, sample_seed(seed, k))
    return overrides, scenario_with(scenario, **overrides)
