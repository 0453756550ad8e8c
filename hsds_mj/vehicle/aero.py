"""The aerodynamic database: entry-body coefficients against Knudsen, Mach and angle of attack, the
front-shield drag, and the canopy data (Mach factor, inflation shape; the canopy drag law itself is
:mod:`hsds_mj.physics.canopy`).

Numbers live in ``hsds_mj/data/aero/<name>.toml`` with their source grades; this module only reads them
and packs the tables into :attr:`AeroDatabase.table`, the flat layout the kernels of
:mod:`hsds_mj.physics.entry` and :mod:`hsds_mj.physics.tables` read (the 3-DoF vehicle table and the
MuJoCo numeric table carry a copy); its methods call those kernels.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.toml import read_toml
from ..physics.canopy import canopy_added_mass_kg
from ..physics.entry import entry_coefficients, knudsen_bridge
from ..physics.tables import grid_interp

DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "aero"


@dataclass(frozen=True)
class AeroDatabase:
    name: str
    entry_area_m2: float
    entry_length_m: float
    aoa_grid_deg: np.ndarray
    ca_fm: np.ndarray
    cn_fm: np.ndarray
    ca_cont: np.ndarray
    cn_cont: np.ndarray
    log10_kn_cont: float
    log10_kn_fm: float
    mach_grid: np.ndarray
    ca_mach_factor: np.ndarray
    static_margin_d: float
    cmq: float
    shield_area_m2: float
    shield_cd: float
    canopy_mach_grid: np.ndarray
    canopy_mach_factor: np.ndarray
    area_growth_exponent: float
    overshoot_width_s: float
    added_mass_coefficient: float

    def __post_init__(self):
        table = np.concatenate([self.aoa_grid_deg, self.ca_fm, self.cn_fm, self.ca_cont, self.cn_cont,
                                self.mach_grid, self.ca_mach_factor, self.canopy_mach_grid, self.canopy_mach_factor])
        table.flags.writeable = False
        object.__setattr__(self, "table", table)

    # --- the flat table: alpha grid and its 4 columns, Mach grid and f_M, canopy Mach grid and factor --
    @property
    def mach_offset(self) -> int:
        return 5 * len(self.aoa_grid_deg)

    @property
    def canopy_mach_offset(self) -> int:
        return self.mach_offset + 2 * len(self.mach_grid)

    # --- entry configuration -------------------------------------------------------------------
    def bridge(self, knudsen: float) -> float:
        """Fraction of the free-molecular value: 0 in the continuum, 1 in free-molecular flow."""
        return knudsen_bridge(knudsen, self.log10_kn_cont, self.log10_kn_fm)

    def entry_coefficients(self, knudsen: float, mach: float, aoa_deg: float) -> tuple[float, float, float]:
        """(CA, CN, Cm) of the entry configuration; Cm about the CoM on D (negative restoring)."""
        return entry_coefficients(self.table, 0, len(self.aoa_grid_deg), self.mach_offset, len(self.mach_grid),
                                  self.log10_kn_cont, self.log10_kn_fm, self.static_margin_d, 1.0, knudsen,
                                  mach, aoa_deg)

    # --- canopies ------------------------------------------------------------------------------
    def canopy_mach_factor_at(self, mach: float) -> float:
        return grid_interp(self.table, self.canopy_mach_offset, len(self.canopy_mach_grid), mach, 1)

    def canopy_added_mass_kg(self, density_kg_m3: float, diameter_m: float, inflation: float = 1.0) -> float:
        """Added mass [kg] of a canopy of nominal diameter ``diameter_m`` (physics/canopy.py)."""
        return canopy_added_mass_kg(self.added_mass_coefficient, density_kg_m3, diameter_m, inflation)


def load_aero_database(name: str = "huygens_aedb") -> AeroDatabase:
    """Read ``data/aero/<name>.toml``."""
    d = read_toml(DATA_DIR / f"{name}.toml", "aerodynamic database")
    e, fs, c = d["entry"], d["front_shield"], d["canopy"]
    arr = lambda v: np.asarray(v, dtype=float)  # noqa: E731
    return AeroDatabase(
        name=name, entry_area_m2=e["reference_area_m2"], entry_length_m=e["reference_length_m"],
        aoa_grid_deg=arr(e["aoa_deg"]), ca_fm=arr(e["ca_free_molecular"]), cn_fm=arr(e["cn_free_molecular"]),
        ca_cont=arr(e["ca_continuum"]), cn_cont=arr(e["cn_continuum"]),
        log10_kn_cont=e["bridge_log10_kn"][0], log10_kn_fm=e["bridge_log10_kn"][1],
        mach_grid=arr(e["mach"]), ca_mach_factor=arr(e["ca_mach_factor"]),
        static_margin_d=e["static_margin_d"], cmq=e["cmq"],
        shield_area_m2=fs["reference_area_m2"],
        shield_cd=fs["cd"], canopy_mach_grid=arr(c["mach"]), canopy_mach_factor=arr(c["cd_mach_factor"]),
        area_growth_exponent=c["area_growth_exponent"], overshoot_width_s=c["overshoot_width_s"],
        added_mass_coefficient=c["added_mass_coefficient"],
    )
