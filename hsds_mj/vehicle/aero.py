"""The aerodynamic database: entry-body coefficients against Knudsen, Mach and angle of attack, the
front-shield drag, and the canopy data (Mach factor, inflation shape; the canopy drag law itself is
:mod:`hsds_mj.physics.canopy`).

Numbers live in ``hsds_mj/data/aero/<name>.toml`` with their source grades; this module only reads and
interpolates them. Pure functions of plain numbers: the 3-DoF integrator and the MuJoCo callback share
them (the callback through :meth:`AeroDatabase.arrays`).
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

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

    # --- entry configuration -------------------------------------------------------------------
    def bridge(self, knudsen: float) -> float:
        """Fraction of the free-molecular value: 0 in the continuum, 1 in free-molecular flow."""
        lk = math.log10(max(knudsen, 1e-30))
        if lk <= self.log10_kn_cont:
            return 0.0
        if lk >= self.log10_kn_fm:
            return 1.0
        s = (lk - self.log10_kn_cont) / (self.log10_kn_fm - self.log10_kn_cont)
        return math.sin(0.5 * math.pi * s) ** 2

    def entry_coefficients(self, knudsen: float, mach: float, aoa_deg: float) -> tuple[float, float, float]:
        """(CA, CN, Cm) of the entry configuration; Cm about the CoM on D (negative restoring)."""
        a = min(abs(aoa_deg), float(self.aoa_grid_deg[-1]))
        f = float(np.interp(mach, self.mach_grid, self.ca_mach_factor))
        ca_c = float(np.interp(a, self.aoa_grid_deg, self.ca_cont)) * f
        cn_c = float(np.interp(a, self.aoa_grid_deg, self.cn_cont))
        ca_f = float(np.interp(a, self.aoa_grid_deg, self.ca_fm))
        cn_f = float(np.interp(a, self.aoa_grid_deg, self.cn_fm))
        b = self.bridge(knudsen)
        ca = ca_c + b * (ca_f - ca_c)
        cn = math.copysign(cn_c + b * (cn_f - cn_c), aoa_deg)
        return ca, cn, -self.static_margin_d * cn

    # --- canopies ------------------------------------------------------------------------------
    def canopy_mach_factor_at(self, mach: float) -> float:
        return float(np.interp(mach, self.canopy_mach_grid, self.canopy_mach_factor))

    def canopy_added_mass_kg(self, density_kg_m3: float, diameter_m: float) -> float:
        """Added mass of an inflated canopy of nominal diameter ``diameter_m``."""
        return self.added_mass_coefficient * density_kg_m3 * math.pi / 12.0 * diameter_m ** 3

    def arrays(self) -> dict[str, np.ndarray]:
        """Flat float64 arrays for compiled callbacks (MuJoCo <custom><numeric> tables)."""
        return {
            "aoa_grid_deg": self.aoa_grid_deg, "ca_fm": self.ca_fm, "cn_fm": self.cn_fm,
            "ca_cont": self.ca_cont, "cn_cont": self.cn_cont, "mach_grid": self.mach_grid,
            "ca_mach_factor": self.ca_mach_factor, "canopy_mach_grid": self.canopy_mach_grid,
            "canopy_mach_factor": self.canopy_mach_factor,
            "scalars": np.array([self.entry_area_m2, self.entry_length_m, self.log10_kn_cont,
                                 self.log10_kn_fm, self.static_margin_d, self.cmq, self.shield_area_m2, self.shield_cd,
                                 self.area_growth_exponent, self.overshoot_width_s,
                                 self.added_mass_coefficient]),
        }


def load_aero_database(name: str = "huygens_aedb") -> AeroDatabase:
    """Read ``data/aero/<name>.toml``."""
    path = DATA_DIR / f"{name}.toml"
    with open(path, "rb") as fh:
        d = tomllib.load(fh)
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
