"""Titan atmosphere models, all returned as an :class:`AtmosphereTable` (0-1600 km, 100 m grid).

Models (``ATMOSPHERE_MODELS``): ``hasi2005`` (measured, hasi2005.py) and the reconstructed engineering
models ``yelle1997-min``, ``yelle1997-rec``, ``yelle1997-max`` (yelle1997.py). Every table is in
hydrostatic balance, dP/dz = -rho GM/(R+z)^2, with the real-gas properties of gas.py, except where
``hasi2005`` flies the HASI entry table as measured (158-1380 km; see hasi2005.py).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .base import AtmosphereState, AtmosphereTable
from .gas import hydrostatic_pressure, table_from_pressure
from .hasi2005 import hasi2005_table
from .perturbations import perturbed_temperature
from .yelle1997 import yelle1997_table

ATMOSPHERE_MODELS = ("hasi2005", "yelle1997-min", "yelle1997-rec", "yelle1997-max")

#: Columns of atmosphere_dataframe, in order (the `hsds atmosphere` contract), then the extras.
DATAFRAME_COLUMNS = ("altitude_m", "pressure_pa", "temperature_k", "density_kg_m3", "speed_of_sound_m_s",
                     "molar_mass_kg_mol")
EXTRA_COLUMNS = ("gamma", "viscosity_pa_s", "mean_free_path_m", "x_ch4", "x_ar")

__all__ = ["ATMOSPHERE_MODELS", "AtmosphereState", "AtmosphereTable", "atmosphere_dataframe", "load_atmosphere"]


def _base(model: str) -> AtmosphereTable:
    if model == "hasi2005":
        return hasi2005_table()
    if model in ATMOSPHERE_MODELS:
        return yelle1997_table(model.removeprefix("yelle1997-"))
    raise ValueError(f"unknown atmosphere model {model!r}; allowed: {', '.join(ATMOSPHERE_MODELS)}")


def load_atmosphere(model: str, *, density_scale: float = 1.0, perturbation_sigma: float = 0.0,
                    perturbation_scale_m: float = 20e3, gravity_wave_amplitude_k: float = 0.0,
                    gravity_wave_wavelength_m: float = 5e3,
                    rng: np.random.Generator | None = None) -> AtmosphereTable:
    """The named model, optionally perturbed, in hydrostatic balance.

    density_scale multiplies P and rho together. perturbation_sigma (relative, dimensionless) and
    perturbation_scale_m set the AR(1) temperature noise; gravity_wave_amplitude_k (half the
    peak-to-peak, K) and gravity_wave_wavelength_m the gravity waves (perturbations.py). After
    perturbing T, the pressure takes the perturbation's hydrostatic response,
    P' = P hydro(T') / hydro(T) with hydro() integrated from the model's surface pressure: a balanced
    model stays balanced, and the measured hasi2005 entry pressures keep their own structure. ``rng`` is
    required when either perturbation is on."""
    base = _base(model)
    if not density_scale > 0.0:
        raise ValueError(f"density_scale must be > 0, got {density_scale!r}")
    if perturbation_sigma < 0.0 or gravity_wave_amplitude_k < 0.0:
        raise ValueError("perturbation_sigma and gravity_wave_amplitude_k must be >= 0, got "
                         f"{perturbation_sigma!r}, {gravity_wave_amplitude_k!r}")
    if not (perturbation_scale_m > 0.0 and gravity_wave_wavelength_m > 0.0):
        raise ValueError("perturbation_scale_m and gravity_wave_wavelength_m must be > 0, got "
                         f"{perturbation_scale_m!r}, {gravity_wave_wavelength_m!r}")
    perturbed = perturbation_sigma > 0.0 or gravity_wave_amplitude_k > 0.0
    if perturbed and not isinstance(rng, np.random.Generator):
        raise ValueError("load_atmosphere: rng (numpy.random.Generator) is required when "
                         "perturbation_sigma > 0 or gravity_wave_amplitude_k > 0")
    if not perturbed and density_scale == 1.0:
        return base
    table = base
    if perturbed:
        t, p = base.temperature_k, base.pressure_pa
        t_new = perturbed_temperature(base.altitude_m, t, sigma=perturbation_sigma, scale_m=perturbation_scale_m,
                                      wave_amplitude_k=gravity_wave_amplitude_k,
                                      wavelength_m=gravity_wave_wavelength_m, rng=rng)
        p = p * (hydrostatic_pressure(base.altitude_m, t_new, base.x_ch4, base.x_ar, p[0])
                 / hydrostatic_pressure(base.altitude_m, t, base.x_ch4, base.x_ar, p[0]))
        table = table_from_pressure(base.name, base.altitude_m, t_new, base.x_ch4, base.x_ar, p)
    if density_scale == 1.0:
        return table
    # P and rho scaled together (still in balance); Z, gamma and the sound speed keep their values
    return replace(table, pressure_pa=_frozen(table.pressure_pa * density_scale),
                   density_kg_m3=_frozen(table.density_kg_m3 * density_scale),
                   mean_free_path_m=_frozen(table.mean_free_path_m / density_scale))


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def atmosphere_dataframe(model: str, altitudes_m=None, **load_kwargs):
    """The model tabulated at ``altitudes_m`` [m] (default 0-1500 km every 1 km) as a pandas DataFrame:
    columns DATAFRAME_COLUMNS, then EXTRA_COLUMNS."""
    import pandas as pd
    z = np.arange(0.0, 1500e3 + 1.0, 1e3) if altitudes_m is None else np.asarray(altitudes_m, float)
    state = load_atmosphere(model, **load_kwargs).at(z)
    return pd.DataFrame({c: np.asarray(getattr(state, c)) for c in DATAFRAME_COLUMNS + EXTRA_COLUMNS})
