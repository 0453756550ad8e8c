"""Temperature perturbations of an atmosphere column: correlated random noise and gravity waves.

Both act on temperature only; the caller re-integrates pressure so the perturbed column stays in
hydrostatic balance.

* Random: a relative perturbation dT/T that is a stationary AR(1) (discrete Ornstein-Uhlenbeck) process
  in altitude, standard deviation ``sigma`` and correlation exp(-|dz| / scale_m).
* Gravity waves: A sin(2 pi z / lambda + phi) with a random phase phi. HASI saw waves of 3-8 km vertical
  wavelength and ~2 K peak-to-peak (A ~ 1 K), roughly constant from ~140 km down to ~60 km and none
  below 60 km (Young, Lorenz & Ferri 2014; ENV §6). The amplitude is therefore 0 below 60 km, rises over
  GW_TAPER_M with a raised cosine (so T stays continuous), and is kept constant above (up to the top).
"""
from __future__ import annotations

import numpy as np

#: Altitude [m] below which there are no gravity waves (ENV §6).
GW_FLOOR_M = 60e3
#: Width [m] of the raised-cosine onset above GW_FLOOR_M (modelling choice: keeps T continuous).
GW_TAPER_M = 5e3


def ar1_noise(n: int, step_m: float, scale_m: float, rng: np.random.Generator) -> np.ndarray:
    """n samples of a unit-variance stationary AR(1) process on a grid of step ``step_m``,
    correlation exp(-lag / scale_m)."""
    from scipy.signal import lfilter
    phi = np.exp(-step_m / scale_m)
    w = np.sqrt(1.0 - phi**2) * rng.standard_normal(n)
    w[0] /= np.sqrt(1.0 - phi**2)
    return lfilter([1.0], [1.0, -phi], w)


def gravity_wave_envelope(altitude_m) -> np.ndarray:
    """Relative gravity-wave amplitude, 0 below GW_FLOOR_M, 1 above GW_FLOOR_M + GW_TAPER_M."""
    s = np.clip((np.asarray(altitude_m, float) - GW_FLOOR_M) / GW_TAPER_M, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * s)


def perturbed_temperature(altitude_m, temperature_k, *, sigma: float, scale_m: float,
                          wave_amplitude_k: float, wavelength_m: float,
                          rng: np.random.Generator | None) -> np.ndarray:
    """T (1 + sigma n(z)) + A env(z) sin(2 pi z / lambda + phi) on a uniform grid ``altitude_m``.
    Draws the AR(1) noise first (if sigma > 0), then the phase (if A > 0)."""
    z = np.asarray(altitude_m, float)
    t = np.array(temperature_k, float)
    if sigma > 0.0:
        t *= 1.0 + sigma * ar1_noise(z.size, z[1] - z[0], scale_m, rng)
    if wave_amplitude_k > 0.0:
        phase = rng.uniform(0.0, 2.0 * np.pi)
        t += wave_amplitude_k * gravity_wave_envelope(z) * np.sin(2.0 * np.pi * z / wavelength_m + phase)
    return t
