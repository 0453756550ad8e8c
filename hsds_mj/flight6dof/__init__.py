"""The Huygens flight train in MuJoCo, 6 degrees of freedom per body, interface to rest on the surface.

``simulate_6dof(scenario)`` returns the same :class:`~hsds_mj.trajectory.result.FlightResult` as the 3-DoF
run (same truth columns, events and summary keys) plus ``bodies``, ``loads`` and ``sites``.
See docs/flight6dof.md.
"""
from __future__ import annotations

import time

import mujoco

from ..scenario.schema import Scenario
from ..trajectory.result import FlightResult
from ..environment.flight import FlightEnvironment
from ..trajectory.three_dof import event_table, summarise
from .mission import Mission
from .model import FlightModel, Params
from .schedule import Timesteps
from .truth import frames, impact_frames

__all__ = ["FlightModel", "Mission", "Params", "Timesteps", "simulate_6dof", "result_of"]


def result_of(mission: Mission, wall_time_s: float) -> FlightResult:
    """The FlightResult of a flown mission."""
    fr = frames(mission)
    truth = fr["truth"]
    events = event_table(mission.times, truth, mission.env)
    imp = impact_frames(mission, fr["sites"])
    figures = {"impact_speed_m_s": mission.impact_speed, "impact_peak_decel_m_s2": mission.first_pulse_peak(),
               "penetration_m": mission.penetration}
    summary = summarise(truth, events, 6, wall_time_s, mission.steps, figures)
    extra = {"peak_line_tension_n": fr["peak_line_tension_n"], "times_s": dict(mission.times)}
    extra.update({k: v for k, v in imp.items() if k != "impact"})
    return FlightResult(truth=truth, events=events, summary=summary, bodies=fr["bodies"], loads=fr["loads"],
                        sites=fr["sites"], impact=imp.get("impact"), extra=extra)


def simulate_6dof(scenario: Scenario, progress=False, env: FlightEnvironment | None = None,
                  params: Params = Params(), timesteps: Timesteps = Timesteps()) -> FlightResult:
    """Fly ``scenario`` in 6-DoF from the interface to ``end`` (impact + Events.end_after_impact_s).
    ``progress``: a callable ``f(t_s)`` called every 600 s of flight, or False."""
    start = time.perf_counter()
    try:
        mission = Mission(scenario, env, params, timesteps)
        mission.run(progress if callable(progress) else None)
        return result_of(mission, time.perf_counter() - start)
    finally:
        # mjcb_passive is process-global: leave no callback behind for other MuJoCo models
        mujoco.set_mjcb_passive(None)
