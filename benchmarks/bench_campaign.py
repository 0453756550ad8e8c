"""Campaign throughput: runs per second of a 3-DoF campaign in this process (1 worker), in 2 local
processes and on a 2-process Dask LocalCluster, with the measured speed-ups from 1 to 2 workers (on a
machine with fewer than 2 idle cores the load average printed explains a lower figure); then
the same for 6-DoF runs when hsds_mj.flight6dof works (else it says why it is skipped), and the 6-DoF runs
flown as one batch in this process (hsds_mj.flight6dof.batch) with their MuJoCo stepping on 1 and on 2
threads.

    python benchmarks/bench_campaign.py [--runs N] [--runs-6dof M]
"""
import argparse
import os
import tempfile
import time
from pathlib import Path

from hsds_mj.campaign import run_campaign
from hsds_mj.pipeline import fly, resolve_scenario


def rate(runs, dof=None, **executor):
    """Runs per second of a fresh campaign of ``runs`` runs (start-up and summary included)."""
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        run_campaign(runs=runs, out=Path(tmp) / "c", dof=dof, **executor)
        return runs / (time.perf_counter() - t)


def report(label, runs, dof=None):
    one = rate(runs, dof)
    two = rate(runs, dof, workers=2)
    dask = rate(runs, dof, workers=2, scheduler="local")
    print(f"{label}, {runs} runs: 1 worker {one:.3f} runs/s; 2 processes {two:.3f} runs/s = "
          f"{two / one:.2f}x speed-up ({50 * two / one:.0f} % parallel efficiency); 2-process Dask LocalCluster "
          f"{dask:.3f} runs/s = {dask / one:.2f}x (load average {os.getloadavg()[0]:.2f} at the end)")
    return one


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--runs-6dof", type=int, default=4)
    a = ap.parse_args()
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at start")
    one3 = report("3-DoF", a.runs)
    try:
        fly(resolve_scenario(None, dof=6))
    except Exception as exc:  # noqa: BLE001 - any failure of the 6-DoF engine means: skip it
        print(f"6-DoF skipped: the nominal 6-DoF flight fails ({type(exc).__name__}: {exc})")
        return
    one6 = report("6-DoF", a.runs_6dof, dof=6)
    print(f"6-DoF run costs {one3 / one6:.1f}x a 3-DoF run")
    b1 = rate(a.runs_6dof, 6, batch=a.runs_6dof, threads=1)
    b2 = rate(a.runs_6dof, 6, batch=a.runs_6dof, threads=2)
    print(f"6-DoF, {a.runs_6dof} runs in one batch in this process: 1 thread {b1:.3f} runs/s "
          f"({b1 / one6:.2f}x the runs flown one by one); 2 threads {b2:.3f} runs/s = {b2 / b1:.2f}x "
          f"(load average {os.getloadavg()[0]:.2f} at the end)")


if __name__ == "__main__":
    main()
