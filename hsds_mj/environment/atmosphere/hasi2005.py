"""``hasi2005``: the atmosphere Huygens measured (HASI temperature, GCMS methane), in hydrostatic balance.

Sources (shipped tables in ``hsds_mj/data/titan``, see its README): HASI L4 descent profile (0-146.5 km,
250 m) and entry profile (158-1380 km, 1 km), Fulchignoni et al. 2005, Nature 438, 785; GCMS methane
(0-146.5 km, 500 m), Niemann et al. 2005, Nature 438, 779.

* Temperature: the descent table below 146.5 km, the entry table from 158 km to 1380 km, linear across
  the 146.5-158 km gap. Source points on the 100 m grid (every descent level at a multiple of 500 m,
  every entry level) are reproduced exactly; the descent levels at 250 m offsets enter through the
  linear interpolation.
* Above 1380 km (a documented extension, no data): isothermal at the mean of the top 20 km of the entry
  table (1360-1380 km), 177.8 K.
* CH4: the GCMS table below 146.5 km, its top value (1.41 %) above. No diffusive separation is modelled
  above the homopause.
* Ar: 0. The archived GCMS product (GCMS_MOLE_FRACTION_STG2) carries N2 and CH4 only; the revised
  40Ar mole fraction, 3.39e-5 (Niemann et al. 2010, ENV §4), would change M by 1.5e-5 relative.
* Pressure, below 146.5 km: integrated upward from the measured surface pressure (first descent row,
  146645 Pa) with this T, M, the real-gas Z and g = GM/(R+z)^2, so dP/dz = -rho g holds on the grid. It
  departs from the tabulated HASI descent pressures (not hydrostatically consistent, data README) by at
  most DESCENT_DEPARTURE (|ln(P/P_tab)|): 6.2 hPa at most, at most 1.22 times the PPI's stated
  1-sigma (1 % of its range's full scale, SEED Table 3), T exact on the source levels (tests). Tried
  (2026-12-17, not kept): the tabulated descent pressures themselves, 1-1.5 % above the hydrostatic ones
  between 20 and 45 km. Flown with canopy drag refitted to the four HASI timing points
  (docs/calibration.md), they lower the fit's chi2 from 3.9 to 1.5 (20 km crossing -1.2 instead of
  -1.8 sigma), but the table is then out of balance by the same 1.5 %, and a hydrostatic reconstruction
  of its own sensed P and T (the DTWG method, FACTS §5) puts levels ~300 m off at 36 km: kept hydrostatic.
* Pressure, 158-1380 km: the HASI entry table itself (log-linear between its 1 km levels). That table was
  derived from the drag density the accelerometers measured, rho = 2 m a / (CD A v^2) (FACTS §5), so
  flying it flies the density Huygens saw: rho = P M / (Z R T) with our M reproduces the table's
  P M / (R T) to 0.1 % (Z - 1 < 1e-3 up there). It is not in balance with our g: its pressure gradient
  implies M g = ENTRY_IMPLIED_MG_RATIO times ours (the entry product's own M and g, data README). That
  figure is kept, documented and tested, not re-integrated away: re-integrating from the surface made
  the density 3.9 % high at 235 km and 26 % high at 1000 km.
* 146.5-158 km (the gap between the tables): hydrostatic from below, with ln P pulled linearly onto the
  entry table's value at 158 km (the two tables disagree there by GAP_MISMATCH in ln P).
* Above 1380 km: hydrostatic (isothermal, our M g) from the table's top pressure.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from .base import AtmosphereTable
from .gas import ALTITUDE_GRID_M, hydrostatic_pressure, table_from_pressure

#: Largest |ln(P_integrated / P_tabulated)| over the descent table (0-146.5 km). Measured: 0.0152 at
#: 36 km (integrated 1.5 % low between 20 and 45 km, 0.5-0.8 % high between 70 and 140 km).
DESCENT_DEPARTURE = 0.018
#: ln(P_hydrostatic(158 km) / P_entry_table(158 km)) with the pressure integrated from the surface
#: through the linear-T gap. Measured: 0.0277.
GAP_MISMATCH = 0.028
#: (M g implied by the entry table's d ln P / dz and T) / (our M g), mean over 160-1000 km. Measured:
#: 1.0139 (0.999-1.038 level to level, centred differences on the 1 km levels).
ENTRY_IMPLIED_MG_RATIO = 1.014
#: The shipped measured tables (``hsds_mj/data/titan``).
DATA_DIR = Path(__file__).resolve().parents[2] / "data" / "titan"
#: Thickness [m] of the top slice of the entry table whose mean temperature continues above 1380 km.
TOP_MEAN_THICKNESS_M = 20e3


def read_table(name: str) -> dict[str, np.ndarray]:
    """A shipped ``hsds_mj/data/titan`` CSV as a dict of float columns."""
    with open(DATA_DIR / name) as fh:
        header = fh.readline().strip().split(",")
        data = np.loadtxt(fh, delimiter=",", ndmin=2)
    return {k: data[:, i] for i, k in enumerate(header)}


def source_profiles() -> tuple[dict, dict, dict]:
    """The HASI descent, HASI entry and GCMS methane tables (columns as in the CSV headers)."""
    return (read_table("hasi_descent_profile.csv"), read_table("hasi_entry_profile.csv"),
            read_table("gcms_methane.csv"))


@lru_cache(maxsize=None)
def hasi2005_table() -> AtmosphereTable:
    """The measured Huygens atmosphere on the 0-1600 km, 100 m grid (module docstring)."""
    descent, entry, gcms = source_profiles()
    z = ALTITUDE_GRID_M
    top = entry["altitude_m"][-1]
    t_top = entry["temperature_k"][entry["altitude_m"] >= top - TOP_MEAN_THICKNESS_M].mean()
    z_src = np.concatenate((descent["altitude_m"], entry["altitude_m"]))
    t_src = np.concatenate((descent["temperature_k"], entry["temperature_k"]))
    t = np.where(z <= top, np.interp(z, z_src, t_src), t_top)
    x_ch4 = np.interp(z, gcms["altitude_m"], gcms["ch4_mole_fraction"])
    p = hydrostatic_pressure(z, t, x_ch4, 0.0, descent["pressure_pa"][0])
    z0, z1 = descent["altitude_m"][-1], entry["altitude_m"][0]
    ln_p = np.log(p)
    ln_tab = np.interp(z, entry["altitude_m"], np.log(entry["pressure_pa"]))
    gap = (z > z0) & (z < z1)
    ln_p[gap] += (z[gap] - z0) / (z1 - z0) * (ln_tab[z == z1][0] - ln_p[z == z1][0])
    measured = (z >= z1) & (z <= top)
    ln_p[measured] = ln_tab[measured]
    above = z > top
    ln_p[above] = ln_tab[z == top][0] + np.log(p[above] / p[z == top][0])
    return table_from_pressure("hasi2005", z, t, x_ch4, 0.0, np.exp(ln_p))
