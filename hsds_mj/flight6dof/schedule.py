"""The timestep schedule of a 6-DoF mission: pure functions of the flight's state at a chunk's start.

The run advances in chunks (one output sample each: 20 Hz in entry and near events, 100 Hz while the
timestep is 1 ms, 1 kHz through the impact, 1 Hz otherwise) of ``mj_step(nstep=n)`` with the timestep
stretched so that chunk ends fall on the output grid and on the timer events.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple

from ..scenario.schema import Events
from ..sequence import T0_TIMERS, after_t0_s
from .events import ENTRY, STABILISER, SURFACE


@dataclass(frozen=True)
class Timesteps:
    """Timestep by phase [s] (DESIGN: ~5 ms entry and main descent, 1 ms around deployments, >= 20 ms under
    the stabiliser, 0.2-0.5 ms impact; 0.1 ms through the impact second here, so that the SSP's 10 kHz
    record, FACTS §6, is sampled step by step) and output spacing [s]; ``scale`` multiplies every timestep."""

    entry_s: float = 5.0e-3
    deploy_s: float = 1.0e-3
    main_s: float = 5.0e-3
    stabiliser_s: float = 20.0e-3
    approach_s: float = 0.5e-3          # below impact_altitude_m
    impact_s: float = 1.0e-4            # from fine_clearance_m above the surface to pulse_window_s after contact
    surface_s: float = 2.0e-3
    deploy_window_s: float = 40.0        # 1 ms from t0 for this long (covers the shield release at +32.5 s)
    release_window_s: float = 10.0       # 1 ms from the main release for this long
    impact_altitude_m: float = 30.0      # approach timestep below this altitude of the DM CoM
    fine_clearance_m: float = 0.3        # impact timestep (and per-step impact records) below this clearance
    pulse_window_s: float = 1.0          # ... until this long after first contact (SSP ~1 s record, FACTS §6)
    scale: float = 1.0
    sample_s: float = 1.0                # contract: >= 1 Hz
    event_sample_s: float = 0.05         # contract: >= 20 Hz within 60 s of events
    fine_sample_s: float = 0.01          # while dt <= 1 ms
    impact_sample_s: float = 1.0e-3      # through the impact pulse
    buffer_sample_s: float = 2.5e-3      # below impact_altitude_m and to buffer_end_s after contact: HASI
    buffer_end_s: float = 5.5            # piezo impact buffer, 200 Hz from -0.5 to +5.5 s (FACTS §6)
    event_window_s: float = 60.0
    dense_altitude_m: float = 1500.0     # below this, 20 Hz (1 km arming and impact within 60 s)


class Clock(NamedTuple):
    """What the schedule reads of the flight at time ``t`` [s after the interface]: the phase, t0 (inf
    before s0), the DM's altitude above the terrain [m], the foredome's clearance above the undisturbed
    surface [m] (inf before the ground is placed), whether it is placed, the first contact [s] (inf before),
    the event times so far and whether the timers run (False in single-phase runs)."""

    t: float
    phase: int
    t0: float
    altitude_m: float
    clearance_m: float
    ground_set: bool
    t_contact: float
    times: Mapping[str, float]
    timers: bool = True


@dataclass(frozen=True)
class Chunk:
    """One output interval: from ``t`` to ``t_stop`` [s] in ``n`` steps (``fine``: single recorded steps),
    ending on timer event ``name`` when ``t_stop`` reaches ``t_timer``."""

    t: float
    t_stop: float
    n: int
    fine: bool
    t_timer: float
    name: str | None

    @property
    def timestep(self) -> float:
        """The stretched timestep that steps the chunk [s]."""
        return (self.t_stop - self.t) / self.n


def dt_nominal(ts: Timesteps, ev: Events, c: Clock) -> float:
    """The nominal timestep at ``c`` [s]."""
    t, t0 = c.t, c.t0
    if c.phase == SURFACE:
        dt = ts.impact_s if t < c.t_contact + ts.pulse_window_s else ts.surface_s
    elif c.ground_set and c.clearance_m < ts.fine_clearance_m:
        dt = ts.impact_s
    elif c.ground_set and c.altitude_m < ts.impact_altitude_m:
        dt = ts.approach_s
    elif t0 <= t < t0 + ts.deploy_window_s:
        dt = ts.deploy_s
    elif c.phase == STABILISER:
        tr = c.times.get("main_release", -math.inf)
        dt = ts.deploy_s if t < tr + ts.release_window_s else ts.stabiliser_s
    elif c.phase == ENTRY:
        dt = ts.entry_s
    else:
        tr = t0 + after_t0_s(ev, "main_release")
        dt = ts.deploy_s if tr - 0.5 <= t < tr else ts.main_s
    return dt * ts.scale


def known_events(ev: Events, times: Mapping[str, float], t0: float) -> list[float]:
    """Event times known at a chunk's start: those flown and, once t0 is known, the main release and the
    stabiliser inflation ahead [s]."""
    known = list(times.values())
    if t0 < math.inf:
        known += [t0 + after_t0_s(ev, name) for name in ("main_release", "stabiliser_inflated")]
    return known


def sample_spacing(ts: Timesteps, ev: Events, c: Clock, dt: float) -> float:
    """The output spacing at ``c`` with timestep ``dt`` [s]."""
    t = c.t
    if c.phase == SURFACE and t < c.t_contact + ts.pulse_window_s:
        return ts.impact_sample_s
    if c.phase == SURFACE and t < c.t_contact + ts.buffer_end_s or \
            c.phase != SURFACE and c.ground_set and c.altitude_m < ts.impact_altitude_m:
        return ts.buffer_sample_s
    if dt <= ts.deploy_s * ts.scale:
        return ts.fine_sample_s
    if c.phase == ENTRY or c.altitude_m < ts.dense_altitude_m:
        return ts.event_sample_s
    if any(abs(t - te) < ts.event_window_s for te in known_events(ev, c.times, c.t0)):
        return ts.event_sample_s
    return ts.sample_s


def next_timer(ev: Events, c: Clock) -> tuple[float, str | None]:
    """The next timer event not yet fired, (time [s], name); (inf, None) without timers or before s0."""
    if not c.timers or c.t0 == math.inf:
        return math.inf, None
    for name in ("t0",) + tuple(timer.event for timer in T0_TIMERS):
        if name not in c.times:
            return c.t0 + after_t0_s(ev, name), name
    return math.inf, None


def plan(ts: Timesteps, ev: Events, c: Clock, t_end: float = math.inf) -> Chunk:
    """The next output interval from ``c``, stopping on the output grid, the next timer and ``t_end``."""
    t = c.t
    dt = dt_nominal(ts, ev, c)
    spacing = sample_spacing(ts, ev, c, dt)
    t_next = (math.floor(t / spacing + 1e-9) + 1) * spacing
    t_timer, name = next_timer(ev, c)
    t_stop = min(t_next, t_timer, t_end)
    n = max(1, math.ceil((t_stop - t) / dt - 1e-9))
    fine = c.ground_set and dt <= ts.impact_s * ts.scale * (1.0 + 1e-9)
    return Chunk(t, t_stop, n, fine, t_timer, name)
