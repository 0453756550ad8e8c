"""Analytic environments for the trajectory tests: an isothermal exponential atmosphere, still air."""
from types import SimpleNamespace

import numpy as np

from hsds_mj.environment.atmosphere.base import AtmosphereTable
from hsds_mj.scenario.schema import Scenario
from hsds_mj.environment.flight import FlightEnvironment
from hsds_mj.vehicle.aero import load_aero_database


def exponential_atmosphere(rho0_kg_m3=5.0, scale_height_m=40e3, sound_m_s=200.0, top_m=1600e3, dz_m=100.0):
    z = np.arange(0.0, top_m + dz_m, dz_m)
    rho = rho0_kg_m3 * np.exp(-z / scale_height_m)
    one = np.ones_like(z)
    return AtmosphereTable(name="exponential", altitude_m=z, pressure_pa=rho * 1e4, temperature_k=100 * one,
                           density_kg_m3=rho, molar_mass_kg_mol=0.028 * one, gamma=1.4 * one,
                           speed_of_sound_m_s=sound_m_s * one, viscosity_pa_s=6e-6 * one,
                           mean_free_path_m=1e-9 / rho, x_ch4=0 * one, x_ar=0 * one)


def still_air():
    z = np.array([0.0, 1600e3])
    return SimpleNamespace(altitude_m=z, east_m_s=0 * z, north_m_s=0 * z, up_m_s=0 * z)


def analytic_environment(atmosphere=None, omega_rad_s=0.0, constant_ca=None):
    aero = load_aero_database()
    if constant_ca is not None:
        from dataclasses import replace
        n = len(aero.aoa_grid_deg)
        aero = replace(aero, ca_fm=np.full(n, constant_ca), ca_cont=np.full(n, constant_ca),
                       ca_mach_factor=np.ones_like(aero.ca_mach_factor))
    return FlightEnvironment(et0_s=0.0, q_from_eme=np.eye(3), w0_rad=0.0, omega_rad_s=omega_rad_s,
                             atmosphere=atmosphere or exponential_atmosphere(), winds=still_air(),
                             aero=aero, terrain_height_m=0.0)


def default_scenario() -> Scenario:
    from hsds_mj.scenario import load_scenario
    return load_scenario()
