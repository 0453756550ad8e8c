"""The flight sequence, defined once: the phases, the events in flight order (with the phase each starts,
its code in data/EVENTS.DAT and its video caption), the canopies and the on-board timers.

The phase and event names are the interface contract's (the truth's ``phase`` column, events.csv);
the timers are the scenario's ``[events]`` keys (hsds_mj.scenario.schema.Events). Every engine, the
loader, the sensor triggers, the render and the reconstruction read them from here.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum


class Phase(IntEnum):
    """Flight phases in order; the value is the phase index of the engines' compiled kernels."""

    ENTRY = 0               # the front-shield (entry) configuration, ablating
    PILOT = 1               # pilot chute, from t0
    MAIN = 2                # main parachute, front shield still on
    MAIN_NO_SHIELD = 3      # main parachute, front shield released
    STABILISER = 4          # stabiliser parachute, main released
    SURFACE = 5             # on the ground

    @property
    def label(self) -> str:
        """The name in the truth's ``phase`` column (interface contract)."""
        return self.name.lower()

    @property
    def caption(self) -> str:
        """What the video overlay shows."""
        return PHASE_CAPTIONS[self]


PHASE_CAPTIONS = {Phase.ENTRY: "entry", Phase.PILOT: "pilot chute", Phase.MAIN: "main parachute",
                  Phase.MAIN_NO_SHIELD: "main parachute, shield off", Phase.STABILISER: "stabiliser",
                  Phase.SURFACE: "on the surface"}
#: Phase names in phase order (the truth's ``phase`` column).
PHASE_NAMES = tuple(p.label for p in Phase)


@dataclass(frozen=True)
class Event:
    """One event of events.csv: its name, the phase it starts (None: none), its video caption."""

    name: str
    caption: str
    starts: Phase | None = None

    @property
    def code(self) -> int:
        """Its code in data/EVENTS.DAT (flag1): the position in flight order, from 1."""
        return EVENT_NAMES.index(self.name) + 1


#: The events in flight order (interface contract).
EVENTS = (
    Event("entry_interface", "Entry interface, 1270 km", Phase.ENTRY),
    Event("peak_deceleration", "Peak deceleration"),
    Event("s0", "S0: deceleration below 10 m/s²"),
    Event("t0", "T0: pilot chute mortar fires", Phase.PILOT),
    Event("pilot_inflated", "Pilot chute inflated"),
    Event("back_cover_release", "Back cover released", Phase.MAIN),
    Event("main_inflated", "Main parachute inflated"),
    Event("front_shield_release", "Front shield released", Phase.MAIN_NO_SHIELD),
    Event("main_release", "Main parachute released", Phase.STABILISER),
    Event("stabiliser_inflated", "Stabiliser inflated"),
    Event("impact_mode_armed", "Impact mode armed, 1 km"),
    Event("impact", "Impact", Phase.SURFACE),
    Event("end", "At rest on Titan"),
)
EVENT_NAMES = tuple(e.name for e in EVENTS)
#: Event name -> code in data/EVENTS.DAT, and back.
EVENT_CODES = {e.name: e.code for e in EVENTS}
EVENT_BY_CODE = {e.code: e.name for e in EVENTS}
#: The event that starts each phase.
PHASE_START = {e.starts: e.name for e in EVENTS if e.starts is not None}


def phase_after(event: str) -> Phase:
    """The phase in force just after ``event``."""
    phase = Phase.ENTRY
    for e in EVENTS[:EVENT_NAMES.index(event) + 1]:
        phase = e.starts if e.starts is not None else phase
    return phase


@dataclass(frozen=True)
class Timer:
    """An on-board timer: ``event`` fires ``key`` seconds (a field of the scenario's Events) after ``after``."""

    event: str
    after: str
    key: str

    def delay_s(self, events) -> float:
        """The delay [s] in the scenario's ``events`` (hsds_mj.scenario.schema.Events)."""
        return getattr(events, self.key)

    def fire(self, events, times: dict) -> float:
        """When the timer fires: ``times[after]`` plus the delay (any time base)."""
        return times[self.after] + self.delay_s(events)


#: The timers, in flight order: t0 after s0, the deployment sequence after t0, the end after the impact.
TIMERS = (
    Timer("t0", "s0", "t0_delay_s"),
    Timer("pilot_inflated", "t0", "pilot_inflated_s"),
    Timer("back_cover_release", "t0", "back_cover_release_s"),
    Timer("main_inflated", "t0", "main_inflated_s"),
    Timer("front_shield_release", "t0", "front_shield_release_s"),
    Timer("main_release", "t0", "main_release_s"),
    Timer("stabiliser_inflated", "t0", "stabiliser_inflated_s"),
    Timer("end", "impact", "end_after_impact_s"),
)
TIMER = {t.event: t for t in TIMERS}
#: The deployment sequence: the timers counted from t0, in flight order (each must exceed the one before).
T0_TIMERS = tuple(t for t in TIMERS if t.after == "t0")


def after_t0_s(events, event: str) -> float:
    """Seconds after t0 of ``event``: t0 or an event of the deployment sequence (a T0 timer)."""
    if event == "t0":
        return 0.0
    timer = TIMER[event]
    if timer.after != "t0":
        raise KeyError(f"{event} is not timed from t0")
    return timer.delay_s(events)


@dataclass(frozen=True)
class Canopy:
    """A parachute: the event that deploys it (its mortar or the release before it) and the one at which it
    is inflated."""

    name: str
    deployed: str
    inflated: str


#: The canopies in deployment order.
CANOPIES = (Canopy("pilot", "t0", "pilot_inflated"), Canopy("main", "back_cover_release", "main_inflated"),
            Canopy("stabiliser", "main_release", "stabiliser_inflated"))
