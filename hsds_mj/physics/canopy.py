"""Canopy drag: inflation, the forebody's wake, oscillation (the one home of the rule; both engines call it).

Drag area of a canopy of steady free-stream drag coefficient ``cd0`` on its nominal area ``S0``::

    CdA = cd0 * S0 * inflation(t) * f_M(M) * wake(CdA_fore, x, D0) * cos^2(theta_osc)

* ``inflation``: the area grows as (t / t_inf)^n over the inflation time, then an opening overshoot of
  the drag area (a Gaussian of width ``overshoot_width_s`` on full inflation) peaks at the opening-load
  factor (aero database ``[canopy]``; E, FACTS §9).
* ``f_M``: the disk-gap-band Mach factor of the aero database (looked up by the caller).
* ``wake``: the canopy flies in the turbulent far wake of the body ahead of it (the entry configuration,
  then the descent module), where the dynamic pressure is lower than the free stream's. Axisymmetric
  far wake (Schlichting & Gersten, *Boundary-Layer Theory*, 8th ed., 2000, §22.7 [R]): half-width
  ``b = c_b (CdA_fore x)^(1/3)`` at a distance ``x`` behind the body, Gaussian defect
  ``u(r) = u_s exp(-ln2 r^2 / b^2)`` whose centre value ``u_s / U = ln2 CdA_fore / (2 pi b^2)`` carries
  the forebody's momentum deficit exactly (linearised). The canopy sees the disk-averaged ``(1 - u/U)^2``
  over its radius ``R``. ``c_b`` = 0.57 is Schlichting's spreading coefficient [R]; the law is a
  far-wake one (x of many forebody diameters: 8 for the main and stabiliser, 2 for the pilot, where it is
  only indicative). E as a whole: a few % (main, stabiliser after the shield) to ~10 % of drag, within
  the 5-15 % forebody-wake losses quoted for trailing canopies (Knacke, *Parachute Recovery Systems
  Design Manual*, 1992, ch. 5 [R]).
* ``cos^2(theta_osc)``: the mean loss of a canopy swinging or gliding at an RMS angle ``theta_osc`` to
  the flow (tangential force lost with the axial component; E, stable DGB canopies swing by < 10 deg,
  Knacke ch. 5 [R]).
* Added mass: the air a canopy carries along, ``k rho (pi/12) D0^3 f^1.5`` (the air in a hemisphere of
  the nominal diameter times the aero database's ``added_mass_coefficient`` k, E: order-one values are
  typical of inflated canopies; the enclosed volume grows as the inflated area ``f`` to the 3/2).
* Not modelled: Reynolds-number dependence (no significant one is reported for DGB canopies over the
  1e5-1e7 of this descent) and breathing (no public amplitude for Huygens' canopies).
"""
from __future__ import annotations

import math

import numba

LN2 = math.log(2.0)


@numba.njit(cache=True)
def inflation_fraction(t_since_deploy_s, t_inflation_s, opening_load_factor, area_growth_exponent,
                       overshoot_width_s):
    """Drag area of a canopy over its steady drag area, ``t_since_deploy_s`` after it starts to deploy."""
    if t_since_deploy_s <= 0.0:
        return 0.0
    growth = min(t_since_deploy_s / t_inflation_s, 1.0) ** area_growth_exponent
    x = (t_since_deploy_s - t_inflation_s) / overshoot_width_s
    return growth + (opening_load_factor - 1.0) * math.exp(-x * x)


@numba.njit(cache=True)
def wake_factor(forebody_cda_m2, trailing_distance_m, canopy_area_m2, spread_coefficient):
    """Mean dynamic pressure over the canopy's disk in the forebody's far wake, over the free stream's
    (module docstring); 1 without a forebody or a spread."""
    if forebody_cda_m2 <= 0.0 or trailing_distance_m <= 0.0 or spread_coefficient <= 0.0:
        return 1.0
    b2 = (spread_coefficient * (forebody_cda_m2 * trailing_distance_m) ** (1.0 / 3.0)) ** 2
    s = LN2 * forebody_cda_m2 / (2.0 * math.pi * b2)
    k = LN2 * canopy_area_m2 / (math.pi * b2)          # ln2 R^2 / b^2
    return 1.0 - 2.0 * s * (1.0 - math.exp(-k)) / k + s * s * (1.0 - math.exp(-2.0 * k)) / (2.0 * k)


@numba.njit(cache=True)
def canopy_drag_area_m2(cd0, area_m2, inflation, mach_factor, wake, oscillation_rad):
    """CdA [m^2] of a canopy (module docstring): every factor as computed by its kernel."""
    c = math.cos(oscillation_rad)
    return cd0 * area_m2 * inflation * mach_factor * wake * c * c


@numba.njit(cache=True)
def canopy_added_mass_kg(coefficient, density_kg_m3, diameter_m, inflation):
    """Added (air) mass [kg] of a canopy of nominal diameter ``diameter_m`` at the inflated-area fraction
    ``inflation`` (clipped to [0, 1]: the opening overshoot adds drag, not enclosed air)."""
    f = min(max(inflation, 0.0), 1.0)
    return coefficient * density_kg_m3 * math.pi / 12.0 * diameter_m ** 3 * f ** 1.5
