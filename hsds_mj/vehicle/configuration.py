"""The probe's sequence of configurations: mass and aerodynamic areas in each flight phase.

Phase indices follow :data:`hsds_mj.trajectory.result.PHASES`: 0 entry, 1 pilot, 2 main (with front
shield), 3 main_no_shield, 4 stabiliser, 5 surface. Timers are seconds after t0 (scenario Events).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..physics.canopy import canopy_drag_area_m2, inflation_fraction, wake_factor
from ..scenario.schema import Events, Vehicle
from .aero import AeroDatabase


def disk_area_m2(diameter_m: float) -> float:
    return 0.25 * math.pi * diameter_m * diameter_m


@dataclass(frozen=True)
class DescentVehicle:
    vehicle: Vehicle
    events: Events
    aero: AeroDatabase

    def phase_mass_kg(self, phase: int) -> float | None:
        """The fixed mass of phases after the back cover goes (S1); None for the ablating entry phases."""
        v = self.vehicle
        return (None, None, v.mass_after_back_cover_kg, v.mass_after_front_shield_kg,
                v.mass_under_stabiliser_kg, v.mass_under_stabiliser_kg)[phase]

    def _canopy(self, diameter_m, cd0, line_m, t_since_deploy_s, t_inflation_s, opening_load_factor, mach,
                forebody_cda_m2):
        """CdA [m²] of a canopy behind a forebody of drag area ``forebody_cda_m2`` (physics/canopy.py)."""
        v, a = self.vehicle, self.aero
        area = disk_area_m2(diameter_m)
        return canopy_drag_area_m2(
            cd0 * v.chute_cd_scale, area,
            inflation_fraction(t_since_deploy_s, t_inflation_s, opening_load_factor, a.area_growth_exponent,
                               a.overshoot_width_s),
            a.canopy_mach_factor_at(mach), wake_factor(forebody_cda_m2, line_m, area, v.wake_spread_coefficient),
            math.radians(v.canopy_oscillation_deg))

    def entry_body(self, knudsen: float, mach: float) -> tuple[float, float]:
        """(CD·A, CL·A) of the front-shield configuration at the scenario's trim angle of attack."""
        a = self.vehicle.trim_aoa_deg
        ca, cn, _ = self.aero.entry_coefficients(knudsen, mach, a)
        ca *= self.vehicle.aero_scale
        s, c = math.sin(math.radians(a)), math.cos(math.radians(a))
        area = self.aero.entry_area_m2
        return (ca * c + cn * s) * area, (cn * c - ca * s) * area

    def drag_areas(self, phase: int, tau_s: float, mach: float, knudsen: float) -> tuple[float, float, float, float]:
        """(CD·A of the body, CL·A, CD·A of the canopy, the canopy's line length) in m², m² and m in
        ``phase`` at ``tau_s`` seconds after t0. The canopy flies its line length behind the body (the
        3-DoF evaluates its drag there: docs/trajectory.md)."""
        v, e = self.vehicle, self.events
        if phase == 0:
            return (*self.entry_body(knudsen, mach), 0.0, 0.0)
        if phase == 1:
            cda, cla = self.entry_body(knudsen, mach)
            return cda, cla, self._canopy(v.pilot_diameter_m, v.pilot_cd, v.pilot_line_m, tau_s,
                                          e.pilot_inflated_s, 1.0, mach, cda), v.pilot_line_m
        if phase == 2:
            cda, _ = self.entry_body(knudsen, mach)
            return cda, 0.0, self._canopy(v.main_diameter_m, v.main_cd, v.main_line_m,
                                          tau_s - e.back_cover_release_s, e.main_inflated_s - e.back_cover_release_s,
                                          v.main_opening_load_factor, mach, cda), v.main_line_m
        dm = v.dm_cd * disk_area_m2(v.dm_diameter_m)
        if phase == 3:
            return dm, 0.0, self._canopy(v.main_diameter_m, v.main_cd, v.main_line_m, tau_s - e.back_cover_release_s,
                                         e.main_inflated_s - e.back_cover_release_s, v.main_opening_load_factor,
                                         mach, dm), v.main_line_m
        if phase == 4:
            return dm, 0.0, self._canopy(v.stabiliser_diameter_m, v.stabiliser_cd, v.stabiliser_line_m,
                                         tau_s - e.main_release_s, e.stabiliser_inflated_s - e.main_release_s, 1.0,
                                         mach, dm), v.stabiliser_line_m
        return 0.0, 0.0, 0.0, 0.0
