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
* Pressure: integrated upward from the measured surface pressure (first descent row, 146645 Pa) with
  this T, M, the real-gas Z and g = GM/(R+z)^2, so dP/dz = -rho g holds on the grid. It departs from the
  tabulated HASI pressures (which are not hydrostatically consistent, data README) by at most
  DESCENT_DEPARTURE below 146.5 km and ENTRY_DEPARTURE from 158 to 1380 km (|ln(P/P_tab)|; measured
  values in the constants' comments, checked in tests/test_atmosphere.py).
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from .base import AtmosphereTable
from .gas import ALTITUDE_GRID_M, column_table

#: Largest |ln(P_integrated / P_tabulated)| over the descent table (0-146.5 km). Measured: 0.0152 at
#: 36 km (integrated 1.5 % low between 20 and 45 km, 0.5-0.8 % high between 70 and 140 km).
DESCENT_DEPARTURE = 0.018
#: Same over the entry table (158-1380 km). Measured: 0.252 at 1228 km. The integrated pressure is high
#: everywhere: by 2.8 % at 158 km (the two HASI tables disagree there), growing to 12 % at 500 km and
#: 25 % above 1000 km, i.e. ~1.1 % in mean scale height over the 20 e-foldings above 158 km: the entry
#: product was derived from the drag density with its own M and g (data README): its pressure gradient
#: implies M g ~1.3 % above ours (M 27.7-28.3 g/mol with g = GM/r^2). Tried (2026-12-14, not kept): the
#: entry levels' hydrostatic temperature T = -M g / (R d ln P_tab/dz) (1.3-3 K below T_tab) brings the
#: departure to a constant 2.8 % (the 158 km junction) and the density to the tabulated gradient's; it
#: moves t0 by -0.28 s and the peak by +1.1 %, and drops the default noise-free reconstruction below the
#: order-of-magnitude test (RMS 3.2 m vs noisy 14.6 m: the main-canopy beta is weakly constrained above
#: the main release), so it waits for a better-constrained reconstruction.
ENTRY_DEPARTURE = 0.28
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
    return column_table("hasi2005", z, t, x_ch4, 0.0, descent["pressure_pa"][0])
