"""Event detection in the samples of a 6-DoF mission (the timers are the schedule's): the peak sensed
deceleration, s0 and t0 from it, the skip-out, the impact-mode arming and the first contact, each timed
by linear interpolation between consecutive samples."""
from __future__ import annotations

import math

import numpy as np

from ..scenario.schema import Events
from ..sequence import TIMER, Phase

#: The phases (hsds_mj.sequence.Phase) under the names the 6-DoF modules use.
ENTRY, PILOT_PHASE, MAIN_PHASE, MAIN_NO_SHIELD, STABILISER, SURFACE = Phase


class EventDetector:
    """The events found between samples, written into ``times`` (the mission's event times [s after the
    interface]). ``t0`` [s] is inf until s0 is found; ``t_contact`` [s] inf until the first contact."""

    def __init__(self, events: Events, times: dict):
        self.ev, self.times = events, times
        self.peak = (0.0, 0.0)                   # (decel, time) of the largest sensed deceleration so far
        self.t0 = math.inf
        self.h0 = math.inf                       # interface altitude (set by begin): the skip-out check
        self.t_contact = math.inf
        self.impact_speed = None                 # DM speed at the sample before the first contact [m/s]
        self._prev_decel = None                  # (time, decel) of the previous sample
        # the previous sample's DM altitude, foredome clearance and velocity (set by ``remember``)
        self._prev_alt, self._prev_clearance, self._prev_v = math.inf, math.inf, np.zeros(3)

    def remember(self, altitude_m, clearance_m, v_dm):
        """Keep a sample's DM altitude [m], foredome clearance [m] and velocity [m/s] for the next one."""
        self._prev_alt, self._prev_clearance, self._prev_v = altitude_m, clearance_m, v_dm.copy()

    def deceleration(self, t, decel, entry: bool):
        """A sample's sensed deceleration [m/s^2] at ``t``; with ``entry``: the peak so far, and s0 (where
        the deceleration falls back through the threshold after a peak above it) and t0 from it."""
        ev = self.ev
        if entry:
            if decel > self.peak[0]:
                self.peak = (decel, t)
            if (self.t0 == math.inf and self.peak[0] > ev.s0_decel_threshold_m_s2 and self._prev_decel is not None
                    and decel < ev.s0_decel_threshold_m_s2 <= self._prev_decel[1]):
                tp, dp = self._prev_decel
                s0 = tp + (dp - ev.s0_decel_threshold_m_s2) / (dp - decel) * (t - tp)
                self.times["s0"] = s0
                self.t0 = TIMER["t0"].fire(ev, self.times)
        self._prev_decel = (t, decel)

    def skipped_out(self, altitude_m, margin_m) -> bool:
        """Whether the probe climbed ``margin_m`` above the interface altitude before s0."""
        return self.t0 == math.inf and altitude_m > self.h0 + margin_m

    def arm(self, t_prev, t, altitude_m):
        """The impact-mode arming: the sample interval in which the DM passes down through its altitude."""
        ev = self.ev
        if altitude_m < ev.impact_mode_altitude_m and "impact_mode_armed" not in self.times:
            hp = self._prev_alt
            self.times["impact_mode_armed"] = t_prev + (hp - ev.impact_mode_altitude_m) / (hp - altitude_m) * \
                (t - t_prev)

    def contact(self, t_prev, t, clearance_m) -> bool:
        """The first contact (the foredome's clearance reaching 0 in the interval): times ``impact`` and
        ``end`` set, the impact speed kept; whether it happened."""
        if not clearance_m <= 0.0:
            return False
        ap = self._prev_clearance
        self.t_contact = t_prev + ap / (ap - clearance_m) * (t - t_prev) if ap > clearance_m else t
        self.times["impact"] = self.t_contact
        self.impact_speed = float(np.linalg.norm(self._prev_v))
        self.times["end"] = TIMER["end"].fire(self.ev, self.times)
        return True
