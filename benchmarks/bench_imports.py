"""Times what a user waits for before anything runs: ``import hsds_mj`` and ``hsds --help``, each in a fresh
interpreter (best of N), against a bare one (``python -c pass``) measured in the same run.

    python benchmarks/bench_imports.py [--repeat N]

Prints each wall time, its ratio to the bare interpreter and the difference (what hsds-mj adds). See
``python -X importtime -c "import hsds_mj"`` for where the time goes.
"""
import argparse
import subprocess
import sys
import time

COMMANDS = {"python -c pass": [sys.executable, "-c", "pass"],
            "import hsds_mj": [sys.executable, "-c", "import hsds_mj"],
            "hsds --help": [sys.executable, "-c", "import sys; from hsds_mj.cli import main; sys.argv[0] = 'hsds'; "
                                              "main(['--help'])"]}


def best_of(argv, repeat: int) -> float:
    """The shortest wall time [s] of ``repeat`` runs of ``argv`` (output discarded)."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(argv, stdout=subprocess.DEVNULL, check=False)
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5, help="runs of each command; the best counts (default 5)")
    a = ap.parse_args()
    bare = best_of(COMMANDS["python -c pass"], a.repeat)
    print(f"{'python -c pass':16s} {bare * 1e3:7.1f} ms")
    for name in ("import hsds_mj", "hsds --help"):
        t = best_of(COMMANDS[name], a.repeat)
        print(f"{name:16s} {t * 1e3:7.1f} ms  x{t / bare:.2f} of bare, +{(t - bare) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
