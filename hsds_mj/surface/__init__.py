"""Impact of the descent module on Titan's surface: the penetration law, presets and tuning.

See docs/surface.md. ``soil_force`` (hsds_mj.physics.soil) is the compiled scalar law the MuJoCo callback
calls too; the plots are in :mod:`hsds_mj.surface.plots`.
"""
from hsds_mj.physics.soil import soil_force, soil_state
from hsds_mj.surface.presets import (DEFAULT_PRESET, PRESET_NAMES, load_preset_ranges, load_surface_presets,
                                     reference_conditions, resolve_surface)
from hsds_mj.surface.soil import ImpactResult, SoilParams, simulate_impact
from hsds_mj.surface.tune import TuneResult, fit_to_ranges, tune_impact, write_params_toml

__all__ = ["SoilParams", "ImpactResult", "soil_force", "soil_state", "simulate_impact", "load_surface_presets",
           "load_preset_ranges", "reference_conditions", "resolve_surface", "DEFAULT_PRESET", "PRESET_NAMES",
           "TuneResult", "tune_impact", "fit_to_ranges", "write_params_toml"]
