"""The one interface every atmosphere model returns: a fine altitude table with exact interpolation rules.

Every model (measured or parametric, perturbed or not) is reduced to an :class:`AtmosphereTable` on a
uniform altitude grid. Pressure and density interpolate log-linearly, the rest linearly (the lookup rule
of :mod:`hsds_mj.physics.tables`). The 3-DoF integrator and the MuJoCo callback both read the same
arrays through :mod:`hsds_mj.physics.air`, so they see the same air.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AtmosphereState:
    """Air at one or many altitudes (arrays broadcast like the altitude argument). SI units."""

    altitude_m: np.ndarray
    pressure_pa: np.ndarray
    temperature_k: np.ndarray
    density_kg_m3: np.ndarray
    molar_mass_kg_mol: np.ndarray
    gamma: np.ndarray
    speed_of_sound_m_s: np.ndarray
    viscosity_pa_s: np.ndarray
    mean_free_path_m: np.ndarray
    x_ch4: np.ndarray
    x_ar: np.ndarray

    @property
    def x_n2(self) -> np.ndarray:
        return 1.0 - self.x_ch4 - self.x_ar


#: Columns held by an AtmosphereTable, in order; the log-interpolated ones first.
LOG_COLUMNS = ("pressure_pa", "density_kg_m3", "mean_free_path_m")
LIN_COLUMNS = ("temperature_k", "molar_mass_kg_mol", "gamma", "speed_of_sound_m_s", "viscosity_pa_s",
               "x_ch4", "x_ar")


@dataclass(frozen=True)
class AtmosphereTable(AtmosphereState):
    """A model sampled on a uniform grid ``altitude_m`` (above the 2575 km sphere), 0 to >= 1500 km."""

    name: str = ""

    def at(self, altitude_m) -> AtmosphereState:
        """Interpolate every column at ``altitude_m`` (scalar or array). Above the table top the
        log columns continue with the scale height of the last interval; below 0 m they extrapolate
        the same way, so the probe never sees a discontinuity."""
        from ...physics.tables import uniform_interp_many   # compiled (numba): loaded at first use
        z = np.asarray(altitude_m, dtype=float)
        flat = np.ascontiguousarray(z.reshape(-1))
        z0, dz = float(self.altitude_m[0]), float(self.altitude_m[1] - self.altitude_m[0])
        out = {"altitude_m": z}
        for name in LOG_COLUMNS:
            out[name] = np.exp(uniform_interp_many(np.log(getattr(self, name)), z0, dz, flat, False)).reshape(z.shape)
        for name in LIN_COLUMNS:
            out[name] = uniform_interp_many(np.asarray(getattr(self, name), dtype=float), z0, dz, flat,
                                            True).reshape(z.shape)
        return AtmosphereState(**out)

    def columns(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in ("altitude_m",) + LOG_COLUMNS + LIN_COLUMNS}

