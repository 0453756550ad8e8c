"""Wall time of the default mission in 6-DoF, and its cost per step against a bare mj_step of the same
model over the same number of steps (no callback, the stowed train at the interface state).

Run: PYTHONPATH=. python benchmarks/bench_mission.py
"""
from __future__ import annotations

import time

import mujoco

from hsds_mj.flight6dof import Mission, result_of
from hsds_mj.scenario import load_scenario
from hsds_mj.environment.flight import build_environment


def main():
    sc = load_scenario()
    env = build_environment(sc)
    Mission(sc, env)                      # warm-up: numba cache, imports
    start = time.perf_counter()
    mission = Mission(sc, env).run()
    result_of(mission, 0.0)
    wall = time.perf_counter() - start
    steps = mission.steps

    bare = Mission(sc, env)
    mujoco.set_mjcb_passive(None)
    bare.m.opt.timestep = 0.005
    chunk = 1000
    t_bare = time.perf_counter()
    for _ in range(steps // chunk):
        mujoco.mj_step(bare.m, bare.d, nstep=chunk)
    t_bare = time.perf_counter() - t_bare

    us = wall / steps * 1e6
    us_bare = t_bare / (steps // chunk * chunk) * 1e6
    print(f"default mission, 6-DoF: wall {wall:.2f} s (truth frames included), {steps} steps, "
          f"{len(mission.rec)} samples")
    print(f"  {us:.2f} us per step; bare mj_step of the same model {us_bare:.2f} us; ratio {us / us_bare:.2f}")
    print(f"  descent {mission.times['impact'] - mission.times['t0']:.1f} s, t0 {mission.times['t0']:.3f} s")


if __name__ == "__main__":
    main()
