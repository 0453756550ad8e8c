"""The flight sequence (hsds_mj.sequence): one definition that the loader, the engines, the sensors, the
render and the reconstruction agree with."""
import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from hsds_mj.reconstruction import CONFIG_EVENTS, MASK_EVENTS, REQUIRED_EVENTS
from hsds_mj.render import timeline
from hsds_mj.scenario.loader import EVENT_TIMERS, load_scenario, scenario_with
from hsds_mj.scenario.schema import Events
from hsds_mj.sequence import (CANOPIES, EVENT_BY_CODE, EVENT_CODES, EVENT_NAMES, EVENTS, PHASE_NAMES, PHASE_START,
                              T0_TIMERS, TIMERS, Phase, after_t0_s, phase_after)
from hsds_mj.trajectory.three_dof import integrate


def test_names_are_the_contracts():
    assert EVENT_NAMES == ("entry_interface", "peak_deceleration", "s0", "t0", "pilot_inflated",
                           "back_cover_release", "main_inflated", "front_shield_release", "main_release",
                           "stabiliser_inflated", "impact_mode_armed", "impact", "end")
    assert PHASE_NAMES == ("entry", "pilot", "main", "main_no_shield", "stabiliser", "surface")
    assert [int(p) for p in Phase] == list(range(len(Phase)))


def test_phases_start_in_event_order():
    starts = [EVENT_NAMES.index(PHASE_START[p]) for p in Phase]
    assert starts == sorted(starts) and len(PHASE_START) == len(Phase)
    assert [phase_after(PHASE_START[p]) for p in Phase] == list(Phase)
    assert phase_after("s0") == Phase.ENTRY and phase_after("main_inflated") == Phase.MAIN


def test_event_codes_are_one_based_flight_order_and_invert():
    assert [EVENT_CODES[n] for n in EVENT_NAMES] == list(range(1, len(EVENTS) + 1))
    assert {EVENT_BY_CODE[c]: c for c in EVENT_BY_CODE} == EVENT_CODES


def test_timers_fire_known_events_after_earlier_ones_on_scenario_keys():
    keys = {f.name for f in dataclasses.fields(Events)}
    for t in TIMERS:
        assert t.event in EVENT_NAMES and t.after in EVENT_NAMES and t.key in keys
        assert EVENT_NAMES.index(t.after) < EVENT_NAMES.index(t.event)
    assert len({t.event for t in TIMERS}) == len(TIMERS)
    assert {t.key for t in TIMERS} == {k for k in keys if k.endswith("_s")}       # every delay is a timer
    assert [EVENT_NAMES.index(t.event) for t in T0_TIMERS] == sorted(EVENT_NAMES.index(t.event) for t in T0_TIMERS)
    assert EVENT_TIMERS == tuple(t.key for t in T0_TIMERS)
    ev = Events()
    assert after_t0_s(ev, "t0") == 0.0 and after_t0_s(ev, "main_release") == ev.main_release_s
    with pytest.raises(KeyError):
        after_t0_s(ev, "end")


def test_canopies_deploy_and_inflate_in_flight_order():
    order = [EVENT_NAMES.index(e) for c in CANOPIES for e in (c.deployed, c.inflated)]
    assert order == sorted(order)
    assert {c.deployed for c in CANOPIES} <= {"t0"} | {t.event for t in T0_TIMERS}


def test_event_names_elsewhere_are_the_sequences():
    assert set(timeline.SLOW) == set(EVENT_NAMES) and set(timeline.HOLD_S) <= set(EVENT_NAMES)
    assert set(CONFIG_EVENTS + MASK_EVENTS + REQUIRED_EVENTS) <= set(EVENT_NAMES)


def test_the_3dof_fires_every_timer_and_writes_the_phase_names():
    from hsds_mj.environment.flight import build_environment, seed_streams
    from hsds_mj.trajectory.three_dof import event_table, tabulate
    sc = scenario_with(load_scenario(), **{"simulation.output_rate_hz": 1.0})
    env = build_environment(sc, seed_streams(sc.info.master_seed))
    model, legs, times = integrate(sc, env)
    for t in TIMERS:
        assert times[t.event] == pytest.approx(times[t.after] + t.delay_s(sc.events), abs=1e-9)
    assert [leg.phase for leg in legs[1:]] == [int(phase_after(e)) for e in ("s0", "t0") + tuple(
        t.event for t in T0_TIMERS)]
    truth = tabulate(model, legs, times)
    assert list(dict.fromkeys(truth["phase"])) == list(PHASE_NAMES)
    events = event_table(times, truth, env)
    assert list(events["event"]) == list(EVENT_NAMES)
    # each phase begins at its starting event (within one truth row)
    for p in Phase:
        first = truth["et_s"].to_numpy()[np.flatnonzero(truth["phase"].to_numpy() == p.label)[0]]
        assert first == pytest.approx(float(events.loc[events["event"] == PHASE_START[p], "et_s"].iloc[0]), abs=0.06)


def test_the_sequence_imports_nothing_heavy():
    code = ("import sys, importlib.util, pathlib; spec = importlib.util.spec_from_file_location('seq', "
            "pathlib.Path(sys.argv[1])); m = sys.modules['seq'] = importlib.util.module_from_spec(spec); "
            "spec.loader.exec_module(m); "
            "print(sorted(k for k in ('numpy', 'numba', 'mujoco', 'pandas') if k in sys.modules))")
    import hsds_mj.sequence as seq
    out = subprocess.run([sys.executable, "-c", code, seq.__file__], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
