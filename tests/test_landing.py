"""The landing in the 6-DoF engine: the surface law applied by the compiled callback through the pulse,
MuJoCo contacts (crater kept) after it. Drops start 2 cm above the surface (Mission.place_train)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from hsds_mj.constants import G0_M_S2
from hsds_mj.flight6dof import Mission, Timesteps, result_of
from hsds_mj.flight6dof import callback as cb
from hsds_mj.flight6dof.landing import landing_motion, pulse_metrics, tilt_deg
from hsds_mj.flight6dof import touchdown as touchdown_module
from hsds_mj.flight6dof.model import DM
from hsds_mj.flight6dof.touchdown import touchdown
from hsds_mj.flight6dof.truth import C_QPOS
from hsds_mj.scenario import load_scenario
from hsds_mj.surface import PRESET_NAMES, load_preset_ranges, reference_conditions

T_START = touchdown_module.START_S
CLEARANCE_M = touchdown_module.CLEARANCE_M


def drop(preset="damp_sand", speed=None, mass_kg=None, duration_s=1.2, timesteps=Timesteps(), drift=(0.0, 0.0),
         tilt_deg=0.0, aero=True):
    """The DM alone (hsds_mj.flight6dof.touchdown): its mission, flown."""
    return touchdown(surface=preset, speed_m_s=speed, mass_kg=mass_kg, duration_s=duration_s, timesteps=timesteps,
                     drift_m_s=drift, tilt_deg=tilt_deg, aero=aero).mission


@pytest.fixture(scope="module")
def runs():
    return {name: drop(name) for name in PRESET_NAMES}


@pytest.mark.parametrize("name", PRESET_NAMES)
def test_each_preset_inside_its_documented_ranges(runs, name):
    got = pulse_metrics(runs[name])
    for metric, (lo, hi) in load_preset_ranges()[name].items():
        assert lo - 1e-9 <= got[metric] <= hi + 1e-9, (metric, got[metric], lo, hi)


def test_soils_hand_off_to_contacts_and_keep_the_crater(runs):
    """After the pulse the probe rests in its own hole (the crater is not pushed back out, as MuJoCo soft
    contact alone would do): its lowest point stays within the elastic recovery (< 1 cm) of the crater depth.
    The liquid never hands off and the probe never leaves it (no rebound)."""
    for name in ("sand", "damp_sand", "clay", "gravel"):
        m = runs[name]
        assert m.crater is not None and m.crater["time_s"] < T_START + 0.3
        depth = -m.dome_clearance()
        assert m.penetration - 0.01 < depth <= m.penetration + 1e-4
        assert np.linalg.norm(m.d.qvel[0:3]) < 0.01 and m.contact_force()[0] > 0.0     # held by contacts
    liquid = runs["liquid"]
    assert liquid.crater is None and liquid.fm.table[cb.H_SOIL_ON] == 1.0
    pen = liquid.fine_frame()[:, 1]
    assert np.all(pen[np.argmax(pen > 0.0):] > 0.0)


def test_heavier_probe_digs_deeper():
    light, heavy = drop(mass_kg=202.423), drop(mass_kg=319.0)
    assert heavy.penetration > light.penetration * 1.2
    assert pulse_metrics(heavy)["peak_decel_m_s2"] < pulse_metrics(light)["peak_decel_m_s2"]


@pytest.mark.parametrize("name", ["damp_sand", "gravel"])
def test_halving_the_impact_timestep_changes_the_pulse_below_2_percent(runs, name):
    a = pulse_metrics(runs[name])
    b = pulse_metrics(drop(name, timesteps=Timesteps(impact_s=0.5e-4), duration_s=0.3))
    for key in ("peak_decel_m_s2", "pulse_width_s", "max_penetration_m", "rebound_speed_m_s"):
        assert b[key] == pytest.approx(a[key], rel=0.02), key


def test_soil_dissipates_the_kinetic_and_potential_energy_lost():
    """Vertical drop without aerodynamics: the work done on the soil from contact to hand-off (where the
    force, hence the stored elastic energy, is zero) equals the kinetic plus potential energy lost (2 %)."""
    m = drop(aero=False, duration_s=0.3)
    mass, g, v0 = m.fm.physical_mass(DM), 1.354, reference_conditions()[1]
    v_contact = math.sqrt(v0 ** 2 + 2.0 * g * CLEARANCE_M)
    lost = 0.5 * mass * (v_contact ** 2 - m.crater["rebound_m_s"] ** 2) + mass * g * m.crater["depth_m"]
    assert pulse_metrics(m)["soil_work_j"] == pytest.approx(lost, rel=0.02)
    assert lost > 0.9 * 0.5 * mass * v_contact ** 2


def test_tilted_touchdown_gets_a_righting_moment():
    """Tilted 10 deg, the force at the foredome's lowest point passes through the sphere's centre, 0.72 m
    above the CoM on the axis: the moment turns the axis back toward the vertical during the pulse."""
    m = drop(tilt_deg=10.0, duration_s=0.1)
    rec = np.array(m.rec)
    tilt = tilt_deg(rec[:, C_QPOS:C_QPOS + 7], m.plane[1])
    assert tilt[0] == pytest.approx(10.0, abs=1e-3)
    assert tilt[rec[:, 0] <= m.crater_time()][-1] < 9.0


def test_drift_trips_the_probe_over_the_rim_and_friction_stops_it():
    """Drifting east at touchdown, the DM keeps its drift through the pulse (the law is normal only), then
    meets the crater's leading rim in the MuJoCo phase. The rim's push on the sphere passes through the
    sphere's centre, 0.72 m above the CoM: the top tips away from the drift (west); friction and the rim
    stop it within a few seconds, a few cm from where it landed."""
    m = drop(drift=(0.7, 0.0), duration_s=6.0)
    motion = landing_motion(m)
    axis = m.rot(DM)[:, 0]
    assert motion["final_tilt_deg"] > 3.0 and axis[0] < 0.0
    assert motion["time_to_rest_s"] < 5.0
    assert 0.01 < motion["displacement_m"] < 0.2


def test_rocking_on_the_flat_has_the_rolling_pendulum_period():
    """A gentle tilted touchdown (3 deg, 0.05 m/s, no air) leaves a 2 mm dent, and the probe then rocks on
    the flat by rolling its foredome sphere: small-amplitude period 2 pi sqrt((I + m h^2) / (m g l)), with
    l the CoM-to-sphere-centre distance and h = R - l the CoM height above the contact (within 2 %), and
    almost no loss per swing (MuJoCo contacts roll without slip)."""
    m = drop(speed=0.05, tilt_deg=3.0, duration_s=12.0, aero=False)
    assert m.crater["depth_m"] < 0.005
    motion = landing_motion(m)
    half = np.array(motion["wobble_half_periods_s"][1:])
    body = m.fm.body_id["dm"]
    inertia, mass = m.m.body_inertia[body][1], m.fm.physical_mass(DM)
    r_nose, arm = m.fm.soil.nose_radius_m, m.fm.dome_center_x
    period = 2.0 * math.pi * math.sqrt((inertia + mass * (r_nose - arm) ** 2) / (mass * 1.354 * arm))
    assert len(half) >= 4
    assert 2.0 * np.mean(half) == pytest.approx(period, rel=0.02)
    peaks = motion["wobble_rate_peaks_rad_s"]
    per_swing = (peaks[-1] / peaks[1]) ** (1.0 / (len(peaks) - 2))
    assert 0.95 < per_swing < 1.0


def test_default_mission_lands_on_the_soil_law():
    """The whole default flight: the summary's impact figures come from the MuJoCo run, the impact frame is
    the 3-DoF's columns plus the penetrometer at >= 10 kHz over 1 s, the HASI piezo buffer covers -0.5 to
    +5.5 s at >= 200 Hz."""
    m = Mission(load_scenario())
    m.run()
    r = result_of(m, 0.0)
    s = r.summary
    assert 4.0 < s["impact_speed_m_s"] < 5.0
    assert 10.0 * G0_M_S2 < s["impact_peak_decel_m_s2"] < 20.0 * G0_M_S2
    assert 0.09 < s["penetration_m"] < 0.14
    imp = r.impact
    assert list(imp.columns) == ["time_from_impact_s", "decel_m_s2", "penetration_m", "penetrometer_force_n"]
    dt = np.diff(imp["time_from_impact_s"].to_numpy())
    assert np.max(dt) <= 1e-4 + 1e-9 and imp["time_from_impact_s"].iloc[-1] > 0.999
    assert imp["decel_m_s2"].max() == pytest.approx(s["impact_peak_decel_m_s2"])
    assert imp["penetration_m"].max() == pytest.approx(s["penetration_m"], abs=2e-4)
    assert 10.0 < imp["penetrometer_force_n"].max() < 500.0
    piezo = r.extra["hasi_piezo_impact"]
    tp = piezo["time_from_impact_s"].to_numpy()
    assert tp[0] <= -0.5 + 1e-3 and tp[-1] >= 5.5 - 1e-3 and np.max(np.diff(tp)) <= 1.0 / 200.0
    assert "acc_i_m_s2" in r.extra["ssp_impact"]
