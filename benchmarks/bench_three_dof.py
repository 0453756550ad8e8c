"""Times the default 3-DoF mission in-process (interface to impact, truth tabulated) and an N-sample
dispersion (default 200), with ratios measured in the same run: the right-hand-side evaluations of the
mission (the ablation refits included), the mission's wall time per evaluation, and that against one call
of the bare compiled gravity kernel (physics/gravity.py) from compiled code. The first call's numba
compilation (or cache load) is timed separately; the process CPU time of the mission is printed beside its
wall time.

    python benchmarks/bench_three_dof.py [--samples N]
"""
import argparse
import time

import numba
import numpy as np

from hsds_mj.constants import J2_TITAN, J3_TITAN
from hsds_mj.physics.gravity import gravity_accel_xyz
from hsds_mj.scenario import load_scenario
from hsds_mj.trajectory.dispersions import dispersed_scenario
from hsds_mj.environment.flight import seed_streams
from hsds_mj.trajectory.three_dof import simulate_3dof


@numba.njit
def _gravity_loop(n, x, y, z):
    s = 0.0
    for k in range(n):
        gx, gy, gz = gravity_accel_xyz(x + k * 1e-3, y, z, J2_TITAN, J3_TITAN)
        s += gx + gy + gz
    return s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    n = ap.parse_args().samples
    sc = load_scenario()
    t = time.perf_counter()
    simulate_3dof(sc)                                   # compile (or load the numba cache), warm the tables
    first = time.perf_counter() - t
    walls, cpus = [], []
    for _ in range(5):
        t, c = time.perf_counter(), time.process_time()
        r = simulate_3dof(sc)
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    wall = min(walls)
    flown = r.summary["t0_after_interface_s"] + r.summary["descent_duration_s"]
    nfev = r.extra["nfev"]
    k = 2_000_000
    _gravity_loop(10, 2.6e6, 1e5, -4e5)
    t = time.perf_counter()
    _gravity_loop(k, 2.6e6, 1e5, -4e5)
    t_grav = (time.perf_counter() - t) / k
    print(f"default 3-DoF mission in-process: {wall:.3f} s (best of 5; median {np.median(walls):.3f} s; CPU "
          f"{min(cpus):.3f} s, less inflated than wall time on a loaded machine; first call "
          f"with compilation/cache load {first:.2f} s), {flown:.0f} s flown, {nfev} RHS evaluations, "
          f"{1e6 * wall / nfev:.2f} us of mission per evaluation = {wall / nfev / t_grav:.0f}x a bare compiled "
          f"gravity kernel call ({1e9 * t_grav:.1f} ns)")
    root = seed_streams(sc.info.master_seed)["dispersions"]
    t = time.perf_counter()
    t0_alt = []
    for i in range(n):
        t0_alt.append(simulate_3dof(dispersed_scenario(sc, root, i)[1]).summary["t0_altitude_m"])
    wall_n = time.perf_counter() - t
    print(f"{n}-sample dispersion: {wall_n:.1f} s wall, {n / wall_n:.3f} runs/s "
          f"({wall_n / n / wall:.2f}x the nominal run each); t0 altitude {np.mean(t0_alt) / 1e3:.1f} "
          f"+- {np.std(t0_alt, ddof=1) / 1e3:.1f} km")


if __name__ == "__main__":
    main()
